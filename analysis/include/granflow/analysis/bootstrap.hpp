#pragma once
/// \file bootstrap.hpp
/// Bootstrap over reversal cycles (Efron & Tibshirani, An Introduction to the Bootstrap,
/// Chapman & Hall 1993): resample the cycles with replacement, recompute the cycle mean of
/// every time series and refit. Cycles are the independent samples of the relaxation (one
/// per half period, both directions folded), so resampling them keeps the correlations
/// along t intact. Seeded and reproducible: granflow::Rng and granflow::uniform01 only.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/fit_result.hpp"
#include "granflow/analysis/relaxation.hpp"
#include "granflow/geometry/statistics.hpp"

namespace granflow::analysis {

/// Per-cycle time series: row = cycle, column = sample time since the reversal.
struct CycleMatrix {
  std::size_t cycles = 0;
  std::size_t times = 0;
  std::vector<double> values;  ///< values[cycle * times + time]
  double at(std::size_t cycle, std::size_t time) const { return values[cycle * times + time]; }
};

/// Mean and standard error over the cycles at every time (granflow::mean_sem), for the
/// cycles listed in \a rows (repeats allowed; empty: every cycle once).
std::vector<MeanSem> cycle_means(const CycleMatrix& series,
                                 const std::vector<std::size_t>& rows = {});

struct BootstrapOptions {
  std::size_t resamples = 200;       ///< bootstrap replicates B
  std::uint64_t seed = 1;            ///< seed of granflow::Rng
  double confidence = 0.6827;        ///< coverage of the percentile interval (1 sigma)
  double max_failed_fraction = 0.1;  ///< more failed refits than this: kIllPosed
};

/// One quantity's bootstrap.
struct BootstrapEstimate {
  double value = kNaN;           ///< the estimator on the full data (every cycle once)
  double standard_error = kNaN;  ///< sd of the replicates (Efron & Tibshirani eq. 6.6)
  double lower = kNaN;           ///< percentile interval (Efron & Tibshirani ch. 13),
  double upper = kNaN;           ///< quantiles by linear interpolation (Hyndman & Fan type 7)
  std::size_t resamples = 0;     ///< replicates whose refit succeeded
  std::size_t failed = 0;        ///< replicates whose refit gave NaN
  FitQuality quality;            ///< kOk, or why the bootstrap is not to be trusted
};

/// Maps the cycle means (per channel, per time) to the quantities; NaN marks a failed fit.
using CycleEstimator =
    std::function<std::vector<double>(const std::vector<std::vector<MeanSem>>& means)>;

/// Resamples the cycles of all channels together (same rows for every channel; all must have
/// the same numbers of cycles) and applies \a estimator, which returns \a quantities values.
std::vector<BootstrapEstimate> bootstrap_cycles(const std::vector<CycleMatrix>& channels,
                                                std::size_t quantities,
                                                const CycleEstimator& estimator,
                                                const BootstrapOptions& options = {});

/// tau_1, tau_2 and the time of the maximum of phi_c, bootstrapped.
struct RelaxationBootstrap {
  BootstrapEstimate tau1, tau2, peak_time;  ///< all in 1/gamma_w
};

/// The estimator of one relaxation bootstrapped over cycles: central_relaxation.hpp.

}  // namespace granflow::analysis
