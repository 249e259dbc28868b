#include "granflow/analysis/scaling.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>

#include "fit_support.hpp"

namespace granflow::analysis {

std::vector<double> distance_to_max_packing(const std::vector<double>& phi_g, double phi_star_g,
                                            double exponent) {
  std::vector<double> x(phi_g.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::pow(phi_star_g - phi_g[k], exponent);
  return x;
}

LineFit fit_tau1_law(const std::vector<double>& phi_g, const std::vector<double>& tau1,
                     const std::vector<double>& tau1_error, double phi_star_g) {
  return fit_line(distance_to_max_packing(phi_g, phi_star_g, 1.0), tau1, tau1_error);
}

LineFit fit_tau2_law(const std::vector<double>& phi_g, const std::vector<double>& tau2,
                     const std::vector<double>& tau2_error, double phi_star_g) {
  for (double phi : phi_g)
    if (phi > phi_star_g) {
      LineFit out;
      detail::fail(out.quality, FitStatus::kInvalidInput,
                   "phi_G = " + std::to_string(phi) + " exceeds phi*_G = " +
                       std::to_string(phi_star_g) + ": (phi*_G - phi_G)^(3/2) undefined");
      return out;
    }
  return fit_line(distance_to_max_packing(phi_g, phi_star_g, 1.5), tau2, tau2_error);
}

void add_first_phase(CollapsePoints& points, std::size_t state_point, const std::vector<double>& t,
                     const std::vector<double>& kappa, const std::vector<double>& delta_mu,
                     const std::vector<double>& delta_mu_error, const PeakEstimate& peak,
                     std::size_t start) {
  if (!peak.quality.usable()) return;
  const bool with_errors =
      !delta_mu_error.empty() && (points.kappa.empty() || !points.delta_mu_error.empty());
  if (!with_errors) points.delta_mu_error.clear();
  const std::size_t n = std::min({t.size(), kappa.size(), delta_mu.size()});
  for (std::size_t i = start; i < n && i <= peak.index; ++i) {
    if (!(t[i] > 0.0)) continue;
    if (!std::isfinite(kappa[i]) || !std::isfinite(delta_mu[i])) {
      ++points.skipped;
      continue;
    }
    points.kappa.push_back(kappa[i]);
    points.delta_mu.push_back(delta_mu[i]);
    if (with_errors) points.delta_mu_error.push_back(delta_mu_error.at(i));
    points.state_point.push_back(state_point);
    points.sample.push_back(i);
  }
}

double NonlocalCollapse::at(double kappa) const {
  return a.value * kappa / (1.0 + b.value * std::abs(kappa));
}

namespace {

/// chi = a kappa / (1 + b |kappa|) and its gradient in (a, b).
double chi_model(const double* p, double kappa, double* g) {
  const double den = 1.0 + p[1] * std::abs(kappa);
  g[0] = kappa / den;
  g[1] = -p[0] * kappa * std::abs(kappa) / (den * den);
  return p[0] * kappa / den;
}

/// chi = c kappa through the origin over |kappa| <= limit.
void fit_linear_regime(const CollapsePoints& pts, double limit, NonlocalCollapse& out) {
  std::vector<double> x, y, e;
  for (std::size_t i = 0; i < pts.kappa.size(); ++i)
    if (std::abs(pts.kappa[i]) <= limit) {
      x.push_back(pts.kappa[i]);
      y.push_back(pts.delta_mu[i]);
      if (!pts.delta_mu_error.empty()) e.push_back(pts.delta_mu_error[i]);
    }
  out.linear_quality = detail::check_points(x, y, e, 1);
  if (!out.linear_quality.usable()) return;
  double c = 0.0, cov = 0.0, chi2 = 0.0;
  const std::vector<double> w = detail::weights_of(e, x.size());
  // gsl_fit_wmul (unit weights without errors): its covariance is unscaled, unlike
  // gsl_fit_mul's, so standard_errors applies the one rule.
  gsl_fit_wmul(x.data(), 1, w.data(), 1, y.data(), 1, x.size(), &c, &cov, &chi2);
  if (!std::isfinite(c)) {
    detail::fail(out.linear_quality, FitStatus::kDegenerate, "all kappa are zero");
    return;
  }
  out.linear_quality.chi_squared = chi2;
  std::vector<double> covariance = {cov};
  const auto err = detail::standard_errors(out.linear_quality, covariance, 1, !e.empty());
  std::vector<double> model(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) model[i] = c * x[i];
  detail::goodness(out.linear_quality, y, model, w);
  out.linear_slope = {c, err[0]};
}

/// rms of Delta mu - chi(kappa) per state point (NaN for ids without points; empty when
/// the points carry no state-point ids).
std::vector<double> scatter_by_state_point(const CollapsePoints& pts,
                                           const std::vector<double>& model) {
  if (pts.state_point.size() != model.size()) return {};
  std::size_t ids = 0;
  for (std::size_t id : pts.state_point) ids = std::max(ids, id + 1);
  std::vector<double> sum(ids, 0.0), count(ids, 0.0), rms(ids, kNaN);
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double r = pts.delta_mu[i] - model[i];
    sum[pts.state_point[i]] += r * r;
    count[pts.state_point[i]] += 1.0;
  }
  for (std::size_t id = 0; id < ids; ++id)
    if (count[id] > 0.0) rms[id] = std::sqrt(sum[id] / count[id]);
  return rms;
}

}  // namespace

NonlocalCollapse fit_nonlocal_collapse(const CollapsePoints& points,
                                       const CollapseOptions& options) {
  NonlocalCollapse out;
  out.quality = detail::check_points(points.kappa, points.delta_mu, points.delta_mu_error, 2);
  if (!out.quality.usable()) return out;
  std::vector<double> magnitude;
  for (double k : points.kappa) magnitude.push_back(std::abs(k));
  std::sort(magnitude.begin(), magnitude.end());
  out.linear_max_kappa = options.linear_max_kappa > 0.0 ? options.linear_max_kappa
                                                        : magnitude[(magnitude.size() - 1) / 2];
  fit_linear_regime(points, out.linear_max_kappa, out);

  const std::vector<double> w = detail::weights_of(points.delta_mu_error, points.kappa.size());
  const double a0 = out.linear_quality.usable() ? out.linear_slope.value : 1.0;
  detail::NonlinearSolution sol =
      detail::solve_nonlinear(chi_model, 2, points.kappa, points.delta_mu, w, {a0, 0.0}, 500);
  if (!sol.converged) {
    detail::fail(out.quality, sol.failure(), sol.reason);
    return out;
  }
  out.quality.chi_squared = sol.chi_squared;
  const auto err =
      detail::standard_errors(out.quality, sol.covariance, 2, !points.delta_mu_error.empty());
  std::vector<double> model(points.kappa.size()), g(2);
  for (std::size_t i = 0; i < model.size(); ++i)
    model[i] = chi_model(sol.params.data(), points.kappa[i], g.data());
  detail::goodness(out.quality, points.delta_mu, model, w);
  const double b = sol.params[1];
  if (b < 0.0 && -b * magnitude.back() >= 1.0) {
    detail::fail(out.quality, FitStatus::kIllPosed,
                 "b = " + std::to_string(b) +
                     " < 0 puts the pole |kappa| = 1/|b| inside the "
                     "data: chi grows faster than linearly, the saturating form does not apply");
    return out;
  }
  out.a = {sol.params[0], err[0]};
  out.b = {b, err[1]};
  out.covariance_ab = sol.covariance[1];
  out.scatter = out.quality.rms_residual;
  out.scatter_by_state_point = scatter_by_state_point(points, model);
  return out;
}

}  // namespace granflow::analysis
