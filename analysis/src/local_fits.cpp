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

/// du/dy at y[k] from the polynomial fit over the window around k.
FitQuality local_slope(const std::vector<double>& y, const std::vector<double>& u,
                       const std::vector<double>& weights, bool errors_given, std::size_t k,
                       const LocalFitOptions& options, Estimate& slope) {
  const std::size_t m = options.window, p = options.degree + 1;
  const std::size_t first = window_start(k, m, y.size());
  std::vector<double> design(m * p), values(m), w(m);
  for (std::size_t i = 0; i < m; ++i) {
    const double s = y[first + i] - y[k];
    double power = 1.0;
    for (std::size_t j = 0; j < p; ++j, power *= s) design[i * p + j] = power;
    values[i] = u[first + i];
    w[i] = weights[first + i];
  }
  detail::LinearSolution sol = detail::solve_linear(design, p, values, w);
  FitQuality q;
  q.points = m;
  q.chi_squared = sol.chi_squared;
  if (sol.rank < p) {
    detail::fail(q, FitStatus::kDegenerate, "local design singular at bin " + std::to_string(k));
    return q;
  }
  const auto errors = detail::standard_errors(q, sol.covariance, p, errors_given);
  slope = {sol.coefficients[1], errors[1]};
  return q;
}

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
  const std::vector<double> w = detail::weights_of(u_error, y.size());
  out.shear_rate.resize(y.size());
  out.quality.status = FitStatus::kOk;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const FitQuality q = local_slope(y, u, w, !u_error.empty(), k, options, out.shear_rate[k]);
    if (k == 0 || severity(q.status) > severity(out.quality.status)) out.quality = q;
  }
  out.quality.chi_squared = kNaN;  // differs between windows
  if (!out.quality.usable())
    for (Estimate& e : out.shear_rate) e = Estimate{};
  return out;
}

namespace {

/// The points of the central band, y measured from the centre.
struct Band {
  std::vector<double> y, value, error;
};

Band central_band(const std::vector<double>& y, const std::vector<double>& value,
                  const std::vector<double>& error, double band_height, double y_centre) {
  Band band;
  for (std::size_t k = 0; k < y.size(); ++k)
    if (std::abs(y[k] - y_centre) <= 0.5 * band_height) {
      band.y.push_back(y[k] - y_centre);
      band.value.push_back(value[k]);
      if (!error.empty()) band.error.push_back(error[k]);
    }
  return band;
}

/// kappa = 2 a2 / a0 with its first-order error: d kappa / d a2 = 2 / a0,
/// d kappa / d a0 = -2 a2 / a0^2, including the a0-a2 covariance (e.g. Bevington &
/// Robinson, Data Reduction and Error Analysis, 3rd ed., ch. 3). cov: 3 x 3 of (a0, a2, a4).
Estimate kappa_of(double a0, double a2, const std::vector<double>& cov, bool errors_known) {
  const double g2 = 2.0 / a0, g0 = -2.0 * a2 / (a0 * a0);
  const double var = g2 * g2 * cov[4] + g0 * g0 * cov[0] + 2.0 * g0 * g2 * cov[1];
  return {2.0 * a2 / a0, errors_known ? std::sqrt(std::max(var, 0.0)) : kNaN};
}

}  // namespace

KappaFit fit_kappa(const std::vector<double>& y, const std::vector<double>& inertial_number,
                   const std::vector<double>& inertial_number_error, double band_height,
                   double y_centre) {
  KappaFit out;
  out.quality = detail::check_points(y, inertial_number, inertial_number_error, 0);
  if (!out.quality.usable()) return out;
  const Band band = central_band(y, inertial_number, inertial_number_error, band_height, y_centre);
  constexpr std::size_t p = 3;
  out.quality = detail::check_points(band.y, band.value, band.error, p);
  if (!out.quality.usable()) {
    out.quality.reason += " in the central band of height " + std::to_string(band_height);
    return out;
  }
  const std::size_t n = band.y.size();
  std::vector<double> design(n * p);
  for (std::size_t i = 0; i < n; ++i) {
    const double y2 = band.y[i] * band.y[i];
    design[i * p + 0] = 1.0;
    design[i * p + 1] = y2;
    design[i * p + 2] = y2 * y2;
  }
  const std::vector<double> w = detail::weights_of(band.error, n);
  detail::LinearSolution sol = detail::solve_linear(design, p, band.value, w);
  if (sol.rank < p) {
    detail::fail(out.quality, FitStatus::kDegenerate,
                 "fewer than 3 distinct |y| in the band: a0, a2, a4 not separable");
    return out;
  }
  out.quality.chi_squared = sol.chi_squared;
  const auto err = detail::standard_errors(out.quality, sol.covariance, p, !band.error.empty());
  const std::vector<double>& c = sol.coefficients;
  std::vector<double> model(n);
  for (std::size_t i = 0; i < n; ++i)
    model[i] = c[0] + design[i * p + 1] * c[1] + design[i * p + 2] * c[2];
  detail::goodness(out.quality, band.value, model, w);
  if (c[0] == 0.0 || std::abs(c[0]) <= err[0]) {
    detail::fail(out.quality, FitStatus::kIllPosed,
                 "I(0) = " + std::to_string(c[0]) + " is not distinct from zero (error " +
                     std::to_string(err[0]) + "): kappa = 2 a2 / a0 undefined");
    return out;
  }
  const bool known = std::isfinite(err[0]);
  out.a0 = {c[0], err[0]};
  out.a2 = {c[1], err[1]};
  out.a4 = {c[2], err[2]};
  out.covariance_02 = known ? sol.covariance[1] : kNaN;
  out.kappa = kappa_of(c[0], c[1], sol.covariance, known);
  return out;
}

}  // namespace granflow::analysis
