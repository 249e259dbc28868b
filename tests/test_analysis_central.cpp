// The relaxation estimator of the fit task on synthetic half periods with known answers
// (synthetic_relaxation.hpp): tau_1 and tau_2 recovered, the bootstrap applying exactly the
// reported estimator, its errors covering the truth at their stated rate, and the relaxed
// plateau giving the steady values.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/analysis/central_relaxation.hpp"
#include "granflow/analysis/steady_fits.hpp"
#include "synthetic_relaxation.hpp"

using namespace granflow;
using namespace granflow::analysis;
using granflow::test::Coverage;
using granflow::test::SyntheticPoint;

namespace {

const std::vector<double> kTimes = granflow::test::log_sample_times(0.01, 15.0, 80);

RelaxationOptions paper_options() {
  RelaxationOptions o;
  o.tail_delay = 3.0;  // the manifests' default, in tau_1
  return o;
}

}  // namespace

TEST_CASE("the relaxation estimator recovers tau_1 and tau_2 from noiseless half periods",
          "[analysis]") {
  SyntheticPoint s;
  s.noise_phi = s.noise_mu = s.noise_p = s.noise_gamma = 0.0;
  Rng rng(1);
  const CentralCycles c = granflow::test::synthetic_cycles(s, kTimes, 4, rng);
  const CentralRelaxation r =
      estimate_relaxation(kTimes, c, kPaperMuOfI, s.density, paper_options());
  REQUIRE(r.fits.tau1.quality.usable());
  REQUIRE(r.fits.tau2.quality.usable());
  CHECK(r.first_phase_start == 0);
  CHECK(r.fits.tau1.tau.value == Approx(s.tau1).epsilon(1e-6));
  CHECK(r.fits.tau2.tau.value == Approx(s.tau2).epsilon(1e-3));
  CHECK(r.fits.tau2.offset.value == Approx(s.phi_inf()).epsilon(1e-6));
  CHECK(r.fits.peak.time == Approx(s.t_max()).epsilon(0.02));
  CHECK(r.fits.tail_start == Approx(r.fits.peak.sample_time + 3.0 * s.tau1).epsilon(1e-6));
  // The series are the ratios of means.
  CHECK(r.series.mu.back() == Approx(s.mu_inf() * (1.0 - s.delta_mu(kTimes.back()))));
  CHECK(r.series.inertial.front() == Approx(s.inertial));
}

TEST_CASE("the bootstrap applies exactly the reported estimator to each resample", "[analysis]") {
  const SyntheticPoint s;
  Rng rng(7);
  const CentralCycles c = granflow::test::synthetic_cycles(s, kTimes, 48, rng);
  const RelaxationOptions o = paper_options();
  const CentralRelaxation r = estimate_relaxation(kTimes, c, kPaperMuOfI, s.density, o);
  BootstrapOptions b;
  b.resamples = 50;
  const RelaxationBootstrap bs = bootstrap_relaxation(kTimes, c, kPaperMuOfI, s.density, o, b);
  INFO(bs.tau1.quality.reason << " / " << bs.tau2.quality.reason);
  REQUIRE(bs.tau1.quality.usable());
  REQUIRE(bs.tau2.quality.usable());
  // The full-data value of the bootstrap is the reported fit, to the last bit.
  CHECK(bs.tau1.value == r.fits.tau1.tau.value);
  CHECK(bs.tau2.value == r.fits.tau2.tau.value);
  CHECK(bs.peak_time.value == r.fits.peak.time);
  // And the estimator of a resample is the estimator of its half periods taken as data.
  std::vector<std::vector<MeanSem>> means;
  for (const CycleMatrix& m : central_channels(c, s.density)) means.push_back(cycle_means(m));
  CHECK(estimate_relaxation(kTimes, means, kPaperMuOfI, s.density, o).fits.tau2.tau.value ==
        r.fits.tau2.tau.value);
  const RelaxationBootstrap again = bootstrap_relaxation(kTimes, c, kPaperMuOfI, s.density, o, b);
  CHECK(again.tau2.standard_error == bs.tau2.standard_error);
}

TEST_CASE("bootstrap errors of tau_1 and tau_2 cover the truth at their stated rate",
          "[analysis][coverage]") {
  // 60 datasets of 48 half periods (the quick study's count) with noise as large as the
  // simulations' and correlated along t: the bootstrap's 1-sigma error must contain the
  // truth in 68 % +- 10 % of them. The fit's own errors treat the samples along t as
  // independent; the coverage they reach is printed (docs/report.md quotes it).
  const SyntheticPoint s;
  const RelaxationOptions o = paper_options();
  BootstrapOptions b;
  b.resamples = 60;
  Coverage boot1, boot2, fit1, fit2;
  int gated = 0;
  Rng rng(2026);
  for (int d = 0; d < 60; ++d) {
    const CentralCycles c = granflow::test::synthetic_cycles(s, kTimes, 48, rng);
    const CentralRelaxation r = estimate_relaxation(kTimes, c, kPaperMuOfI, s.density, o);
    b.seed = 1000 + d;
    const RelaxationBootstrap bs = bootstrap_relaxation(kTimes, c, kPaperMuOfI, s.density, o, b);
    // A dataset whose full fit fails its shape test has no value to cover the truth.
    if (!r.fits.tau1.quality.usable() || !r.fits.tau2.quality.usable()) {
      ++gated;
      CHECK(std::isnan(r.fits.tau1.quality.usable() ? bs.tau2.value : bs.tau1.value));
      continue;
    }
    REQUIRE(bs.tau1.quality.usable());
    REQUIRE(bs.tau2.quality.usable());
    fit1.add(r.fits.tau1.tau, s.tau1);
    fit2.add(r.fits.tau2.tau, s.tau2);
    boot1.add({bs.tau1.value, bs.tau1.standard_error}, s.tau1);
    boot2.add({bs.tau2.value, bs.tau2.standard_error}, s.tau2);
  }
  CHECK(gated <= 6);
  INFO(gated << " datasets gated; bootstrap coverage tau1 " << boot1.fraction() << " tau2 "
             << boot2.fraction() << "; fit-error coverage tau1 " << fit1.fraction() << " tau2 "
             << fit2.fraction());
  CHECK(boot1.fraction() == Approx(0.68).margin(0.1));
  CHECK(boot2.fraction() == Approx(0.68).margin(0.1));
  WARN("fit-error coverage tau1 " << fit1.fraction() << " tau2 " << fit2.fraction()
                                  << "; bootstrap " << boot1.fraction() << " " << boot2.fraction());
}

TEST_CASE("the relaxed plateau of every half period gives the steady values", "[analysis]") {
  // Steady values on the paper's laws, recovered with block errors that cover them; five state
  // points on phi(I) and mu(I) give back phi* and m.
  Coverage phi_cov, mu_cov;
  std::vector<double> ic, phic, phice;
  Rng rng(5);
  for (int d = 0; d < 40; ++d) {
    SyntheticPoint s;
    s.inertial = 0.01 + 0.01 * (d % 5);
    s.wall_factor = 1.1;
    const CentralCycles c = granflow::test::synthetic_cycles(s, kTimes, 48, rng);
    const RelaxedPlateau q = relaxed_plateau(kTimes, c, 9.0, s.density);
    REQUIRE(q.usable());
    CHECK(q.halves == 48);
    CHECK(q.blocks == 16);
    CHECK(q.samples == static_cast<std::size_t>(std::count_if(kTimes.begin(), kTimes.end(),
                                                              [](double t) { return t >= 9.0; })));
    phi_cov.add({q.phi_c.mean, q.phi_c.sem}, s.phi_inf());
    mu_cov.add({q.mu_c.mean, q.mu_c.sem}, s.mu_inf());
    CHECK(q.inertial_c.mean == Approx(s.inertial).epsilon(0.05));
    CHECK(q.inertial_g.mean == Approx(1.0 / std::sqrt(1.1 * s.pressure / s.density)).epsilon(0.02));
    if (d < 5) {
      ic.push_back(q.inertial_c.mean);
      phic.push_back(q.phi_c.mean);
      phice.push_back(q.phi_c.sem);
    }
  }
  INFO("plateau coverage phi_c " << phi_cov.fraction() << ", mu_c " << mu_cov.fraction());
  CHECK(phi_cov.fraction() == Approx(0.68).margin(0.15));
  CHECK(mu_cov.fraction() == Approx(0.68).margin(0.15));
  const PackingLawFit law = fit_packing_law(ic, phic, phice);
  REQUIRE(law.quality.usable());
  CHECK(std::abs(law.phi_max.value - 0.813) < 3.0 * law.phi_max.error);
  CHECK(std::abs(law.slope_m.value - 0.28) < 3.0 * law.slope_m.error);
  // A window after the last sample leaves nothing.
  const CentralCycles c = granflow::test::synthetic_cycles(SyntheticPoint{}, kTimes, 4, rng);
  CHECK_FALSE(relaxed_plateau(kTimes, c, 16.0, 1.0).usable());
}
