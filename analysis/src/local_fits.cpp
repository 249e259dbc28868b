#include "granflow/analysis/local_fits.hpp"

#include <cmath>
#include <string>

#include "fit_support.hpp"

namespace granflow::analysis {

namespace {

/// Index of the first point of the window of \a window points around \a k, kept inside.
std::size_t window_start(std::size_t k, std::size_t window, std::size_t n) {
  const std::size_t half = window / 2;
  std::size_t first = k > half ? k - half : 0;
  if (first + window > n) first = n - window;
  return first;
}

/// Severity order of statuses, to keep the worst one of several local fits.
int severity(FitStatus s) { return s == FitStatus::kOk ? 0 : usable(s) ? 1 : 2; }

}  // namespace

ShearRateProfile shear_rate_profile(const std::vector<double>& y, const std::vector<double>& u,
                                    const std::vector<double>& u_error,
                                    const LocalFitOptions& options) {
  ShearRateProfile out;
  const std::size_t p = options.degree + 1;
  out.quality = detail::check_points(y, u, u_error, std::max<std::size_t>(p, 2));
  if (!out.quality.usable()) return out;
  if (options.degree < 1 || options.window < p) {
    detail::fail(out.quality, FitStatus::kInvalidInput,
                 "a derivative needs degree >= 1 and a window of at least degree + 1 points");
    return out;
  }
  for (std::size_t k = 1; k < y.size(); ++k)
    if (!(y[k] > y[k - 1])) {
      detail::fail(out.quality, FitStatus::kInvalidInput, "y is not strictly increasing");
      return out;
    }
  if (y.size() < options.window) {
    detail::fail(
        out.quality, FitStatus::kTooFewPoints,
        std::to_string(y.size()) + " bins for a window of " + std::to_string(options.window));
    return out;
  }
  const std::vector<double> w_all = detail::weights_of(u_error, y.size());
  const std::size_t m = options.window;
  out.shear_rate.resize(y.size());
  FitQuality worst;
  worst.status = FitStatus::kOk;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const std::size_t first = window_start(k, m, y.size());
    std::vector<double> design(m * p), values(m), weights(m);
    for (std::size_t i = 0; i < m; ++i) {
      const double s = y[first + i] - y[k];
      double power = 1.0;
      for (std::size_t j = 0; j < p; ++j, power *= s) design[i * p + j] = power;
      values[i] = u[first + i];
      weights[i] = w_all[first + i];
    }
    detail::LinearSolution sol = detail::solve_linear(design, p, values, weights);
    FitQuality q;
    q.points = m;
    q.chi_squared = sol.chi_squared;
    if (sol.rank < p) {
      detail::fail(worst, FitStatus::kDegenerate,
                   "local design singular at bin " + std::to_string(k));
      continue;
    }
    const auto errors = detail::standard_errors(q, sol.covariance, p, !u_error.empty());
    out.shear_rate[k] = {sol.coefficients[1], errors[1]};
    if (severity(q.status) > severity(worst.status)) worst = q;
    worst.points = q.points;
    worst.dof = q.dof;
    worst.errors_scaled = q.errors_scaled;
  }
  worst.chi_squared = kNaN;
  out.quality = worst;
  if (!out.quality.usable())
    for (Estimate& e : out.shear_rate) e = Estimate{};
  return out;
}

KappaFit fit_kappa(const std::vector<double>& y, const std::vector<double>& inertial_number,
                   const std::vector<double>& inertial_number_error, double band_height,
                   double y_centre) {
  KappaFit out;
  FitQuality all = detail::check_points(y, inertial_number, inertial_number_error, 0);
  if (!all.usable()) {
    out.quality = all;
    return out;
  }
  std::vector<double> ys, is, es;
  for (std::size_t k = 0; k < y.size(); ++k)
    if (std::abs(y[k] - y_centre) <= 0.5 * band_height) {
      ys.push_back(y[k] - y_centre);
      is.push_back(inertial_number[k]);
      if (!inertial_number_error.empty()) es.push_back(inertial_number_error[k]);
    }
  constexpr std::size_t p = 3;
  out.quality = detail::check_points(ys, is, es, p);
  if (!out.quality.usable()) {
    out.quality.reason += " in the central band of height " + std::to_string(band_height);
    return out;
  }
  std::vector<double> design(ys.size() * p);
  for (std::size_t i = 0; i < ys.size(); ++i) {
    const double y2 = ys[i] * ys[i];
    design[i * p + 0] = 1.0;
    design[i * p + 1] = y2;
    design[i * p + 2] = y2 * y2;
  }
  const std::vector<double> w = detail::weights_of(es, ys.size());
  detail::LinearSolution sol = detail::solve_linear(design, p, is, w);
  if (sol.rank < p) {
    detail::fail(out.quality, FitStatus::kDegenerate,
                 "fewer than 3 distinct |y| in the band: a0, a2, a4 not separable");
    return out;
  }
  out.quality.chi_squared = sol.chi_squared;
  const auto err = detail::standard_errors(out.quality, sol.covariance, p, !es.empty());
  std::vector<double> model(ys.size());
  for (std::size_t i = 0; i < ys.size(); ++i)
    model[i] = design[i * p] * sol.coefficients[0] + design[i * p + 1] * sol.coefficients[1] +
               design[i * p + 2] * sol.coefficients[2];
  detail::goodness(out.quality, is, model, w);
  const double a0 = sol.coefficients[0], a2 = sol.coefficients[1];
  if (a0 == 0.0 || (std::isfinite(err[0]) && std::abs(a0) <= err[0])) {
    detail::fail(out.quality, FitStatus::kIllPosed,
                 "I(0) = " + std::to_string(a0) + " is not distinct from zero (error " +
                     std::to_string(err[0]) + "): kappa = 2 a2 / a0 undefined");
    return out;
  }
  out.a0 = {a0, err[0]};
  out.a2 = {a2, err[1]};
  out.a4 = {sol.coefficients[2], err[2]};
  out.covariance_02 = sol.covariance[0 * p + 1];
  // kappa = 2 a2 / a0: d kappa / d a2 = 2 / a0, d kappa / d a0 = -2 a2 / a0^2
  // (first-order propagation with the a0-a2 covariance; e.g. Bevington & Robinson, Data
  // Reduction and Error Analysis, 3rd ed., eq. 3.13).
  const double g2 = 2.0 / a0, g0 = -2.0 * a2 / (a0 * a0);
  const double var = g2 * g2 * sol.covariance[1 * p + 1] + g0 * g0 * sol.covariance[0] +
                     2.0 * g0 * g2 * sol.covariance[1];
  out.kappa = {2.0 * a2 / a0, std::isfinite(err[0]) ? std::sqrt(std::max(var, 0.0)) : kNaN};
  return out;
}

}  // namespace granflow::analysis
