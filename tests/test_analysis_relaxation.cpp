// Relaxation after a reversal: exponential fits, the maximum of phi_c, two-phase synthetic
// relaxations, the time-scale laws across state points and the non-local collapse.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/analysis/relaxation.hpp"
#include "granflow/analysis/scaling.hpp"
#include "test_analysis_support.hpp"

using namespace granflow;
using namespace granflow::analysis;
using granflow::test::Coverage;
using granflow::test::gaussian;
using granflow::test::linspace;

namespace {

/// Log-spaced sample times after a reversal (the manifests' default spacing), in 1/gamma_w.
std::vector<double> log_times(double first, double last, std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i)
    t[i] = first * std::pow(last / first, static_cast<double>(i) / (static_cast<double>(n) - 1.0));
  return t;
}

/// A synthetic two-phase relaxation: Delta mu = A1 exp(-t / tau1); phi_c rises from its
/// steady value and falls back, phi_c - phi_ss = B (exp(-t / tau2) - exp(-t / tau1)), with
/// its maximum at t* = ln(tau2 / tau1) tau1 tau2 / (tau2 - tau1).
struct TwoPhase {
  double tau1 = 0.3, tau2 = 3.0, a1 = 0.4, b = 0.02, phi_ss = 0.79;
  double delta_mu(double t) const { return a1 * std::exp(-t / tau1); }
  double phi(double t) const { return phi_ss + b * (std::exp(-t / tau2) - std::exp(-t / tau1)); }
  double t_max() const { return std::log(tau2 / tau1) * tau1 * tau2 / (tau2 - tau1); }
  std::vector<double> delta_mu_at(const std::vector<double>& t) const {
    std::vector<double> out;
    for (double v : t) out.push_back(delta_mu(v));
    return out;
  }
  std::vector<double> phi_at(const std::vector<double>& t) const {
    std::vector<double> out;
    for (double v : t) out.push_back(phi(v));
    return out;
  }
};

}  // namespace

TEST_CASE("an exact exponential decay is recovered", "[analysis]") {
  const auto t = linspace(0.0, 5.0, 30);
  std::vector<double> y, y_off;
  for (double v : t) {
    y.push_back(0.3 * std::exp(-v / 1.2));
    y_off.push_back(0.3 * std::exp(-v / 1.2) + 0.05);
  }
  const ExponentialFit f = fit_exponential(t, y);
  REQUIRE(f.quality.status == FitStatus::kOk);
  CHECK(f.tau.value == Approx(1.2).epsilon(1e-8));
  CHECK(f.amplitude.value == Approx(0.3).epsilon(1e-8));
  CHECK(f.at(1.0) == Approx(0.3 * std::exp(-1.0 / 1.2)));
  const ExponentialFit g = fit_exponential(t, y_off, {}, {.offset = true});
  REQUIRE(g.quality.status == FitStatus::kOk);
  CHECK(g.tau.value == Approx(1.2).epsilon(1e-6));
  CHECK(g.offset.value == Approx(0.05).epsilon(1e-6));
  // A time origin moves the amplitude, not tau.
  const ExponentialFit h = fit_exponential(t, y, {}, {.time_origin = 1.0});
  CHECK(h.tau.value == Approx(1.2).epsilon(1e-8));
  CHECK(h.amplitude.value == Approx(0.3 * std::exp(-1.0 / 1.2)).epsilon(1e-8));
}

TEST_CASE("exponential fits: error bars of tau cover the truth about 68%", "[analysis]") {
  // 40 points, dof 38 (37 with offset): expected coverage 0.68.
  const auto t = log_times(0.01, 2.0, 40);
  Rng rng(3);
  Coverage tau, tau_offset, tau_weighted;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> y, yo, yw, err;
    for (double v : t) {
      const double clean = 0.4 * std::exp(-v / 0.3);
      y.push_back(clean + 0.01 * gaussian(rng));
      yo.push_back(clean - 0.02 + 0.01 * gaussian(rng));
      const double s = 0.002 + 0.02 * clean;  // errors shrinking along the decay
      yw.push_back(clean + s * gaussian(rng));
      err.push_back(s);
    }
    const ExponentialFit f = fit_exponential(t, y);
    REQUIRE(f.quality.status == FitStatus::kOk);
    tau.add(f.tau, 0.3);
    tau_offset.add(fit_exponential(t, yo, {}, {.offset = true}).tau, 0.3);
    tau_weighted.add(fit_exponential(t, yw, err).tau, 0.3);
  }
  INFO("coverage tau " << tau.fraction() << ", with offset " << tau_offset.fraction()
                       << ", weighted " << tau_weighted.fraction());
  for (const Coverage* c : {&tau, &tau_offset, &tau_weighted}) {
    CHECK(c->fraction() > 0.55);
    CHECK(c->fraction() < 0.80);
  }
}

TEST_CASE("growing, non-exponential and too short series fail with a reason", "[analysis]") {
  const auto t = linspace(0.0, 3.0, 20);
  std::vector<double> growing, wavy;
  for (double v : t) {
    growing.push_back(0.1 * std::exp(v / 2.0));
    wavy.push_back(std::cos(4.0 * v));
  }
  const ExponentialFit g = fit_exponential(t, growing);
  CHECK(g.quality.status == FitStatus::kNotDecaying);
  CHECK(std::isnan(g.tau.value));
  CHECK_FALSE(g.quality.reason.empty());
  const ExponentialFit w = fit_exponential(t, wavy);
  CHECK((w.quality.status == FitStatus::kNotExponential ||
         w.quality.status == FitStatus::kNotDecaying));
  CHECK(std::isnan(w.tau.value));
  CHECK(fit_exponential({0.0}, {1.0}).quality.status == FitStatus::kTooFewPoints);
  CHECK(fit_exponential({0.0, 1.0}, {1.0, 0.5}, {}, {.offset = true}).quality.status ==
        FitStatus::kTooFewPoints);
  const ExponentialFit two = fit_exponential({0.0, 1.0}, {1.0, 0.5});
  CHECK(two.quality.status == FitStatus::kExactlyDetermined);
  CHECK(two.tau.value == Approx(1.0 / std::log(2.0)));
}

TEST_CASE("the exponential's shape test compares the residuals with the errors, not R^2",
          "[analysis]") {
  // A first phase as the quick study samples it at k_n = 1e6 P_e d (reports/quick, phi_G =
  // 0.782): 11 log-spaced samples from the turn of the flow (t = 0.18) to the maximum of
  // phi_c (t = 0.41), Delta mu falling from 1 with tau_1 = 0.12, each sample's standard
  // error 0.11 (24 cycles). An exact exponential with Gaussian noise of that size: the
  // chi^2 test (p >= 1e-3) rejects 0.1 % of such datasets by construction, while R^2 falls
  // below 0.9 in a large share of them (its expected value here is ~0.87), so the R^2 rule
  // that the fit used before this test called a true exponential "not exponential".
  const auto t = log_times(0.18, 0.41, 11);
  const double tau = 0.12, error = 0.11;
  Rng rng(12);
  int accepted = 0, low_r2 = 0, plateau_rejected = 0;
  const int datasets = 300;
  for (int d = 0; d < datasets; ++d) {
    std::vector<double> y, plateau, e(t.size(), error), small(t.size(), 0.04);
    for (double v : t) {
      y.push_back(std::exp(-(v - 0.18) / tau) + error * gaussian(rng));
      // A plateau at 0.75 until t = 0.3, then a linear drop to 0.05 at the maximum: not an
      // exponential, at the smaller errors of a 1e4 study (0.04).
      const double shape = v < 0.3 ? 0.75 : 0.75 - 0.7 * (v - 0.3) / (0.41 - 0.3);
      plateau.push_back(shape + 0.04 * gaussian(rng));
    }
    const ExponentialFit f = fit_exponential(t, y, e);
    if (f.quality.usable()) ++accepted;
    if (!(f.quality.r_squared >= 0.9)) ++low_r2;
    if (f.quality.usable()) {
      CHECK(f.quality.p_value >= 1e-3);
    } else {
      CHECK(f.quality.status == FitStatus::kNotExponential);
      CHECK(f.quality.reason.find("chi^2") != std::string::npos);
    }
    const ExponentialFit g = fit_exponential(t, plateau, small);
    if (g.quality.status == FitStatus::kNotExponential) ++plateau_rejected;
  }
  INFO(accepted << " of " << datasets << " exact exponentials accepted, " << low_r2
                << " with R^2 < 0.9; " << plateau_rejected << " plateaus rejected");
  CHECK(accepted >= datasets - 3);
  CHECK(low_r2 >= datasets / 4);
  CHECK(plateau_rejected >= datasets * 95 / 100);
  // The threshold is the option: just above this fit's p, the same fit is rejected.
  std::vector<double> y;
  for (double v : t) y.push_back(std::exp(-(v - 0.18) / tau));
  y[3] += 0.1;
  const std::vector<double> e(t.size(), 0.05);
  const ExponentialFit lenient = fit_exponential(t, y, e);
  REQUIRE(lenient.quality.usable());
  ExponentialOptions strict;
  strict.min_p_value = std::nextafter(lenient.quality.p_value, 1.0);
  CHECK(fit_exponential(t, y, e, strict).quality.status == FitStatus::kNotExponential);
  CHECK(fit_exponential(t, y, e, strict.without_shape_test()).quality.usable());
  // Without errors there is no noise scale: R^2 is the test, min_r_squared its threshold.
  ExponentialOptions r2;
  r2.min_r_squared = std::nextafter(fit_exponential(t, y).quality.r_squared, 2.0);
  CHECK(std::isnan(fit_exponential(t, y).quality.p_value));
  CHECK(fit_exponential(t, y, {}, r2).quality.status == FitStatus::kNotExponential);
  CHECK(fit_exponential(t, y, e, r2).quality.usable());
}
TEST_CASE("the maximum: parabola vertex, or no maximum", "[analysis]") {
  // Three samples of -(t - 1.3)^2 + 2 on uneven spacing: the vertex is exact.
  const std::vector<double> t = {0.1, 0.5, 1.0, 1.7, 3.0};
  std::vector<double> y;
  for (double v : t) y.push_back(2.0 - (v - 1.3) * (v - 1.3));
  const PeakEstimate p = find_maximum(t, y);
  REQUIRE(p.quality.status == FitStatus::kOk);
  CHECK(p.index == 2);  // y = 1.91 at t = 1.0, 1.84 at t = 1.7
  CHECK(p.time == Approx(1.3));
  CHECK(p.value == Approx(2.0));
  const PeakEstimate falling = find_maximum(t, {5, 4, 3, 2, 1});
  CHECK(falling.quality.status == FitStatus::kNoMaximum);
  CHECK(falling.quality.reason.find("first") != std::string::npos);
  const PeakEstimate rising = find_maximum(t, {1, 2, 3, 4, 5});
  CHECK(rising.quality.status == FitStatus::kNoMaximum);
  CHECK(std::isnan(fit_first_phase(t, y, {}, rising).tau.value));
  CHECK(fit_tail(t, y, {}, falling).quality.status == FitStatus::kNoMaximum);
}

TEST_CASE("two-phase relaxation: tau_1, tau_2 and the maximum are recovered", "[analysis]") {
  const TwoPhase s;
  const auto t = log_times(0.01, 30.0, 80);
  std::vector<double> dm = s.delta_mu_at(t), phi = s.phi_at(t);
  const RelaxationFits exact = fit_relaxation(t, dm, phi);
  REQUIRE(exact.peak.quality.usable());
  CHECK(exact.peak.time == Approx(s.t_max()).epsilon(0.01));
  REQUIRE(exact.tau1.quality.status == FitStatus::kOk);
  CHECK(exact.tau1.tau.value == Approx(s.tau1).epsilon(1e-8));
  REQUIRE(exact.tau2.quality.status == FitStatus::kOk);
  // Right after the maximum the fast term is still tau1 / tau2 = 10% of the slow one: a
  // single exponential from t* is biased; starting 5 tau1 later it is not.
  CHECK(exact.tail_start == exact.peak.sample_time);
  CHECK(std::abs(exact.tau2.tau.value / s.tau2 - 1.0) > 0.01);
  RelaxationOptions later;
  later.tail_delay = 5.0;  // in tau_1
  const RelaxationFits delayed = fit_relaxation(t, dm, phi, {}, {}, later);
  CHECK(delayed.tail_start == Approx(exact.peak.sample_time + 5.0 * s.tau1));
  CHECK(delayed.tau2.tau.value == Approx(s.tau2).epsilon(0.005));
  // The asymptote is the relaxation's own: fitted, it is the steady value of the series.
  CHECK(delayed.tau2.offset.value == Approx(s.phi_ss).epsilon(1e-4));

  // With noise on both series the fits stay within a few error bars.
  Rng rng(42);
  for (std::size_t i = 0; i < t.size(); ++i) {
    dm[i] += 0.01 * gaussian(rng);
    phi[i] += 2e-4 * gaussian(rng);
  }
  const RelaxationFits noisy = fit_relaxation(t, dm, phi, {}, {}, later);
  REQUIRE(noisy.tau1.quality.status == FitStatus::kOk);
  REQUIRE(noisy.tau2.quality.status == FitStatus::kOk);
  CHECK(std::abs(noisy.tau1.tau.value - s.tau1) < 3.0 * noisy.tau1.tau.error);
  CHECK(std::abs(noisy.tau2.tau.value - s.tau2) < 3.0 * noisy.tau2.tau.error);
}

TEST_CASE("tau_2 relaxes to the series' own asymptote, not to a separate steady mean",
          "[analysis]") {
  // The tail relaxes to 0.79; a steady value from elsewhere that is off by 5e-4 (a few
  // standard errors of a short steady run; 2.5 % of the bump) biases a tau_2 fitted towards
  // it by more than 10 %; with the asymptote free, or given as the plateau with its error, it is
  // not.
  const TwoPhase s;
  const auto t = log_times(0.01, 30.0, 80);
  std::vector<double> dm = s.delta_mu_at(t), phi = s.phi_at(t);
  RelaxationOptions o;
  o.tail_delay = 5.0;
  const RelaxationFits free = fit_relaxation(t, dm, phi, {}, {}, o);
  REQUIRE(free.tau2.quality.usable());
  CHECK(free.tau2.tau.value == Approx(s.tau2).epsilon(0.005));
  o.asymptote = TailAsymptote::kGiven;
  o.given_asymptote = {s.phi_ss + 5e-4, 0.0};
  const RelaxationFits wrong = fit_relaxation(t, dm, phi, {}, {}, o);
  REQUIRE(wrong.tau2.quality.usable());
  CHECK(std::abs(wrong.tau2.tau.value / s.tau2 - 1.0) > 0.1);
  // Given exactly, with an error: tau_2 is exact and the error of c enters tau's error.
  o.given_asymptote = {s.phi_ss, 0.0};
  const RelaxationFits given = fit_relaxation(t, dm, phi, {}, {}, o);
  o.given_asymptote = {s.phi_ss, 1e-4};
  const RelaxationFits given_err = fit_relaxation(t, dm, phi, {}, {}, o);
  REQUIRE(given.tau2.quality.usable());
  REQUIRE(given_err.tau2.quality.usable());
  CHECK(given.tau2.tau.value == Approx(s.tau2).epsilon(0.005));
  CHECK(given_err.tau2.tau.value == given.tau2.tau.value);
  CHECK(given_err.tau2.tau.error > given.tau2.tau.error + 0.02 * s.tau2);
  CHECK(given_err.tau2.offset.error == 1e-4);
  // A positive delay needs tau_1: without a first phase the tail is not fitted.
  std::vector<double> flat(t.size(), 0.3);
  o.asymptote = TailAsymptote::kFitted;
  const RelaxationFits no_tau1 = fit_relaxation(t, flat, phi, {}, {}, o);
  CHECK_FALSE(no_tau1.tau1.quality.usable());
  CHECK(no_tau1.tau2.quality.status == FitStatus::kIllPosed);
  CHECK(no_tau1.tau2.quality.reason.find("tail_delay") != std::string::npos);
}

TEST_CASE("the first phase starts once the centre has turned to the new direction", "[analysis]") {
  // Folded series right after a reversal: the centre still flows the old way (I_c < 0,
  // mu_c < 0) until t_turn. There mu(I_c) is on the other branch of the odd law, so Delta mu
  // is not the decaying departure (here: a constant 1.6, like the ~2 mu1 / mu jump). After
  // t_turn Delta mu = A exp(-t / tau1) exactly; the fit must start at the turn to find tau1.
  const TwoPhase s;
  const double t_turn = 0.1;
  const auto t = log_times(0.01, 30.0, 80);
  std::vector<double> dm, phi, i_c, mu_c;
  for (double v : t) {
    const bool turned = v > t_turn;
    dm.push_back(turned ? s.delta_mu(v) : 1.6);
    phi.push_back(s.phi(v));
    i_c.push_back(0.05 * (v - t_turn));
    mu_c.push_back(turned ? 0.3 : -0.2);
  }
  const PeakEstimate peak = find_maximum(t, phi);
  const std::size_t start = shear_turned_index(i_c, mu_c, peak.index);
  REQUIRE(start < t.size());
  CHECK(t[start] > t_turn);
  CHECK(t[start - 1] <= t_turn);
  RelaxationOptions o;
  o.first_phase_start = start;
  const RelaxationFits turned = fit_relaxation(t, dm, phi, {}, {}, o);
  REQUIRE(turned.tau1.quality.status == FitStatus::kOk);
  CHECK(turned.tau1.tau.value == Approx(s.tau1).epsilon(1e-8));
  const RelaxationFits from_zero = fit_relaxation(t, dm, phi);
  CHECK_FALSE((from_zero.tau1.quality.usable() &&
               std::abs(from_zero.tau1.tau.value - s.tau1) < 0.01 * s.tau1));
  // mu_c changing sign later than I_c also delays the start; a centre that never turns before
  // the maximum leaves no first phase.
  mu_c[start] = -0.1;
  CHECK(shear_turned_index(i_c, mu_c, peak.index) == start + 1);
  const std::vector<double> never(t.size(), -1.0);
  CHECK(shear_turned_index(never, mu_c, peak.index) == peak.index + 1);
  o.first_phase_start = peak.index + 1;
  CHECK(fit_relaxation(t, dm, phi, {}, {}, o).tau1.quality.status == FitStatus::kTooFewPoints);
}

TEST_CASE("time-scale laws across state points", "[analysis]") {
  // tau1 = 0.1 + 20 (phi*_G - phi_G), tau2 = 1 + 3000 (phi*_G - phi_G)^(3/2), phi*_G = 0.805.
  const std::vector<double> phi_g = {0.767, 0.776, 0.785, 0.797, 0.803};
  std::vector<double> tau1, tau2, err1, err2;
  for (double p : phi_g) {
    tau1.push_back(0.1 + 20.0 * (0.805 - p));
    tau2.push_back(1.0 + 3000.0 * std::pow(0.805 - p, 1.5));
    err1.push_back(0.01);
    err2.push_back(0.1);
  }
  const LineFit l1 = fit_tau1_law(phi_g, tau1, err1, 0.805);
  REQUIRE(l1.quality.usable());
  CHECK(l1.slope.value == Approx(20.0));
  CHECK(l1.intercept.value == Approx(0.1));
  const LineFit l2 = fit_tau2_law(phi_g, tau2, err2, 0.805);
  REQUIRE(l2.quality.usable());
  CHECK(l2.slope.value == Approx(3000.0));
  CHECK(l2.intercept.value == Approx(1.0));
  const LineFit above = fit_tau2_law({0.79, 0.81}, {1.0, 2.0}, {}, 0.805);
  CHECK(above.quality.status == FitStatus::kInvalidInput);
}

TEST_CASE("non-local collapse: chi(kappa) pooled over state points", "[analysis]") {
  // Three state points whose first phases sample one curve chi = a k / (1 + b |k|).
  const double a = -8.0, b = 12.0;
  CollapsePoints pts;
  Rng rng(8);
  for (std::size_t sp = 0; sp < 3; ++sp) {
    const auto t = log_times(0.01, 5.0, 40);
    std::vector<double> kappa, dm;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double k = -(0.05 + 0.05 * static_cast<double>(sp)) * std::exp(-t[i] / 0.4);
      kappa.push_back(i < 2 ? NAN : k);  // failed kappa fits at the two earliest samples
      dm.push_back(a * k / (1.0 + b * std::abs(k)) + 0.003 * gaussian(rng));
    }
    PeakEstimate peak;
    peak.quality.status = FitStatus::kOk;
    peak.index = 30;  // first phase: samples 0..30
    add_first_phase(pts, sp, t, kappa, dm, {}, peak);
  }
  CHECK(pts.skipped == std::size_t{3} * 2);
  CHECK(pts.kappa.size() == std::size_t{3} * 29);
  const NonlocalCollapse c = fit_nonlocal_collapse(pts);
  REQUIRE(c.quality.status == FitStatus::kOk);
  CHECK(std::abs(c.a.value - a) < 3.0 * c.a.error);
  CHECK(std::abs(c.b.value - b) < 3.0 * c.b.error);
  CHECK(c.scatter == Approx(0.003).epsilon(0.25));
  REQUIRE(c.scatter_by_state_point.size() == 3);
  REQUIRE(c.linear_quality.usable());
  // The small-kappa slope is close to a (the curve bends by b |kappa| <~ 0.5 there).
  CHECK(c.linear_slope.value < 0.0);
  CHECK(c.linear_slope.value > a);
  CHECK(fit_nonlocal_collapse(CollapsePoints{}).quality.status == FitStatus::kTooFewPoints);
}
