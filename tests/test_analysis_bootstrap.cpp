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

TEST_CASE("bootstrap of tau_1 and tau_2 over noisy two-phase cycles", "[analysis]") {
  // Every cycle: Delta mu = 0.4 exp(-t / 0.3), phi_c - 0.79 = 0.02 (exp(-t / 3) -
  // exp(-t / 0.3)), plus independent noise. The noise is independent between samples, so
  // the fit of the cycle mean has honest error bars: on average over datasets the bootstrap
  // error must agree with them (one dataset alone scatters by ~30%: the tail has ~18 points).
  const std::size_t cycles = 40, times = 60, datasets = 10;
  std::vector<double> t(times);
  for (std::size_t j = 0; j < times; ++j) t[j] = 0.01 * std::pow(2500.0, j / (times - 1.0));
  RelaxationOptions fit;
  fit.tail_delay = 1.5;
  BootstrapOptions options;
  options.resamples = 100;
  Rng rng(99);
  double bs1 = 0.0, bs2 = 0.0, err1 = 0.0, err2 = 0.0;
  for (std::size_t d = 0; d < datasets; ++d) {
    CycleMatrix dm{cycles, times, {}}, phi{cycles, times, {}};
    for (std::size_t c = 0; c < cycles; ++c)
      for (double v : t) {
        dm.values.push_back(0.4 * std::exp(-v / 0.3) + 0.05 * gaussian(rng));
        phi.values.push_back(0.79 + 0.02 * (std::exp(-v / 3.0) - std::exp(-v / 0.3)) +
                             2e-3 * gaussian(rng));
      }
    options.seed = d + 1;
    const RelaxationBootstrap bs = bootstrap_relaxation_times(t, dm, phi, 0.79, fit, options);
    REQUIRE(bs.tau1.quality.status == FitStatus::kOk);
    REQUIRE(bs.tau2.quality.status == FitStatus::kOk);
    REQUIRE(bs.peak_time.quality.usable());
    std::vector<double> mdm, mphi;
    for (const MeanSem& m : cycle_means(dm)) mdm.push_back(m.mean);
    for (const MeanSem& m : cycle_means(phi)) mphi.push_back(m.mean);
    const RelaxationFits direct = fit_relaxation(t, mdm, mphi, 0.79, {}, {}, fit);
    CHECK(bs.tau1.value == direct.tau1.tau.value);
    CHECK(bs.tau2.value == direct.tau2.tau.value);
    CHECK(bs.tau1.lower < bs.tau1.value);
    CHECK(bs.tau1.upper > bs.tau1.value);
    bs1 += bs.tau1.standard_error;
    bs2 += bs.tau2.standard_error;
    err1 += direct.tau1.tau.error;
    err2 += direct.tau2.tau.error;
    if (d == 0) {  // reproducible with the seed
      const RelaxationBootstrap again = bootstrap_relaxation_times(t, dm, phi, 0.79, fit, options);
      CHECK(again.tau2.standard_error == bs.tau2.standard_error);
      CHECK(again.tau1.upper == bs.tau1.upper);
    }
  }
  INFO("mean tau1 bootstrap SE " << bs1 / datasets << ", fit error " << err1 / datasets
                                 << "; tau2 bootstrap SE " << bs2 / datasets << ", fit error "
                                 << err2 / datasets);
  CHECK(bs1 / err1 == Approx(1.0).margin(0.2));
  CHECK(bs2 / err2 == Approx(1.0).margin(0.2));
}

TEST_CASE("bootstrap from the raw central series forms Delta mu from cycle means", "[analysis]") {
  // mu_c = mu(I_c) (1 - 0.4 exp(-t / 0.3)) at fixed P_c = 10 and gamma_c = 0.5 (rho = 1),
  // so Delta mu = 0.4 exp(-t / 0.3); noise on tau_c only.
  const std::size_t cycles = 30, times = 60;
  std::vector<double> t(times);
  for (std::size_t j = 0; j < times; ++j) t[j] = 0.01 * std::pow(2500.0, j / (times - 1.0));
  const double p = 10.0, gamma = 0.5, mu_local = mu_of_i(kPaperMuOfI, gamma / std::sqrt(p));
  CentralCycles c;
  for (CycleMatrix* m : {&c.phi_c, &c.pressure, &c.shear_stress, &c.shear_rate})
    *m = CycleMatrix{cycles, times, {}};
  Rng rng(4);
  for (std::size_t k = 0; k < cycles; ++k)
    for (double v : t) {
      c.phi_c.values.push_back(0.79 + 0.02 * (std::exp(-v / 3.0) - std::exp(-v / 0.3)) +
                               1e-3 * gaussian(rng));
      c.pressure.values.push_back(p);
      c.shear_rate.values.push_back(gamma);
      c.shear_stress.values.push_back(p * mu_local * (1.0 - 0.4 * std::exp(-v / 0.3)) +
                                      0.1 * gaussian(rng));
    }
  RelaxationOptions fit;
  fit.tail_delay = 1.5;
  BootstrapOptions options;
  options.resamples = 100;
  const RelaxationBootstrap bs =
      bootstrap_relaxation_times(t, c, kPaperMuOfI, 1.0, 0.79, fit, options);
  REQUIRE(bs.tau1.quality.status == FitStatus::kOk);
  REQUIRE(bs.tau2.quality.status == FitStatus::kOk);
  CHECK(std::abs(bs.tau1.value - 0.3) < 3.0 * bs.tau1.standard_error);
  CHECK(std::abs(bs.tau2.value - 3.0) < 3.0 * bs.tau2.standard_error);
  // The full-data value is the fit of Delta mu built from the cycle means.
  std::vector<double> dm, phi;
  const auto tau_mean = cycle_means(c.shear_stress), phi_mean = cycle_means(c.phi_c);
  for (std::size_t j = 0; j < times; ++j) {
    dm.push_back(delta_mu(kPaperMuOfI, gamma / std::sqrt(p), tau_mean[j].mean / p));
    phi.push_back(phi_mean[j].mean);
  }
  const RelaxationFits direct = fit_relaxation(t, dm, phi, 0.79, {}, {}, fit);
  CHECK(bs.tau1.value == Approx(direct.tau1.tau.value).epsilon(1e-9));
}
