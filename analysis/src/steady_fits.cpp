#include "granflow/analysis/steady_fits.hpp"

#include <gsl/gsl_fit.h>

#include <cmath>

#include "fit_support.hpp"

namespace granflow::analysis {

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& y_error) {
  LineFit out;
  out.quality = detail::check_points(x, y, y_error, 2);
  if (!out.quality.usable()) return out;
  bool spread = false;
  for (double v : x) spread = spread || v != x.front();
  if (!spread) {
    detail::fail(out.quality, FitStatus::kDegenerate, "all abscissae are equal");
    return out;
  }
  const std::size_t n = x.size();
  const std::vector<double> w = detail::weights_of(y_error, n);
  double c0 = 0.0, c1 = 0.0, cov00 = 0.0, cov01 = 0.0, cov11 = 0.0, chi2 = 0.0;
  std::vector<double> covariance;
  if (y_error.empty()) {
    gsl_fit_linear(x.data(), 1, y.data(), 1, n, &c0, &c1, &cov00, &cov01, &cov11, &chi2);
    // gsl_fit_linear's covariance is already scaled by chi^2 / (n - 2) (undefined for n = 2);
    // take the unscaled (X^T X)^-1 so that standard_errors applies the one rule.
    double sx = 0.0, sxx = 0.0;
    for (double v : x) {
      sx += v;
      sxx += v * v;
    }
    const double det = static_cast<double>(n) * sxx - sx * sx;
    covariance = {sxx / det, -sx / det, -sx / det, static_cast<double>(n) / det};
  } else {
    gsl_fit_wlinear(x.data(), 1, w.data(), 1, y.data(), 1, n, &c0, &c1, &cov00, &cov01, &cov11,
                    &chi2);
    covariance = {cov00, cov01, cov01, cov11};
  }
  out.quality.chi_squared = chi2;
  const auto err = detail::standard_errors(out.quality, covariance, 2, !y_error.empty());
  std::vector<double> model(n);
  for (std::size_t i = 0; i < n; ++i) model[i] = c0 + c1 * x[i];
  detail::goodness(out.quality, y, model, w);
  out.intercept = {c0, err[0]};
  out.slope = {c1, err[1]};
  out.covariance = std::isfinite(err[0]) ? covariance[1] : kNaN;
  return out;
}

namespace {

/// mu(I; mu1, mu2, I0) = mu1 + (mu2 - mu1) I / (I + I0) and its gradient.
double mu_model(const double* p, double i, double* gradient) {
  const double mu1 = p[0], mu2 = p[1], i0 = p[2];
  const double f = i / (i + i0);
  gradient[0] = 1.0 - f;
  gradient[1] = f;
  gradient[2] = -(mu2 - mu1) * i / ((i + i0) * (i + i0));
  return mu1 + (mu2 - mu1) * f;
}

}  // namespace

MuOfIFit fit_mu_of_i(const std::vector<double>& inertial_number, const std::vector<double>& mu,
                     const std::vector<double>& mu_error, const MuOfI& guess) {
  MuOfIFit out;
  out.law = {kNaN, kNaN, kNaN};
  out.quality = detail::check_points(inertial_number, mu, mu_error, 3);
  if (!out.quality.usable()) return out;
  for (double i : inertial_number)
    if (!(i > 0.0)) {
      detail::fail(out.quality, FitStatus::kInvalidInput,
                   "steady inertial numbers must be positive (got " + std::to_string(i) + ")");
      return out;
    }
  const std::vector<double> w = detail::weights_of(mu_error, mu.size());
  detail::NonlinearSolution sol = detail::solve_nonlinear(mu_model, 3, inertial_number, mu, w,
                                                          {guess.mu1, guess.mu2, guess.i0}, 500);
  if (!sol.converged) {
    detail::fail(out.quality, sol.failure(), sol.reason);
    return out;
  }
  if (!(sol.params[2] > 0.0)) {
    detail::fail(out.quality, FitStatus::kIllPosed,
                 "fitted I0 = " + std::to_string(sol.params[2]) + " is not positive");
    return out;
  }
  out.quality.chi_squared = sol.chi_squared;
  const auto err = detail::standard_errors(out.quality, sol.covariance, 3, !mu_error.empty());
  std::vector<double> model(mu.size()), g(3);
  for (std::size_t k = 0; k < mu.size(); ++k)
    model[k] = mu_model(sol.params.data(), inertial_number[k], g.data());
  detail::goodness(out.quality, mu, model, w);
  out.law = {sol.params[0], sol.params[1], sol.params[2]};
  out.mu1 = {sol.params[0], err[0]};
  out.mu2 = {sol.params[1], err[1]};
  out.i0 = {sol.params[2], err[2]};
  if (std::isfinite(err[0]))  // standard_errors scaled it like the errors
    for (std::size_t k = 0; k < 9; ++k) out.covariance[k] = sol.covariance[k];
  return out;
}

PackingLawFit fit_packing_law(const std::vector<double>& inertial_number,
                              const std::vector<double>& phi,
                              const std::vector<double>& phi_error) {
  const LineFit line = fit_line(inertial_number, phi, phi_error);
  PackingLawFit out;
  out.quality = line.quality;
  if (!line.quality.usable()) return out;
  out.phi_max = line.intercept;
  out.slope_m = {-line.slope.value, line.slope.error};
  return out;
}

namespace {

std::vector<double> values_of(const std::vector<Estimate>& e) {
  std::vector<double> v;
  for (const auto& x : e) v.push_back(x.value);
  return v;
}
std::vector<double> errors_of(const std::vector<Estimate>& e) {
  std::vector<double> v;
  for (const auto& x : e) v.push_back(x.error);
  return v;
}

PackingLawFit packing_with_x_errors(const std::vector<Estimate>& x,
                                    const std::vector<Estimate>& y) {
  PackingLawFit f = fit_packing_law(values_of(x), values_of(y), errors_of(y));
  if (!f.quality.usable()) return f;
  std::vector<double> e;
  for (std::size_t i = 0; i < x.size(); ++i)
    e.push_back(std::hypot(y[i].error, f.slope_m.value * x[i].error));
  return fit_packing_law(values_of(x), values_of(y), e);
}

}  // namespace

SteadyLawFits fit_steady_laws(const std::vector<SteadyLawPoint>& points) {
  std::vector<Estimate> mu_i, mu_v, phi_i, phi_v, phi_i_mean, g_i, g_v;
  for (const SteadyLawPoint& p : points) {
    if (p.in_range || p.mu_only) {
      mu_i.push_back(p.i_c);
      mu_v.push_back(p.mu_c);
    }
    if (!p.in_range) continue;
    phi_i.push_back(p.i_c);
    phi_v.push_back(p.phi_c);
    phi_i_mean.push_back(p.i_c_mean_normal);
    g_i.push_back(p.i_g);
    g_v.push_back(p.phi_g);
  }
  SteadyLawFits out;
  out.mu_of_i = fit_mu_of_i(values_of(mu_i), values_of(mu_v), errors_of(mu_v));
  if (out.mu_of_i.quality.usable()) {
    std::vector<double> e;
    for (std::size_t i = 0; i < mu_i.size(); ++i)
      e.push_back(
          std::hypot(mu_v[i].error, mu_of_i_slope(out.mu_of_i.law, mu_i[i].value) * mu_i[i].error));
    out.mu_of_i = fit_mu_of_i(values_of(mu_i), values_of(mu_v), e);
  }
  out.phi_of_i = packing_with_x_errors(phi_i, phi_v);
  out.phi_of_i_mean_normal = packing_with_x_errors(phi_i_mean, phi_v);
  out.phi_g_of_i_g = packing_with_x_errors(g_i, g_v);
  return out;
}

CommonSlopePackingFit fit_packing_laws_common_slope(
    const std::vector<std::vector<double>>& inertial_number,
    const std::vector<std::vector<double>>& phi,
    const std::vector<std::vector<double>>& phi_error) {
  CommonSlopePackingFit out;
  const std::size_t cells = inertial_number.size();
  out.phi_max.assign(cells, Estimate{});
  std::vector<double> x, y, e;
  bool spread = false;
  for (std::size_t k = 0; k < cells; ++k) {
    const std::vector<double>& xk = inertial_number[k];
    if (k >= phi.size() || phi[k].size() != xk.size() ||
        (!phi_error.empty() && (k >= phi_error.size() || phi_error[k].size() != xk.size()))) {
      detail::fail(out.quality, FitStatus::kInvalidInput,
                   "cell " + std::to_string(k) + ": I, phi and their errors differ in length");
      return out;
    }
    if (xk.empty()) {
      detail::fail(out.quality, FitStatus::kTooFewPoints,
                   "cell " + std::to_string(k) + " has no point for its phi*");
      return out;
    }
    for (double v : xk) spread = spread || v != xk.front();
    x.insert(x.end(), xk.begin(), xk.end());
    y.insert(y.end(), phi[k].begin(), phi[k].end());
    if (!phi_error.empty()) e.insert(e.end(), phi_error[k].begin(), phi_error[k].end());
  }
  if (!phi_error.empty() && e.size() != x.size()) {
    detail::fail(out.quality, FitStatus::kInvalidInput, "phi errors for some cells only");
    return out;
  }
  const std::size_t p = cells + 1;
  out.quality = detail::check_points(x, y, e, p);
  if (!out.quality.usable()) return out;
  if (!spread) {
    detail::fail(out.quality, FitStatus::kDegenerate,
                 "I_c does not vary within any cell: the common slope is undefined");
    return out;
  }
  // Columns: one indicator per cell (its phi*), then -I (m).
  const std::size_t n = x.size();
  std::vector<double> design(n * p, 0.0);
  for (std::size_t k = 0, i = 0; k < cells; ++k)
    for (std::size_t j = 0; j < inertial_number[k].size(); ++j, ++i) {
      design[i * p + k] = 1.0;
      design[i * p + cells] = -x[i];
    }
  const std::vector<double> w = detail::weights_of(e, n);
  detail::LinearSolution sol = detail::solve_linear(design, p, y, w);
  if (sol.rank < p) {
    detail::fail(out.quality, FitStatus::kDegenerate,
                 "the design of the common-slope fit is singular");
    return out;
  }
  out.quality.chi_squared = sol.chi_squared;
  const auto err = detail::standard_errors(out.quality, sol.covariance, p, !e.empty());
  std::vector<double> model(n);
  for (std::size_t i = 0; i < n; ++i) {
    model[i] = 0.0;
    for (std::size_t c = 0; c < p; ++c) model[i] += design[i * p + c] * sol.coefficients[c];
  }
  detail::goodness(out.quality, y, model, w);
  for (std::size_t k = 0; k < cells; ++k) out.phi_max[k] = {sol.coefficients[k], err[k]};
  out.slope_m = {sol.coefficients[cells], err[cells]};
  return out;
}

CommonSlopePackingFit fit_cells_packing_law(const std::vector<std::vector<SteadyLawPoint>>& cells) {
  std::vector<std::vector<Estimate>> xs, ys;
  for (const std::vector<SteadyLawPoint>& c : cells) {
    xs.emplace_back();
    ys.emplace_back();
    for (const SteadyLawPoint& p : c)
      if (p.in_range) {
        xs.back().push_back(p.i_c);
        ys.back().push_back(p.phi_c);
      }
  }
  // A cell without a point in range has no phi* (NaN) and stays out of the fit of the rest.
  std::vector<std::size_t> with_points;
  for (std::size_t k = 0; k < xs.size(); ++k)
    if (!xs[k].empty()) with_points.push_back(k);
  auto fit = [&](auto&& error_of) {
    std::vector<std::vector<double>> x, y, e;
    for (std::size_t k : with_points) {
      x.push_back(values_of(xs[k]));
      y.push_back(values_of(ys[k]));
      e.emplace_back();
      for (std::size_t i = 0; i < xs[k].size(); ++i)
        e.back().push_back(error_of(xs[k][i], ys[k][i]));
    }
    CommonSlopePackingFit f = fit_packing_laws_common_slope(x, y, e);
    std::vector<Estimate> all(cells.size());
    for (std::size_t j = 0; j < with_points.size() && j < f.phi_max.size(); ++j)
      all[with_points[j]] = f.phi_max[j];
    f.phi_max = all;
    return f;
  };
  const CommonSlopePackingFit first =
      fit([](const Estimate&, const Estimate& y) { return y.error; });
  if (!first.quality.usable()) return first;
  const double m = first.slope_m.value;
  return fit(
      [m](const Estimate& x, const Estimate& y) { return std::hypot(y.error, m * x.error); });
}

}  // namespace granflow::analysis
