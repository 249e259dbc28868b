#include "granflow/analysis/relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "fit_support.hpp"

namespace granflow::analysis {

double ExponentialFit::at(double t) const {
  return amplitude.value * std::exp(-rate.value * (t - time_origin)) + offset.value;
}

namespace {

/// Best (A, k[, c]) on a scan of the rate k with A (and c) solved by weighted linear least
/// squares at each k; k spans +-[0.05, 200] / (time span), so growth is found too.
std::vector<double> scan_start(const std::vector<double>& t, const std::vector<double>& y,
                               const std::vector<double>& w, double t0, bool offset) {
  const auto [lo, hi] = std::minmax_element(t.begin(), t.end());
  const double span = std::max(*hi - *lo, 1e-300);
  std::vector<double> best = {y.front(), 1.0 / span, 0.0};
  double best_ssr = INFINITY;
  constexpr int kSteps = 80;
  for (int sign = -1; sign <= 1; sign += 2)
    for (int j = 0; j <= kSteps; ++j) {
      const double k = sign * 0.05 / span * std::pow(4000.0, static_cast<double>(j) / kSteps);
      // Normal equations of y = A e + c: [See Sec; Sec Sc] [A; c] = [Sey; Sy].
      double see = 0, se = 0, s1 = 0, sey = 0, sy = 0, syy = 0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        const double e = std::exp(-k * (t[i] - t0));
        see += w[i] * e * e;
        se += w[i] * e;
        s1 += w[i];
        sey += w[i] * e * y[i];
        sy += w[i] * y[i];
        syy += w[i] * y[i] * y[i];
      }
      double a = 0.0, c = 0.0;
      if (offset) {
        const double det = see * s1 - se * se;
        if (!(std::abs(det) > 1e-14 * see * s1)) continue;
        a = (sey * s1 - se * sy) / det;
        c = (see * sy - se * sey) / det;
      } else {
        if (!(see > 0.0) || !std::isfinite(see)) continue;
        a = sey / see;
      }
      // SSR = Syy - A Sey - c Sy at the linear optimum.
      const double ssr = syy - a * sey - c * sy;
      if (std::isfinite(ssr) && ssr < best_ssr) {
        best_ssr = ssr;
        best = {a, k, c};
      }
    }
  if (!offset) best.pop_back();
  return best;
}

}  // namespace

ExponentialFit fit_exponential(const std::vector<double>& t, const std::vector<double>& y,
                               const std::vector<double>& y_error,
                               const ExponentialOptions& options) {
  ExponentialFit out;
  out.time_origin = options.time_origin;
  out.offset = options.offset ? Estimate{} : Estimate{0.0, 0.0};
  const std::size_t p = options.offset ? 3 : 2;
  out.quality = detail::check_points(t, y, y_error, p);
  if (!out.quality.usable()) return out;
  const std::vector<double> w = detail::weights_of(y_error, t.size());
  const double t0 = options.time_origin;
  const detail::ModelFunction model = [t0, p](const double* q, double x, double* g) {
    const double e = std::exp(-q[1] * (x - t0));
    g[0] = e;
    g[1] = -q[0] * (x - t0) * e;
    if (p == 3) g[2] = 1.0;
    return q[0] * e + (p == 3 ? q[2] : 0.0);
  };
  detail::NonlinearSolution sol =
      detail::solve_nonlinear(model, p, t, y, w, scan_start(t, y, w, t0, options.offset), 500);
  if (!sol.converged) {
    detail::fail(out.quality, sol.failure(), sol.reason);
    return out;
  }
  const double k = sol.params[1];
  out.quality.chi_squared = sol.chi_squared;
  const auto err = detail::standard_errors(out.quality, sol.covariance, p, !y_error.empty());
  std::vector<double> fitted(t.size()), g(p);
  for (std::size_t i = 0; i < t.size(); ++i) fitted[i] = model(sol.params.data(), t[i], g.data());
  detail::goodness(out.quality, y, fitted, w);
  if (!(k > 0.0)) {
    detail::fail(out.quality, FitStatus::kNotDecaying,
                 "the signal grows or stays flat: fitted 1/tau = " + std::to_string(k));
    return out;
  }
  if (out.quality.dof > 0 && !y_error.empty() && !(out.quality.p_value >= options.min_p_value)) {
    detail::fail(out.quality, FitStatus::kNotExponential,
                 "chi^2 = " + detail::format_number(out.quality.chi_squared) + " for " +
                     std::to_string(out.quality.dof) +
                     " dof (p = " + detail::format_number(out.quality.p_value) + " below " +
                     detail::format_number(options.min_p_value) +
                     "): the residuals exceed the points' errors, not an exponential decay");
    return out;
  }
  if (out.quality.dof > 0 && y_error.empty() && !(out.quality.r_squared >= options.min_r_squared)) {
    detail::fail(out.quality, FitStatus::kNotExponential,
                 "R^2 = " + detail::format_number(out.quality.r_squared) + " below " +
                     detail::format_number(options.min_r_squared) +
                     " (no errors given): not an exponential decay");
    return out;
  }
  out.amplitude = {sol.params[0], err[0]};
  out.rate = {k, err[1]};
  out.tau = {1.0 / k, err[1] / (k * k)};
  if (options.offset) out.offset = {sol.params[2], err[2]};
  return out;
}

PeakEstimate find_maximum(const std::vector<double>& t, const std::vector<double>& y) {
  PeakEstimate out;
  out.quality = detail::check_points(t, y, {}, 3);
  if (!out.quality.usable()) return out;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1])) {
      detail::fail(out.quality, FitStatus::kInvalidInput, "times are not strictly increasing");
      return out;
    }
  const std::size_t i = std::max_element(y.begin(), y.end()) - y.begin();
  out.index = i;
  out.sample_time = t[i];
  out.sample_value = y[i];
  if (i == 0 || i + 1 == y.size()) {
    detail::fail(out.quality, FitStatus::kNoMaximum,
                 i == 0 ? "the largest value is the first sample: no rise to a maximum"
                        : "the largest value is the last sample: still rising at the end");
    return out;
  }
  // Parabola through (a, fa), (b, fb), (c, fc): vertex (NR eq. 10.2.1).
  const double a = t[i - 1], b = t[i], c = t[i + 1];
  const double fa = y[i - 1], fb = y[i], fc = y[i + 1];
  const double num = (b - a) * (b - a) * (fb - fc) - (b - c) * (b - c) * (fb - fa);
  const double den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
  out.time = b - 0.5 * num / den;
  // Lagrange form of the same parabola at the vertex.
  const double x = out.time;
  out.value = fa * (x - b) * (x - c) / ((a - b) * (a - c)) +
              fb * (x - a) * (x - c) / ((b - a) * (b - c)) +
              fc * (x - a) * (x - b) / ((c - a) * (c - b));
  out.quality.status = FitStatus::kOk;
  return out;
}

namespace {

/// Samples [first, last] of t, y and (if given) the errors.
void take(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>& e,
          std::size_t first, std::size_t last, std::vector<double>& ts, std::vector<double>& ys,
          std::vector<double>& es) {
  for (std::size_t i = first; i <= last && i < t.size(); ++i) {
    ts.push_back(t[i]);
    ys.push_back(y[i]);
    if (!e.empty()) es.push_back(e[i]);
  }
}

/// True when y (and e, if given) have one value per time.
bool sizes_match(const std::vector<double>& t, const std::vector<double>& y,
                 const std::vector<double>& e) {
  return y.size() == t.size() && (e.empty() || e.size() == t.size());
}

}  // namespace

std::size_t shear_turned_index(const std::vector<double>& i_c, const std::vector<double>& mu_c,
                               std::size_t until) {
  std::size_t start = 0;
  for (std::size_t i = 0; i <= until && i < i_c.size() && i < mu_c.size(); ++i)
    if (!(i_c[i] > 0.0) || !(mu_c[i] > 0.0)) start = i + 1;
  return start;
}

ExponentialFit fit_first_phase(const std::vector<double>& t, const std::vector<double>& delta_mu,
                               const std::vector<double>& delta_mu_error, const PeakEstimate& peak,
                               const ExponentialOptions& options, std::size_t start) {
  ExponentialFit out;
  if (!peak.quality.usable()) {
    out.quality = peak.quality;
    out.quality.reason = "no first phase: " + peak.quality.reason;
    return out;
  }
  if (!sizes_match(t, delta_mu, delta_mu_error) || peak.index >= t.size()) {
    detail::fail(out.quality, FitStatus::kInvalidInput,
                 "Delta mu, its errors and the times differ in size");
    return out;
  }
  std::size_t first = start;
  while (first < t.size() && !(t[first] > 0.0)) ++first;
  if (first > peak.index) {
    detail::fail(out.quality, FitStatus::kTooFewPoints,
                 "the flow in the centre turns only at or after the maximum of phi_c");
    return out;
  }
  std::vector<double> ts, ys, es;
  take(t, delta_mu, delta_mu_error, first, peak.index, ts, ys, es);
  ExponentialOptions o = options;
  o.time_origin = 0.0;
  return fit_exponential(ts, ys, es, o);
}

ExponentialFit fit_tail(const std::vector<double>& t, const std::vector<double>& phi_c,
                        const std::vector<double>& phi_c_error, const PeakEstimate& peak,
                        double delay, TailAsymptote asymptote, const Estimate& given,
                        const ExponentialOptions& options) {
  ExponentialFit out;
  if (!peak.quality.usable()) {
    out.quality = peak.quality;
    out.quality.reason = "no tail after a maximum: " + peak.quality.reason;
    return out;
  }
  if (!sizes_match(t, phi_c, phi_c_error) || peak.index >= t.size()) {
    detail::fail(out.quality, FitStatus::kInvalidInput,
                 "phi_c, its errors and the times differ in size");
    return out;
  }
  if (!(delay >= 0.0)) {
    detail::fail(out.quality, FitStatus::kInvalidInput,
                 "the tail delay is negative or undefined: " + std::to_string(delay));
    return out;
  }
  const bool fitted = asymptote == TailAsymptote::kFitted;
  if (!fitted && !std::isfinite(given.value)) {
    detail::fail(out.quality, FitStatus::kIllPosed, "no relaxed value of phi_c to relax to");
    return out;
  }
  std::size_t first = peak.index;
  while (first < t.size() && t[first] < peak.sample_time + delay) ++first;
  std::vector<double> ts, ys, es;
  take(t, phi_c, phi_c_error, first, t.size() - 1, ts, ys, es);
  ExponentialOptions o = options;
  o.time_origin = peak.time;
  o.offset = fitted;
  if (fitted) return fit_exponential(ts, ys, es, o);
  auto relative = [&](double c) {
    std::vector<double> shifted = ys;
    for (double& v : shifted) v -= c;
    return fit_exponential(ts, shifted, es, o);
  };
  out = relative(given.value);
  out.offset = given;
  const double sc = std::isfinite(given.error) ? given.error : 0.0;
  if (out.quality.usable() && sc > 0.0) {
    // First-order propagation of the asymptote's error, by central differences.
    const ExponentialFit up = relative(given.value + sc), down = relative(given.value - sc);
    if (up.quality.usable() && down.quality.usable()) {
      const double dtau = 0.5 * (up.tau.value - down.tau.value);
      out.tau.error = std::hypot(out.tau.error, dtau);
      out.rate.error = out.tau.error / (out.tau.value * out.tau.value);
    } else {
      detail::fail(out.quality, FitStatus::kIllPosed,
                   "the tail is not exponential within the error of its asymptote");
    }
  }
  return out;
}

RelaxationFits fit_relaxation(const std::vector<double>& t, const std::vector<double>& delta_mu,
                              const std::vector<double>& phi_c,
                              const std::vector<double>& delta_mu_error,
                              const std::vector<double>& phi_c_error,
                              const RelaxationOptions& options) {
  RelaxationFits out;
  out.peak = find_maximum(t, phi_c);
  out.tau1 = fit_first_phase(t, delta_mu, delta_mu_error, out.peak, options.first_phase,
                             options.first_phase_start);
  double delay = 0.0;
  if (options.tail_delay > 0.0) {
    if (!out.tau1.quality.usable()) {
      out.tau2.quality = out.tau1.quality;
      detail::fail(out.tau2.quality, FitStatus::kIllPosed,
                   "the tail starts tail_delay tau_1 after the maximum, and tau_1 is not "
                   "fitted: " +
                       out.tau1.quality.reason);
      return out;
    }
    delay = options.tail_delay * out.tau1.tau.value;
  }
  if (out.peak.quality.usable()) out.tail_start = out.peak.sample_time + delay;
  out.tau2 = fit_tail(t, phi_c, phi_c_error, out.peak, delay, options.asymptote,
                      options.given_asymptote, options.tail);
  return out;
}

}  // namespace granflow::analysis
