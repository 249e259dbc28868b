#include "fit_support.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

namespace granflow::analysis::detail {

void fail(FitQuality& quality, FitStatus status, std::string reason) {
  quality.status = status;
  quality.reason = std::move(reason);
}

FitQuality check_points(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& y_error, std::size_t parameters) {
  FitQuality q;
  q.points = x.size();
  if (x.size() != y.size() || (!y_error.empty() && y_error.size() != y.size())) {
    fail(q, FitStatus::kInvalidInput,
         "sizes differ: " + std::to_string(x.size()) + " abscissae, " + std::to_string(y.size()) +
             " values, " + std::to_string(y_error.size()) + " errors");
    return q;
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      fail(q, FitStatus::kInvalidInput, "point " + std::to_string(i) + " is not finite");
      return q;
    }
    if (!y_error.empty() && !(y_error[i] > 0.0 && std::isfinite(y_error[i]))) {
      fail(q, FitStatus::kInvalidInput,
           "error of point " + std::to_string(i) + " is not a positive finite number");
      return q;
    }
  }
  if (x.size() < parameters) {
    fail(q, FitStatus::kTooFewPoints,
         std::to_string(x.size()) + " points for " + std::to_string(parameters) + " parameters");
    return q;
  }
  q.status = FitStatus::kOk;
  return q;
}

std::string format_number(double v) {
  std::array<char, 32> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.3g", v);
  return buffer.data();
}

std::vector<double> weights_of(const std::vector<double>& y_error, std::size_t points) {
  std::vector<double> w(points, 1.0);
  if (y_error.empty()) return w;
  for (std::size_t i = 0; i < points; ++i) w[i] = 1.0 / (y_error[i] * y_error[i]);
  return w;
}

std::vector<double> standard_errors(FitQuality& quality, std::vector<double>& covariance,
                                    std::size_t parameters, bool errors_given) {
  quality.dof = quality.points - parameters;
  std::vector<double> errors(parameters, kNaN);
  if (quality.dof == 0) {
    quality.status = FitStatus::kExactlyDetermined;
    quality.errors_scaled = false;
    if (errors_given) {
      quality.reason =
          "as many points as parameters: exact solution, errors from the data "
          "errors alone (chi^2 / dof undefined)";
    } else {
      quality.reason =
          "as many points as parameters and no data errors: exact solution, "
          "errors unknown (NaN)";
      return errors;
    }
  } else {
    const double ratio = quality.chi_squared / static_cast<double>(quality.dof);
    if (errors_given && std::isfinite(quality.chi_squared))
      quality.p_value = gsl_cdf_chisq_Q(quality.chi_squared, static_cast<double>(quality.dof));
    // With the data's errors given, only scatter beyond them widens the errors (the PDG
    // scale factor S = sqrt(chi^2 / dof) when above 1): residuals that happen to be small
    // must not shrink the errors below what the data's errors imply.
    const bool scaled = !errors_given || !(ratio <= 1.0);
    if (scaled)
      for (double& c : covariance) c *= ratio;
    quality.status = FitStatus::kOk;
    quality.errors_scaled = scaled;
  }
  for (std::size_t k = 0; k < parameters; ++k)
    errors[k] = std::sqrt(covariance[k * parameters + k]);
  return errors;
}

void goodness(FitQuality& quality, const std::vector<double>& y, const std::vector<double>& model,
              const std::vector<double>& weights) {
  double sw = 0.0, swy = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    sw += weights[i];
    swy += weights[i] * y[i];
  }
  const double mean = swy / sw;
  double ss_res = 0.0, ss_tot = 0.0, plain = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double r = y[i] - model[i];
    ss_res += weights[i] * r * r;
    ss_tot += weights[i] * (y[i] - mean) * (y[i] - mean);
    plain += r * r;
  }
  quality.r_squared = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : kNaN;
  quality.rms_residual = y.empty() ? kNaN : std::sqrt(plain / static_cast<double>(y.size()));
}

LinearSolution solve_linear(const std::vector<double>& design, std::size_t parameters,
                            const std::vector<double>& y, const std::vector<double>& weights) {
  const std::size_t n = y.size();
  LinearSolution s;
  s.coefficients.assign(parameters, kNaN);
  s.covariance.assign(parameters * parameters, kNaN);
  gsl_matrix_const_view X = gsl_matrix_const_view_array(design.data(), n, parameters);
  gsl_vector_const_view Y = gsl_vector_const_view_array(y.data(), n);
  gsl_vector_const_view W = gsl_vector_const_view_array(weights.data(), n);
  gsl_vector_view C = gsl_vector_view_array(s.coefficients.data(), parameters);
  gsl_matrix_view V = gsl_matrix_view_array(s.covariance.data(), parameters, parameters);
  std::unique_ptr<gsl_multifit_linear_workspace, decltype(&gsl_multifit_linear_free)> work(
      gsl_multifit_linear_alloc(n, parameters), &gsl_multifit_linear_free);
  // Singular values below 1e-12 of the largest count as zero (column-scaled SVD).
  gsl_multifit_wlinear_tsvd(&X.matrix, &W.vector, &Y.vector, 1e-12, &C.vector, &V.matrix,
                            &s.chi_squared, &s.rank, work.get());
  return s;
}

namespace {

struct Problem {
  const ModelFunction* model;
  const std::vector<double>* x;
  const std::vector<double>* y;
  std::size_t parameters;
  std::vector<double> gradient;
};

int residuals(const gsl_vector* p, void* data, gsl_vector* f) {
  auto* pr = static_cast<Problem*>(data);
  for (std::size_t i = 0; i < pr->x->size(); ++i) {
    const double v = (*pr->model)(p->data, (*pr->x)[i], pr->gradient.data()) - (*pr->y)[i];
    if (!std::isfinite(v)) return GSL_EDOM;
    gsl_vector_set(f, i, v);
  }
  return GSL_SUCCESS;
}

int jacobian(const gsl_vector* p, void* data, gsl_matrix* J) {
  auto* pr = static_cast<Problem*>(data);
  for (std::size_t i = 0; i < pr->x->size(); ++i) {
    (*pr->model)(p->data, (*pr->x)[i], pr->gradient.data());
    for (std::size_t k = 0; k < pr->parameters; ++k) gsl_matrix_set(J, i, k, pr->gradient[k]);
  }
  return GSL_SUCCESS;
}

/// Iterates the solver to convergence; returns why it stopped otherwise (empty: converged).
std::string iterate(gsl_multifit_nlinear_workspace* work, std::size_t max_iterations) {
  // Convergence on the relative step (GSL manual, "Nonlinear Least-Squares Fitting",
  // testing for convergence): xtol 1e-12; the gradient test is made strict (1e-14) because
  // GSL scales it by max(chi^2 / 2, 1), which stops fits of small residuals too early.
  const double xtol = 1e-12, gtol = 1e-14, ftol = 0.0;
  int info = 0;
  for (std::size_t iteration = 0; iteration < max_iterations; ++iteration) {
    const int status = gsl_multifit_nlinear_iterate(work);
    if (status == GSL_ENOPROG) {
      // No step reduces chi^2 any more: a minimum if the gradient is small there.
      if (gsl_multifit_nlinear_test(1e-6, 1e-6, ftol, &info, work) == GSL_SUCCESS) return {};
      return "the solver made no progress (gradient not small)";
    }
    if (status != GSL_SUCCESS) return std::string("the solver failed: ") + gsl_strerror(status);
    if (gsl_multifit_nlinear_test(xtol, gtol, ftol, &info, work) == GSL_SUCCESS) return {};
  }
  return "no convergence in " + std::to_string(max_iterations) + " iterations";
}

}  // namespace

NonlinearSolution solve_nonlinear(const ModelFunction& model, std::size_t parameters,
                                  const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<double>& weights,
                                  const std::vector<double>& initial, std::size_t max_iterations) {
  const std::size_t n = x.size();
  NonlinearSolution s;
  s.params.assign(parameters, kNaN);
  s.covariance.assign(parameters * parameters, kNaN);
  Problem problem{&model, &x, &y, parameters, std::vector<double>(parameters)};
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = &residuals;
  fdf.df = &jacobian;
  fdf.n = n;
  fdf.p = parameters;
  fdf.params = &problem;
  gsl_multifit_nlinear_parameters options = gsl_multifit_nlinear_default_parameters();
  options.trs = gsl_multifit_nlinear_trs_lm;
  std::unique_ptr<gsl_multifit_nlinear_workspace, decltype(&gsl_multifit_nlinear_free)> work(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &options, n, parameters),
      &gsl_multifit_nlinear_free);
  gsl_vector_const_view p0 = gsl_vector_const_view_array(initial.data(), parameters);
  gsl_vector_const_view W = gsl_vector_const_view_array(weights.data(), n);
  if (gsl_multifit_nlinear_winit(&p0.vector, &W.vector, &fdf, work.get()) != GSL_SUCCESS) {
    s.reason = "the model is not finite at the initial guess";
    return s;
  }
  s.reason = iterate(work.get(), max_iterations);
  if (!s.reason.empty()) return s;
  const gsl_vector* p = gsl_multifit_nlinear_position(work.get());
  for (std::size_t k = 0; k < parameters; ++k) s.params[k] = gsl_vector_get(p, k);
  const gsl_vector* f = gsl_multifit_nlinear_residual(work.get());
  gsl_blas_ddot(f, f, &s.chi_squared);
  double rcond = 0.0;
  gsl_multifit_nlinear_rcond(&rcond, work.get());
  if (!(rcond > 1e-13)) {
    s.singular = true;
    s.reason = "the Jacobian is singular at the solution (parameters not identifiable)";
    return s;
  }
  gsl_matrix_view V = gsl_matrix_view_array(s.covariance.data(), parameters, parameters);
  gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(work.get()), 0.0, &V.matrix);
  s.converged = true;
  return s;
}

}  // namespace granflow::analysis::detail
