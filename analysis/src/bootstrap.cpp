#include "granflow/analysis/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "fit_support.hpp"
#include "granflow/geometry/rng.hpp"

namespace granflow::analysis {

std::vector<MeanSem> cycle_means(const CycleMatrix& series, const std::vector<std::size_t>& rows) {
  std::vector<MeanSem> out(series.times);
  const std::size_t n = rows.empty() ? series.cycles : rows.size();
  std::vector<double> column(n);
  for (std::size_t j = 0; j < series.times; ++j) {
    for (std::size_t c = 0; c < n; ++c) column[c] = series.at(rows.empty() ? c : rows[c], j);
    out[j] = mean_sem(column);
  }
  return out;
}

namespace {

/// Quantile q of sorted values, linear interpolation between order statistics
/// (Hyndman & Fan, Am. Stat. 50, 361 (1996), definition 7).
double quantile(const std::vector<double>& sorted, double q) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * q;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// Standard error and percentile interval of one quantity's replicates.
BootstrapEstimate summarise(double full, std::vector<double> replicates, std::size_t failed,
                            const BootstrapOptions& options) {
  BootstrapEstimate out;
  out.value = full;
  out.resamples = replicates.size();
  out.failed = failed;
  out.quality.points = replicates.size();
  if (!std::isfinite(full)) {
    detail::fail(out.quality, FitStatus::kIllPosed, "the estimator fails on the full data");
    return out;
  }
  if (replicates.size() < 2) {
    detail::fail(out.quality, FitStatus::kTooFewPoints, "fewer than 2 successful replicates");
    return out;
  }
  // sd with n - 1 of the replicates, from mean_sem's sd / sqrt(n).
  out.standard_error = mean_sem(replicates).sem * std::sqrt(static_cast<double>(replicates.size()));
  std::sort(replicates.begin(), replicates.end());
  out.lower = quantile(replicates, 0.5 * (1.0 - options.confidence));
  out.upper = quantile(replicates, 0.5 * (1.0 + options.confidence));
  const double fraction =
      static_cast<double>(failed) / static_cast<double>(failed + replicates.size());
  if (fraction > options.max_failed_fraction) {
    detail::fail(out.quality, FitStatus::kIllPosed,
                 std::to_string(failed) + " of " + std::to_string(failed + replicates.size()) +
                     " refits failed: the fit is unstable under resampling of the cycles");
    return out;
  }
  out.quality.status = FitStatus::kOk;
  return out;
}

}  // namespace

std::vector<BootstrapEstimate> bootstrap_cycles(const std::vector<CycleMatrix>& channels,
                                                std::size_t quantities,
                                                const CycleEstimator& estimator,
                                                const BootstrapOptions& options) {
  std::vector<BootstrapEstimate> out(quantities);
  const std::size_t cycles = channels.empty() ? 0 : channels.front().cycles;
  for (const CycleMatrix& m : channels)
    if (m.cycles != cycles || m.values.size() != m.cycles * m.times) {
      for (auto& e : out)
        detail::fail(e.quality, FitStatus::kInvalidInput, "channels differ in cycles or size");
      return out;
    }
  if (cycles < 2) {
    for (auto& e : out)
      detail::fail(e.quality, FitStatus::kTooFewPoints, "a bootstrap needs at least 2 cycles");
    return out;
  }
  auto means_of = [&](const std::vector<std::size_t>& rows) {
    std::vector<std::vector<MeanSem>> means;
    for (const CycleMatrix& m : channels) means.push_back(cycle_means(m, rows));
    return means;
  };
  const std::vector<double> full = estimator(means_of({}));
  std::vector<std::vector<double>> replicates(quantities);
  std::vector<std::size_t> failed(quantities, 0);
  Rng rng(options.seed);
  std::vector<std::size_t> rows(cycles);
  for (std::size_t r = 0; r < options.resamples; ++r) {
    // uniform01 < 1, so the index stays below the number of cycles.
    for (std::size_t& row : rows)
      row = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(cycles));
    const std::vector<double> values = estimator(means_of(rows));
    for (std::size_t q = 0; q < quantities; ++q) {
      const double v = q < values.size() ? values[q] : kNaN;
      if (std::isfinite(v))
        replicates[q].push_back(v);
      else
        ++failed[q];
    }
  }
  for (std::size_t q = 0; q < quantities; ++q)
    out[q] =
        summarise(q < full.size() ? full[q] : kNaN, std::move(replicates[q]), failed[q], options);
  return out;
}

}  // namespace granflow::analysis
