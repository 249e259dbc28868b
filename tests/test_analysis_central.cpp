// The relaxation estimator of the fit task on synthetic half periods with known answers
// (synthetic_relaxation.hpp): tau_1 and tau_2 recovered, the bootstrap applying exactly the
// reported estimator, its errors covering the truth at their stated rate, and the relaxed
// plateau giving the steady values.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/analysis/central_relaxation.hpp"
#include "granflow/analysis/fabric_orientation.hpp"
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

namespace {

/// The plain mean of f over the sample times in [from, to): the departures' definition,
/// evaluated on the closed forms of the synthetic point.
template <class F>
double window_mean(double from, double to, F f) {
  double sum = 0.0;
  int n = 0;
  for (double t : kTimes)
    if (t >= from && t < to) {
      sum += f(t);
      ++n;
    }
  return sum / n;
}

constexpr double kEnd = 1e300;

}  // namespace

TEST_CASE("the departures from the steady laws: zero on the law, the closed form off it",
          "[analysis]") {
  // Noiseless half periods with I_c relaxing: mu_c on mu(I) but for the first phase's
  // Delta mu, phi_c on phi(I) up to a constant misfit, or off it by its bump.
  SyntheticPoint s;
  s.noise_phi = s.noise_mu = s.noise_p = s.noise_gamma = 0.0;
  s.inertial_amplitude = -0.4;
  s.phi_offset = 0.002;  // the law's misfit at this state point: it must cancel
  const LocalLaws laws{kPaperMuOfI, s.phi_star, s.m};
  const double t2 = 0.8, t3 = 2.8, plateau = 9.0;  // second phase [t2, t3), plateau t >= 9
  const SampleRange first = samples_between(kTimes, 0.0, s.t_max());
  const SampleRange second = samples_between(kTimes, t2, t3);
  const SampleRange steady = samples_between(kTimes, plateau, kEnd);
  CHECK(first.begin == 0);
  CHECK(kTimes[second.begin] >= t2);
  CHECK(kTimes[second.begin - 1] < t2);
  CHECK(kTimes[second.end - 1] < t3);
  CHECK(steady.end == kTimes.size());
  BootstrapOptions b;
  b.resamples = 20;
  auto off_mu = [&](double t) { return -s.mu_law(t) * s.delta_mu(t); };
  auto off_phi_bump = [&](double t) { return s.phi(t) - (s.phi_star - s.m * s.inertial_at(t)); };
  for (const bool on_law : {true, false}) {
    s.phi_on_law = on_law;
    Rng rng(3);
    const CentralCycles c = granflow::test::synthetic_cycles(s, kTimes, 6, rng);
    const LawDepartures d = law_departures(kTimes, c, laws, s.density, first, second, steady, b);
    for (const BootstrapEstimate* e : {&d.mu_first, &d.mu_second, &d.phi_second, &d.phi_relaxation,
                                       &d.mu_relaxation, &d.mu_ratio}) {
      REQUIRE(e->quality.usable());
      CHECK(e->standard_error == Approx(0.0).margin(1e-9));  // identical half periods
    }
    CHECK(d.mu_relaxation.value ==
          Approx(window_mean(t2, t3, [&](double t) { return s.mu_law(t) + off_mu(t); }) -
                 window_mean(plateau, kEnd, [&](double t) { return s.mu_law(t) + off_mu(t); }))
              .epsilon(1e-9));
    CHECK(d.mu_ratio.value == Approx(d.mu_second.value / d.mu_first.value).epsilon(1e-9));
    const double mu_steady = window_mean(plateau, kEnd, off_mu);
    CHECK(d.mu_first.value ==
          Approx(window_mean(0.0, s.t_max(), off_mu) - mu_steady).epsilon(1e-9));
    CHECK(d.mu_second.value == Approx(window_mean(t2, t3, off_mu) - mu_steady).epsilon(1e-9));
    CHECK(d.phi_relaxation.value ==
          Approx(window_mean(t2, t3, [&](double t) { return s.phi(t); }) -
                 window_mean(plateau, kEnd, [&](double t) { return s.phi(t); }))
              .epsilon(1e-9));
    if (on_law) {
      CHECK(d.phi_second.value == Approx(0.0).margin(1e-12));
      CHECK(d.phi_relaxation.value > 5e-4);  // phi_c relaxes, all of it along phi(I)
      CHECK(d.phi_share.value == Approx(0.0).margin(1e-9));
    } else {
      REQUIRE(d.phi_share.quality.usable());
      CHECK(d.phi_share.value == Approx(d.phi_second.value / d.phi_relaxation.value));
      CHECK(d.phi_second.value ==
            Approx(window_mean(t2, t3, off_phi_bump) - window_mean(plateau, kEnd, off_phi_bump))
                .epsilon(1e-9));
      CHECK(d.phi_second.value > 1e-3);
    }
  }
  // The first phase departs by much more than the second: Delta mu has died out by t2.
  Rng rng(3);
  const LawDepartures d =
      law_departures(kTimes, granflow::test::synthetic_cycles(s, kTimes, 6, rng), laws, s.density,
                     first, second, steady, b);
  CHECK(std::abs(d.mu_first.value) > 50.0 * std::abs(d.mu_second.value));
  // A window without samples is refused, not averaged over nothing, in the estimates that
  // take it alone.
  const CentralCycles c = granflow::test::synthetic_cycles(s, kTimes, 6, rng);
  const SampleRange empty = samples_between(kTimes, 3.0, 3.0);
  const LawDepartures no_second =
      law_departures(kTimes, c, laws, s.density, first, empty, steady, b);
  CHECK(no_second.phi_second.quality.status == FitStatus::kInvalidInput);
  CHECK(no_second.phi_second.quality.reason.find("second-phase") != std::string::npos);
  CHECK(no_second.mu_ratio.quality.status == FitStatus::kInvalidInput);
  CHECK(no_second.mu_first.quality.usable());
  const LawDepartures no_first =
      law_departures(kTimes, c, laws, s.density, empty, second, steady, b);
  CHECK(no_first.mu_first.quality.reason.find("first phase") != std::string::npos);
  CHECK(no_first.mu_ratio.quality.status == FitStatus::kInvalidInput);
  CHECK(no_first.mu_second.quality.usable());
  CHECK(no_first.phi_second.quality.usable());
}

TEST_CASE("departures consistent with zero: the chi^2 probability of all of them", "[analysis]") {
  // With 2 dof, Q(chi^2) = exp(-chi^2 / 2) (Abramowitz & Stegun 26.4.21 for even dof).
  const FitQuality q = consistent_with_zero({{1.0, 1.0}, {0.0, 2.0}, {3.0, kNaN}});
  REQUIRE(q.usable());
  CHECK(q.points == 2);
  CHECK(q.dof == 2);
  CHECK(q.chi_squared == Approx(1.0));
  CHECK(q.p_value == Approx(std::exp(-0.5)));
  CHECK(consistent_with_zero({{4.0, 1.0}, {0.0, 1.0}}).p_value == Approx(std::exp(-8.0)));
  CHECK_FALSE(consistent_with_zero({{1.0, 0.0}}).usable());
  // Residuals of a law fitted to the same data: chi^2 = 16 + 0 + 1 for 3 - 1 dof, Q(17 | 2) =
  // exp(-17 / 2); as many estimates as fitted parameters leave no test.
  const FitQuality f = consistent_with_zero({{4.0, 1.0}, {0.0, 1.0}, {1.0, 1.0}}, 1);
  CHECK(f.dof == 2);
  CHECK(f.p_value == Approx(std::exp(-8.5)));
  CHECK_FALSE(consistent_with_zero({{4.0, 1.0}, {0.0, 1.0}}, 2).usable());
  CHECK(consistent_with_zero({{4.0, 1.0}}, 2).reason ==
        "1 estimate with an error for 2 fitted parameters");
}

TEST_CASE("the bootstrap error of a departure is the closed form's for correlated noise",
          "[analysis][coverage]") {
  // phi_c with Ornstein-Uhlenbeck noise along t (sd s, correlation exp(-|dt| / tc)) on top
  // of phi(I): D_phi = mean_W(n) - mean_P(n) per half period, averaged over H half periods,
  // has the variance s^2 / H (S_WW / |W|^2 + S_PP / |P|^2 - 2 S_WP / (|W| |P|)), S_AB the
  // sum of the correlations between the samples of A and B. The bootstrap's error must agree
  // with it on average, and cover the truth (0) at its stated rate.
  // The window ends where the plateau starts and the correlation time is 2: the cross term
  // S_WP is a fifth of the variance, so a bootstrap that resampled the window and the
  // plateau with different half periods would miss it.
  SyntheticPoint s;
  s.noise_mu = s.noise_p = s.noise_gamma = 0.0;
  s.noise_phi = 4.5e-3;
  s.correlation_time = 2.0;
  s.inertial_amplitude = -0.4;
  s.phi_on_law = true;
  const LocalLaws laws{kPaperMuOfI, s.phi_star, s.m};
  const SampleRange first = samples_between(kTimes, 0.0, s.t_max());
  const SampleRange second = samples_between(kTimes, 3.0, 9.0);
  const SampleRange steady = samples_between(kTimes, 9.0, kEnd);
  auto sum = [&](SampleRange a, SampleRange b) {
    double v = 0.0;
    for (std::size_t i = a.begin; i < a.end; ++i)
      for (std::size_t j = b.begin; j < b.end; ++j)
        v += std::exp(-std::abs(kTimes[i] - kTimes[j]) / s.correlation_time);
    return v;
  };
  const double nw = static_cast<double>(second.size()), np = static_cast<double>(steady.size());
  const std::size_t halves = 48;
  const double closed =
      s.noise_phi * std::sqrt((sum(second, second) / (nw * nw) + sum(steady, steady) / (np * np) -
                               2.0 * sum(second, steady) / (nw * np)) /
                              static_cast<double>(halves));
  BootstrapOptions b;
  b.resamples = 200;
  Coverage cov;
  double mean_error = 0.0;
  Rng rng(11);
  const int datasets = 100;
  for (int k = 0; k < datasets; ++k) {
    const CentralCycles c = granflow::test::synthetic_cycles(s, kTimes, halves, rng);
    const LawDepartures d = law_departures(kTimes, c, laws, s.density, first, second, steady, b);
    REQUIRE(d.phi_second.quality.usable());
    cov.add({d.phi_second.value, d.phi_second.standard_error}, 0.0);
    mean_error += d.phi_second.standard_error / datasets;
    // mu_c has no noise and sits on mu(I) in the second phase.
    CHECK(d.mu_second.standard_error < 1e-3 * std::abs(d.mu_first.value));
  }
  INFO("bootstrap error " << mean_error << ", closed form " << closed << ", coverage "
                          << cov.fraction());
  // The cross term matters (a fifth of the variance).
  const double cross = 2.0 * sum(second, steady) / (nw * np);
  CHECK(cross > 0.15 * (sum(second, second) / (nw * nw) + sum(steady, steady) / (np * np) - cross));
  // The bootstrap's sd is low by sqrt((H - 1) / H), 1 % at 48 half periods.
  CHECK(mean_error == Approx(closed).epsilon(0.1));
  CHECK(cov.fraction() == Approx(0.68).margin(0.17));
}

TEST_CASE("the fabric's principal axes through a reversal: the closed forms of a turning axis",
          "[analysis][fabric]") {
  // A Rothenburg-Bathurst fabric (geometry/fabric.hpp) of anisotropy a(t) whose major axis
  // turns from +45 degrees to +-135 along the new drive: theta(t) = 45 +- 90 (1 - exp(-t / T)).
  // Its components along the drive are a_s = -a sin 2 theta and a_n = a cos 2 theta, and
  // the eigen-decomposition must give a and theta back; the half turn (theta = 90 or 0,
  // a_s = 0) comes at T ln 2.
  const double T = 0.4;
  constexpr double kPi = 3.14159265358979323846;
  for (const double sense : {1.0, -1.0}) {  // through the vertical, or the horizontal
    std::vector<double> shear, normal, a, theta;
    for (double t : kTimes) {
      // The anisotropy dips to a tenth of 0.5 at the half turn.
      a.push_back(0.5 * (1.0 - 0.9 * std::exp(-std::pow((t - T * std::log(2.0)) / 0.1, 2))));
      theta.push_back(45.0 + sense * 90.0 * (1.0 - std::exp(-t / T)));
      shear.push_back(-a.back() * std::sin(2.0 * theta.back() * kPi / 180.0));
      normal.push_back(a.back() * std::cos(2.0 * theta.back() * kPi / 180.0));
    }
    const FabricOrientation o = fabric_orientation(kTimes, shear, normal, 9.0);
    REQUIRE(o.anisotropy.size() == kTimes.size());
    for (std::size_t j = 0; j < kTimes.size(); ++j) {
      CHECK(o.anisotropy[j] == Approx(a[j]).epsilon(1e-9));
      CHECK(o.direction[j] == Approx(theta[j]).margin(1e-6));  // unwrapped: continuous
    }
    CHECK(o.first_direction == Approx(theta.front()).margin(1e-6));
    CHECK(o.relaxed_direction == Approx(-45.0).margin(0.01));  // 135 = -45: one axis
    CHECK(o.relaxed_anisotropy == Approx(0.5).epsilon(1e-6));
    CHECK(o.half_turn_time == Approx(T * std::log(2.0)).epsilon(0.02));  // linear interpolation
    CHECK(o.half_turn_normal == Approx(-sense * 0.05).margin(0.01));     // a at the dip, signed
    CHECK(o.min_anisotropy == Approx(0.05).margin(0.01));
    CHECK(std::abs(o.min_time - T * std::log(2.0)) < 0.03);
  }
  // Without a sign change of a_s there is no half turn; empty series give nothing.
  const FabricOrientation none = fabric_orientation(kTimes, std::vector<double>(kTimes.size(), 0.3),
                                                    std::vector<double>(kTimes.size(), 0.1), 9.0);
  CHECK(std::isnan(none.half_turn_time));
  CHECK(fabric_orientation({}, {}, {}, 1.0).anisotropy.empty());
}
