#include "granflow/geometry/statistics.hpp"

#include <cmath>

#include "granflow/geometry/json_reader.hpp"

namespace granflow {

MeanSem mean_sem_from_json(const JsonReader& j) { return {j["mean"].number(), j["sem"].number()}; }

std::vector<double> block_means(const std::vector<double>& series, std::size_t blocks) {
  std::vector<double> means;
  if (blocks == 0 || series.size() < blocks) blocks = series.size();
  if (blocks == 0) return means;
  const std::size_t length = series.size() / blocks;
  for (std::size_t b = 0; b < blocks; ++b) {
    double s = 0.0;
    for (std::size_t k = b * length; k < (b + 1) * length; ++k) s += series[k];
    means.push_back(s / static_cast<double>(length));
  }
  return means;
}

MeanSem mean_sem(const std::vector<double>& values) {
  MeanSem out;
  const std::size_t n = values.size();
  if (n == 0) return out;
  for (double v : values) out.mean += v;
  out.mean /= static_cast<double>(n);
  if (n < 2) return out;
  double ss = 0.0;
  for (double v : values) ss += (v - out.mean) * (v - out.mean);
  out.sem = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
  return out;
}

MeanSem block_average(const std::vector<double>& series, std::size_t blocks) {
  MeanSem out = mean_sem(block_means(series, blocks));
  double s = 0.0;
  for (double v : series) s += v;
  if (!series.empty()) out.mean = s / static_cast<double>(series.size());
  return out;
}

}  // namespace granflow
