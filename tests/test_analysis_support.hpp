#pragma once
// Helpers of the analysis tests: seeded Gaussian noise and coverage counting.
#include <cmath>
#include <cstdint>
#include <vector>

#include "granflow/analysis/fit_result.hpp"
#include "granflow/geometry/rng.hpp"

namespace granflow::test {

/// Standard normal deviate by the Box-Muller transform (Box & Muller, Ann. Math. Stat. 29,
/// 610 (1958)) on granflow::uniform01, so the noise is the same with every library.
inline double gaussian(Rng& rng) {
  const double u1 = 1.0 - uniform01(rng);  // in (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

/// n points equally spaced on [lo, hi].
inline std::vector<double> linspace(double lo, double hi, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = lo + (hi - lo) * static_cast<double>(i) / (static_cast<double>(n) - 1.0);
  return x;
}

/// Counts how often |estimate - truth| <= error over replicates.
struct Coverage {
  int inside = 0, trials = 0, failed = 0;
  void add(const analysis::Estimate& e, double truth) {
    ++trials;
    if (std::abs(e.value - truth) <= e.error) ++inside;
  }
  double fraction() const { return trials ? static_cast<double>(inside) / trials : 0.0; }
};

}  // namespace granflow::test
