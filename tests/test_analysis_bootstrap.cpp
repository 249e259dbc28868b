// Bootstrap over reversal cycles: reproducibility and the standard error of a mean.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/analysis/bootstrap.hpp"
#include "granflow/analysis/derived.hpp"
#include "test_analysis_support.hpp"

using namespace granflow;
using namespace granflow::analysis;
using granflow::test::gaussian;

namespace {

CycleMatrix noisy_cycles(std::size_t cycles, std::size_t times, std::uint64_t seed) {
  CycleMatrix m{cycles, times, {}};
  Rng rng(seed);
  for (std::size_t k = 0; k < cycles * times; ++k) m.values.push_back(1.0 + gaussian(rng));
  return m;
}

/// The estimator "mean at the first time".
std::vector<double> first_mean(const std::vector<std::vector<MeanSem>>& m) {
  return {m[0][0].mean};
}

}  // namespace

TEST_CASE("bootstrap of a mean: reproducible, and its error is the analytic one", "[analysis]") {
  const CycleMatrix data = noisy_cycles(50, 1, 17);
  BootstrapOptions options;
  options.resamples = 2000;
  options.seed = 123;
  const auto a = bootstrap_cycles({data}, 1, first_mean, options);
  const auto b = bootstrap_cycles({data}, 1, first_mean, options);
  REQUIRE(a[0].quality.status == FitStatus::kOk);
  CHECK(a[0].standard_error == b[0].standard_error);  // bit for bit
  CHECK(a[0].lower == b[0].lower);
  options.seed = 124;
  const auto c = bootstrap_cycles({data}, 1, first_mean, options);
  CHECK(c[0].standard_error != a[0].standard_error);
  // The bootstrap standard error of a mean tends to sqrt((n-1)/n) s / sqrt(n) (Efron &
  // Tibshirani 1993, sec. 5.2 and 6.2), s the sample standard deviation; B = 2000
  // replicates estimate it to about 1 / sqrt(2 B) = 1.6%.
  const MeanSem m = cycle_means(data)[0];
  const double analytic = m.sem * std::sqrt(49.0 / 50.0);
  INFO("bootstrap SE " << a[0].standard_error << ", analytic " << analytic);
  CHECK(a[0].value == Approx(m.mean));
  CHECK(a[0].standard_error == Approx(analytic).epsilon(0.07));
  CHECK(c[0].standard_error == Approx(analytic).epsilon(0.07));
  // The 68% percentile interval is about mean +- SE.
  CHECK(a[0].upper - a[0].lower == Approx(2.0 * analytic).epsilon(0.1));
}

TEST_CASE("bootstrap refuses too few cycles and flags unstable refits", "[analysis]") {
  const auto one = bootstrap_cycles({noisy_cycles(1, 3, 1)}, 1, first_mean);
  CHECK(one[0].quality.status == FitStatus::kTooFewPoints);
  const auto mismatch =
      bootstrap_cycles({noisy_cycles(4, 3, 1), noisy_cycles(5, 3, 1)}, 1, first_mean);
  CHECK(mismatch[0].quality.status == FitStatus::kInvalidInput);
  // An estimator that fails whenever the resampled mean is above the full mean: ~half fail.
  const CycleMatrix data = noisy_cycles(30, 1, 2);
  const double full = cycle_means(data)[0].mean;
  const auto half = bootstrap_cycles({data}, 1, [full](const std::vector<std::vector<MeanSem>>& m) {
    return std::vector<double>{m[0][0].mean > full + 1e-12 ? NAN : m[0][0].mean};
  });
  CHECK(half[0].quality.status == FitStatus::kIllPosed);
  CHECK(half[0].failed > 50);
}

// The bootstrap of tau_1 and tau_2: test_analysis_central.cpp.
