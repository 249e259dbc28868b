// kappa from the half periods' profiles and the second phase against chi(kappa)
// (nonlocal_phases.hpp): closed forms of profiles whose kappa is known exactly, the
// non-local and the local second phase built from them, and the bootstrap's error against the
// spread of independent datasets.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/nonlocal_phases.hpp"
#include "test_analysis_support.hpp"

using namespace granflow;
using namespace granflow::analysis;
using granflow::test::gaussian;

namespace {

constexpr double kDensity = 1.0 / (3.14159265358979323846 / 4.0 * 13.0 / 12.0);
constexpr std::size_t kBins = 19;  // centres -9 .. 9 (d), the band |y| <= 6 well inside

std::vector<double> bin_centres() {
  std::vector<double> y;
  for (std::size_t b = 0; b < kBins; ++b) y.push_back(-9.0 + static_cast<double>(b));
  return y;
}

/// u(y) = g (y + k y^3 / 6), so that du/dy = g (1 + k y^2 / 2) and kappa = k. The local fits
/// (five bins of width h = 1, quadratic, equal weights) differentiate the cubic with the
/// Savitzky-Golay filter (-2, -1, 0, 1, 2) / (10 h), which gives d(y^3)/dy = 3 y^2 + 3.4 h^2
/// (sum of i^4 over the window: 34). So gamma = g (1 + 17 k h^2 / 30 + k y^2 / 2) at every bin
/// of the band, an even quadratic that the quartic fit reproduces, and at constant P the
/// estimator gives kappa = k / (1 + 17 k / 30) exactly: measured(k).
double velocity(double y, double g, double k) { return g * (y + k * y * y * y / 6.0); }
double measured(double k) { return k / (1.0 + 17.0 * k / 30.0); }

/// A state point with \a halves half periods: kappa(t) and Delta mu(t) per sample. Every bin's
/// u carries Gaussian noise of sd \a u_noise drawn from \a rng, or without one an offset
/// +-u_noise alternating over half periods: a shift of u that leaves kappa and, with an even
/// number of half periods, every bin the same standard error (so equal fit weights).
struct Profiles {
  std::vector<double> t;
  CentralCycles central;
  ProfileCycles profiles;
};

Profiles build(const std::vector<double>& kappa, const std::vector<double>& delta_mu,
               std::size_t halves, double u_noise, Rng* rng) {
  const std::size_t n = kappa.size();
  const double pressure = 100.0, inertial = 0.05;
  const double gamma = inertial * std::sqrt(pressure / kDensity);
  const double mu = mu_of_i(kPaperMuOfI, inertial);
  Profiles p;
  for (std::size_t j = 0; j < n; ++j) p.t.push_back(0.1 * static_cast<double>(j + 1));
  const CycleMatrix shape{halves, n, std::vector<double>(halves * n)};
  for (CycleMatrix* m : {&p.central.phi_c, &p.central.pressure, &p.central.shear_stress,
                         &p.central.shear_rate, &p.central.wall_pressure})
    *m = shape;
  p.profiles.y = bin_centres();
  p.profiles.u.assign(kBins, shape);
  p.profiles.pressure.assign(kBins, shape);
  for (std::size_t h = 0; h < halves; ++h)
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t at = h * n + j;
      p.central.phi_c.values[at] = 0.8;
      p.central.pressure.values[at] = p.central.wall_pressure.values[at] = pressure;
      p.central.shear_rate.values[at] = gamma;
      // Delta mu = (mu(I_c) - mu_c) / mu(I_c) exactly.
      p.central.shear_stress.values[at] = pressure * mu * (1.0 - delta_mu[j]);
      for (std::size_t b = 0; b < kBins; ++b) {
        const double noise = rng ? u_noise * gaussian(*rng) : (h % 2 ? -u_noise : u_noise);
        // The profile's own shear rate, so that I(0) is the central band's; a NaN kappa
        // makes a sample without shear (u = 0: I(0) = 0, kappa undefined).
        p.profiles.u[b].values[at] =
            std::isnan(kappa[j]) ? 0.0 : velocity(p.profiles.y[b], gamma, kappa[j]) + noise;
        p.profiles.pressure[b].values[at] = pressure;
      }
    }
  return p;
}

NonlocalCollapse chi_of(double a, double b) {
  NonlocalCollapse c;
  c.a = {a, 0.4};
  c.b = {b, 0.3};
  c.covariance_ab = 0.05;
  c.quality.status = FitStatus::kOk;
  return c;
}

}  // namespace

TEST_CASE("kappa of a profile whose kappa is known in closed form", "[analysis][kappa]") {
  const std::vector<double> y = bin_centres();
  for (double k : {0.0, 0.02, -0.015, 0.1}) {
    std::vector<double> u, e(kBins, 0.01), p(kBins, 250.0);
    for (double v : y) u.push_back(velocity(v, 3.0, k));
    CHECK(kappa_of_profile(y, u, e, p, kDensity, 12.0) == Approx(measured(k)).margin(1e-12));
    // kappa is a ratio: the scale of u and of P leaves it.
    for (double& v : u) v *= 7.0;
    for (double& v : p) v *= 3.0;
    CHECK(kappa_of_profile(y, u, e, p, kDensity, 12.0) == Approx(measured(k)).margin(1e-12));
    // P(y) = P0 (1 + c y^2)^-1 makes I(y) = I(0) (1 + c y^2)^(1/2) (1 + ...) at k = 0: a
    // positive curvature of about c.
    if (k == 0.0) {
      for (std::size_t b = 0; b < kBins; ++b) p[b] = 250.0 / (1.0 + 1e-3 * y[b] * y[b]);
      CHECK(kappa_of_profile(y, u, e, p, kDensity, 12.0) == Approx(1e-3).epsilon(0.05));
    }
  }
  // The series of the half-period means: per sample, the mean profile's kappa.
  const Profiles s = build({0.01, 0.03, -0.02}, {0.0, 0.0, 0.0}, 4, 1e-3, nullptr);
  const std::vector<double> k = kappa_series(s.profiles, kDensity, 12.0);
  REQUIRE(k.size() == 3);
  CHECK(k[0] == Approx(measured(0.01)).margin(1e-12));
  CHECK(k[1] == Approx(measured(0.03)).margin(1e-12));
  CHECK(k[2] == Approx(measured(-0.02)).margin(1e-12));
}

TEST_CASE("the second phase against chi(kappa): local and non-local closed forms",
          "[analysis][kappa]") {
  // Five samples each: the first phase (kappa K1, Delta mu = chi(K1)), the second-phase
  // window (kappa K2) and the plateau (kappa 0, Delta mu = the law's misfit m0).
  const double k1 = 0.15, k2 = 0.02, m0 = 0.004;
  const double k1m = measured(k1), k2m = measured(k2);  // what the estimator sees
  const NonlocalCollapse chi = chi_of(8.0, 2.0);
  const SampleRange first{0, 5}, second{5, 10}, plateau{10, 15};
  auto series = [&](double second_delta_mu) {
    std::vector<double> kappa, dmu;
    for (int j = 0; j < 15; ++j) {
      kappa.push_back(j < 5 ? k1 : j < 10 ? k2 : 0.0);
      dmu.push_back(j < 5 ? chi.at(k1m) + m0 : j < 10 ? second_delta_mu : m0);
    }
    return std::make_pair(kappa, dmu);
  };
  BootstrapOptions b;
  b.resamples = 20;
  // chi's parameter error of chi(K2) - chi(0), first order with the covariance.
  const double den = 1.0 + 2.0 * k2m;
  const double ga = k2m / den, gb = -8.0 * k2m * k2m / (den * den);
  const double param = std::sqrt(ga * ga * 0.16 + gb * gb * 0.09 + 2.0 * ga * gb * 0.05);
  for (bool nonlocal : {false, true}) {
    INFO((nonlocal ? "non-local" : "local") << " second phase");
    const auto [kappa, dmu] = series(nonlocal ? chi.at(k2m) + m0 : m0);
    const Profiles p = build(kappa, dmu, 4, 1e-3, nullptr);
    const SecondPhaseNonlocality r = second_phase_nonlocality(
        p.t, p.central, p.profiles, kPaperMuOfI, chi, kDensity, 12.0, first, second, plateau, b);
    REQUIRE(r.departure.quality.usable());
    CHECK(r.kappa_first.value == Approx(k1m).margin(1e-10));
    CHECK(r.kappa_second.value == Approx(k2m).margin(1e-10));
    CHECK(r.kappa_plateau.value == Approx(0.0).margin(1e-10));
    CHECK(r.kappa_change.value == Approx(k2m).margin(1e-10));
    CHECK(r.kappa_ratio.value == Approx(k2m / k1m).epsilon(1e-9));
    CHECK(r.chi_change.value == Approx(8.0 * k2m / den).epsilon(1e-9));
    CHECK(r.delta_mu_second.value == Approx(nonlocal ? chi.at(k2m) + m0 : m0).margin(1e-12));
    // Local: Delta mu stays at the law's misfit, chi predicted it to move by chi(K2).
    CHECK(r.delta_mu_change.value == Approx(nonlocal ? chi.at(k2m) : 0.0).margin(1e-12));
    CHECK(r.departure.value == Approx(nonlocal ? 0.0 : -chi.at(k2m)).margin(1e-10));
    // Half periods that differ by a shift of u: no scatter of kappa or Delta mu, the error
    // is chi's alone.
    CHECK(r.departure.standard_error == Approx(0.0).margin(1e-12));
    CHECK(r.chi_change_parameter_error == Approx(param).epsilon(1e-9));
    CHECK(r.departure_error == Approx(param).epsilon(1e-9));
  }
  // Bad input says which.
  const auto [kappa, dmu] = series(m0);
  const Profiles p = build(kappa, dmu, 4, 1e-3, nullptr);
  const SecondPhaseNonlocality empty = second_phase_nonlocality(
      p.t, p.central, p.profiles, kPaperMuOfI, chi, kDensity, 12.0, first, {7, 7}, plateau, b);
  CHECK(empty.departure.quality.status == FitStatus::kInvalidInput);
  CHECK(empty.kappa_first.quality.reason == "the second-phase window has no samples");
  const SecondPhaseNonlocality beyond = second_phase_nonlocality(
      p.t, p.central, p.profiles, kPaperMuOfI, chi, kDensity, 12.0, first, second, {10, 16}, b);
  CHECK(beyond.departure.quality.reason.find("beyond") != std::string::npos);
  NonlocalCollapse unfitted = chi;
  unfitted.quality.status = FitStatus::kTooFewPoints;
  const SecondPhaseNonlocality no_chi = second_phase_nonlocality(
      p.t, p.central, p.profiles, kPaperMuOfI, unfitted, kDensity, 12.0, first, second, plateau, b);
  CHECK(no_chi.chi_change.quality.reason == "no chi(kappa) fit of the first phase");
}

TEST_CASE(
    "the second phase against chi(kappa): per-sample chi, a plateau with kappa, a "
    "sample without kappa",
    "[analysis][kappa]") {
  // The window's kappa alternates 0.01 and 0.05 (mean 0.03) over a plateau at 0.01, and the
  // first phase has two samples at the turn without a resolved shear: chi's prediction is
  // the mean of chi over the window's samples, not chi of their mean (chi is concave); the
  // samples without kappa are left out of every resample and counted; chi's parameter error
  // is the finite-difference gradient of that prediction in (a, b) with their covariance.
  const NonlocalCollapse chi = chi_of(8.0, 2.0);
  std::vector<double> kappa, dmu;
  for (int j = 0; j < 15; ++j) {
    kappa.push_back(j == 0 ? std::nan("") : j < 5 ? 0.2 : j < 10 ? (j % 2 ? 0.01 : 0.05) : 0.01);
    dmu.push_back(0.0);
  }
  Profiles p = build(kappa, dmu, 4, 1e-3, nullptr);
  // And at the second sample only one half period shears: the mean profile has a kappa,
  // but every resample without that half period has none, so it is left out too.
  for (CycleMatrix& u : p.profiles.u)
    for (std::size_t h = 1; h < 4; ++h) u.values[h * 15 + 1] = 0.0;
  BootstrapOptions b;
  b.resamples = 20;
  const SecondPhaseNonlocality r = second_phase_nonlocality(
      p.t, p.central, p.profiles, kPaperMuOfI, chi, kDensity, 12.0, {0, 5}, {5, 10}, {10, 15}, b);
  REQUIRE(r.departure.quality.usable());
  CHECK(r.skipped_samples == 2);
  CHECK(r.departure.failed == 0);
  CHECK(r.kappa_first.value == Approx(measured(0.2)).epsilon(1e-9));  // the median
  auto prediction = [&](const NonlocalCollapse& c) {
    double window = 0.0;
    for (int j = 5; j < 10; ++j) window += c.at(measured(kappa[j])) / 5.0;
    return window - c.at(measured(0.01));
  };
  CHECK(r.chi_change.value == Approx(prediction(chi)).epsilon(1e-9));
  CHECK(r.chi_change.value < chi.at(r.kappa_second.value) - chi.at(r.kappa_plateau.value));
  CHECK(r.departure.value == Approx(-prediction(chi)).epsilon(1e-9));
  const double h = 1e-6;
  auto shifted = [&](double da, double db) {
    NonlocalCollapse c = chi;
    c.a.value += da;
    c.b.value += db;
    return c;
  };
  const double ga = (prediction(shifted(h, 0)) - prediction(shifted(-h, 0))) / (2.0 * h);
  const double gb = (prediction(shifted(0, h)) - prediction(shifted(0, -h))) / (2.0 * h);
  const double var = ga * ga * 0.16 + gb * gb * 0.09 + 2.0 * ga * gb * 0.05;
  CHECK(r.chi_change_parameter_error == Approx(std::sqrt(var)).epsilon(1e-5));
  // A window whose every sample lacks kappa leaves no test.
  std::vector<double> none = kappa;
  for (int j = 10; j < 15; ++j) none[j] = std::nan("");
  const Profiles q = build(none, dmu, 4, 1e-3, nullptr);
  CHECK(second_phase_nonlocality(q.t, q.central, q.profiles, kPaperMuOfI, chi, kDensity, 12.0,
                                 {0, 5}, {5, 10}, {10, 15}, b)
            .departure.quality.status == FitStatus::kInvalidInput);
}

TEST_CASE("the bootstrap error of kappa is the spread of independent datasets",
          "[analysis][kappa][coverage]") {
  // Independent Gaussian noise on every bin's u per half period and sample: the reference
  // is the standard deviation of the estimator over independent datasets.
  const double k2 = 0.02;
  std::vector<double> kappa, dmu(15, 0.0);
  for (int j = 0; j < 15; ++j) kappa.push_back(j < 5 ? 0.15 : j < 10 ? k2 : 0.0);
  const NonlocalCollapse chi = chi_of(8.0, 2.0);
  BootstrapOptions b;
  b.resamples = 100;
  Rng rng(5);
  const int datasets = 60;
  double sum = 0.0, sum2 = 0.0, mean_error = 0.0;
  // And kappa at one sample of the window (kappa_bootstrap, fig. 4b's error).
  double one = 0.0, one2 = 0.0, one_error = 0.0;
  for (int d = 0; d < datasets; ++d) {
    const Profiles p = build(kappa, dmu, 32, 0.05, &rng);
    const std::vector<BootstrapEstimate> per_sample =
        kappa_bootstrap(p.profiles, kDensity, 12.0, b);
    REQUIRE(per_sample.size() == 15);
    CHECK(per_sample[7].value == kappa_series(p.profiles, kDensity, 12.0)[7]);
    one += per_sample[7].value;
    one2 += per_sample[7].value * per_sample[7].value;
    one_error += per_sample[7].standard_error / datasets;
    const SecondPhaseNonlocality r = second_phase_nonlocality(
        p.t, p.central, p.profiles, kPaperMuOfI, chi, kDensity, 12.0, {0, 5}, {5, 10}, {10, 15}, b);
    REQUIRE(r.kappa_change.quality.usable());
    sum += r.kappa_change.value;
    sum2 += r.kappa_change.value * r.kappa_change.value;
    mean_error += r.kappa_change.standard_error / datasets;
  }
  const double mean = sum / datasets;
  const double sd = std::sqrt((sum2 - datasets * mean * mean) / (datasets - 1));
  INFO("bootstrap error " << mean_error << ", spread " << sd << ", mean " << mean);
  CHECK(sd > 1e-4);  // the noise matters at all
  CHECK(mean == Approx(measured(k2)).margin(3.0 * sd / std::sqrt(datasets)));
  // The sd of 60 datasets is known to about 9 %.
  CHECK(mean_error == Approx(sd).epsilon(0.25));
  const double one_sd = std::sqrt((one2 - one * one / datasets) / (datasets - 1));
  INFO("one sample: bootstrap error " << one_error << ", spread " << one_sd);
  CHECK(one_error == Approx(one_sd).epsilon(0.25));
  CHECK(one_sd > sd);  // a single sample scatters more than the window's mean
}

TEST_CASE("the collapse's bootstrap: the fit task's estimator, with errors from the half periods",
          "[analysis][kappa][coverage]") {
  // Three state points, 20 samples each (t = 0.1 .. 2), kappa(t) = K exp(-t / 0.5) with
  // K = 0.2, 0.3, 0.4, Delta mu = chi(kappa as measured) with a = 8, b = 2, and phi_c with
  // its maximum at t = 1 (the first phase: samples 0 .. 9). Each half period's Delta mu
  // carries an offset of its own, constant along t (sd 0.02): a state point's first-phase
  // samples share it, so the fit's own errors, which take them as independent, are too
  // small, while the bootstrap over half periods sees it. The reference is the spread of a
  // over independent datasets (as for kappa above).
  const NonlocalCollapse chi = chi_of(8.0, 2.0);
  const double pressure = 100.0, mu = mu_of_i(kPaperMuOfI, 0.05);  // build()'s
  BootstrapOptions b;
  b.resamples = 60;
  Rng rng(11);
  const int datasets = 30;
  const std::size_t halves = 8, samples = 20;
  double sum = 0.0, sum2 = 0.0, boot_error = 0.0, fit_error = 0.0;
  for (int d = 0; d < datasets; ++d) {
    std::vector<Profiles> ps;
    for (double amplitude : {0.2, 0.3, 0.4}) {
      std::vector<double> kappa, dmu;
      for (std::size_t j = 0; j < samples; ++j) {
        kappa.push_back(amplitude * std::exp(-0.1 * static_cast<double>(j + 1) / 0.5));
        dmu.push_back(chi.at(measured(kappa.back())));
      }
      Profiles p = build(kappa, dmu, halves, 1e-3, nullptr);
      for (std::size_t h = 0; h < halves; ++h) {
        const double offset = 0.02 * gaussian(rng);
        for (std::size_t j = 0; j < samples; ++j) {
          const std::size_t at = h * samples + j;
          p.central.shear_stress.values[at] = pressure * mu * (1.0 - dmu[j] - offset);
          const double x = (p.t[j] - 1.0) / 0.4;
          p.central.phi_c.values[at] = 0.8 + 0.01 * std::exp(-x * x);
        }
      }
      ps.push_back(std::move(p));
    }
    // The fit task's collapse, by hand (fit_task.cpp): estimate_relaxation, kappa_series,
    // add_first_phase, fit_nonlocal_collapse.
    CollapsePoints pts;
    std::vector<CollapseSource> sources;
    for (std::size_t k = 0; k < ps.size(); ++k) {
      const CentralRelaxation rel =
          estimate_relaxation(ps[k].t, ps[k].central, kPaperMuOfI, kDensity);
      REQUIRE(rel.fits.peak.quality.usable());
      REQUIRE(rel.fits.peak.index == 9);
      add_first_phase(pts, k, ps[k].t, kappa_series(ps[k].profiles, kDensity, 12.0),
                      rel.series.delta_mu, rel.series.delta_mu_sem, rel.fits.peak,
                      rel.first_phase_start);
      sources.push_back({&ps[k].t, &ps[k].central, &ps[k].profiles, kDensity, {}});
    }
    const NonlocalCollapse fit = fit_nonlocal_collapse(pts);
    REQUIRE(fit.quality.usable());
    const CollapseBootstrap boot = bootstrap_collapse(sources, kPaperMuOfI, 12.0, {}, b);
    REQUIRE(boot.quality.usable());
    CHECK(boot.a == fit.a.value);  // the same estimator, bit for bit
    CHECK(boot.b == fit.b.value);
    CHECK(boot.resamples + boot.failed == b.resamples);
    CHECK(boot.covariance_ab > 0.0);  // a higher a is offset by a higher b
    if (d == 0) {
      // A state point without a maximum (phi_c constant) is not in the fit, nor in the
      // bootstrap: the same result, draw for draw.
      std::vector<double> kappa(samples, 0.1), dmu(samples, 0.5);
      const Profiles flat = build(kappa, dmu, halves, 1e-3, nullptr);
      std::vector<CollapseSource> more = sources;
      more.insert(more.begin() + 1, {&flat.t, &flat.central, &flat.profiles, kDensity, {}});
      const CollapseBootstrap same = bootstrap_collapse(more, kPaperMuOfI, 12.0, {}, b);
      CHECK(same.a == boot.a);
      CHECK(same.a_error == boot.a_error);
      CHECK(same.covariance_ab == boot.covariance_ab);
    }
    sum += fit.a.value;
    sum2 += fit.a.value * fit.a.value;
    boot_error += boot.a_error / datasets;
    fit_error += fit.a.error / datasets;
  }
  const double mean = sum / datasets;
  const double sd = std::sqrt((sum2 - datasets * mean * mean) / (datasets - 1));
  INFO("a: bootstrap error " << boot_error << ", fit error " << fit_error << ", spread " << sd
                             << ", mean " << mean);
  CHECK(mean == Approx(8.0).margin(3.0 * sd / std::sqrt(datasets)));
  // The sd of 30 datasets is known to about 13 %; a bootstrap over 8 half periods is low by
  // sqrt(7 / 8).
  CHECK(boot_error == Approx(sd).epsilon(0.35));
  // What the bootstrap mends: the fit's own error is half the spread here (0.068 against
  // 0.140; the bootstrap's 0.136).
  CHECK(fit_error < 0.7 * sd);
}
