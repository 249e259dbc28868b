#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

namespace granflow {

/// A mean with its standard error.
struct MeanSem {
  double mean = 0.0;
  double sem = 0.0;
};

/// The one JSON form of a mean with its error: {"mean": ..., "sem": ...}.
inline nlohmann::json to_json(const MeanSem& m) { return {{"mean", m.mean}, {"sem", m.sem}}; }

class JsonReader;  // json_reader.hpp
/// The inverse of to_json, strict (json_reader.hpp): null reads as NaN, a missing "mean" or
/// "sem" is an InputError naming it.
MeanSem mean_sem_from_json(const JsonReader& j);

/// Means of \a blocks contiguous blocks of equal length (a trailing remainder is dropped).
std::vector<double> block_means(const std::vector<double>& series, std::size_t blocks);

/// Mean and standard error of independent values: sd / sqrt(n) (sem 0 for one value).
MeanSem mean_sem(const std::vector<double>& values);

/// Block average of a correlated time series: mean of the whole series, standard error
/// from the scatter of \a blocks block means (Flyvbjerg & Petersen, J. Chem. Phys. 91,
/// 461 (1989)); blocks longer than the correlation time make the estimate honest.
MeanSem block_average(const std::vector<double>& series, std::size_t blocks);

/// A derived quantity f(block means of a, block means of b), e.g. mu = tau / P: the value of
/// f at the whole-series means, the standard error from the scatter of f over the blocks.
template <typename F>
MeanSem block_ratio(const std::vector<double>& a, const std::vector<double>& b, std::size_t blocks,
                    F f) {
  const auto ma = block_means(a, blocks), mb = block_means(b, blocks);
  std::vector<double> values(ma.size());
  for (std::size_t k = 0; k < ma.size(); ++k) values[k] = f(ma[k], mb[k]);
  MeanSem out = mean_sem(values);
  double sa = 0.0, sb = 0.0;
  for (double v : a) sa += v;
  for (double v : b) sb += v;
  if (!a.empty())
    out.mean = f(sa / static_cast<double>(a.size()), sb / static_cast<double>(b.size()));
  return out;
}

}  // namespace granflow
