#pragma once
// Internal helpers shared by the fits: input checks, weights, GSL least-squares wrappers and
// the one place where covariances become standard errors (rules in fit_result.hpp).
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "granflow/analysis/fit_result.hpp"

namespace granflow::analysis::detail {

/// Marks a fit failed: sets status and reason.
void fail(FitQuality& quality, FitStatus status, std::string reason);

/// Checks x, y and the optional y errors (empty: none): equal sizes, finite values, positive
/// errors, at least \a parameters points. Returns a quality with status kOk when all is well.
FitQuality check_points(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& y_error, std::size_t parameters);

/// \a v with three significant digits ("0.000123", "1.5e-05"), for a fit's reason.
std::string format_number(double v);

/// Least-squares weights 1 / sigma^2, or 1 for every point when \a y_error is empty.
std::vector<double> weights_of(const std::vector<double>& y_error, std::size_t points);

/// Turns the unscaled covariance (J^T W J)^-1 (p x p, row-major) into standard errors by the
/// rules of fit_result.hpp; sets quality.status (kOk or kExactlyDetermined), dof,
/// errors_scaled and, with \a errors_given and dof > 0, p_value. quality.points and
/// chi_squared must be set.
std::vector<double> standard_errors(FitQuality& quality, std::vector<double>& covariance,
                                    std::size_t parameters, bool errors_given);

/// Weighted R^2 = 1 - sum w (y - f)^2 / sum w (y - <y>_w)^2 and the unweighted rms residual.
void goodness(FitQuality& quality, const std::vector<double>& y, const std::vector<double>& model,
              const std::vector<double>& weights);

/// Solution of a linear least-squares problem y = X c.
struct LinearSolution {
  std::vector<double> coefficients;
  std::vector<double> covariance;  ///< unscaled (X^T W X)^-1, row-major p x p
  double chi_squared = kNaN;
  std::size_t rank = 0;
};

/// Solves y = X c (X row-major, points x parameters) with weights w by truncated SVD
/// (gsl_multifit_wlinear_tsvd); rank < parameters flags a degenerate design.
LinearSolution solve_linear(const std::vector<double>& design, std::size_t parameters,
                            const std::vector<double>& y, const std::vector<double>& weights);

/// A model f(x; p) with its gradient df/dp (written to \a gradient, length parameters).
using ModelFunction = std::function<double(const double* params, double x, double* gradient)>;

/// Solution of a nonlinear least-squares problem.
struct NonlinearSolution {
  std::vector<double> params;
  std::vector<double> covariance;  ///< unscaled (J^T W J)^-1 at the solution, row-major
  double chi_squared = kNaN;
  bool converged = false;
  bool singular = false;  ///< converged, but the Jacobian is rank deficient there
  std::string reason;     ///< why it did not converge
  /// The status a fit reports when !converged: kDegenerate or kNotConverged.
  FitStatus failure() const { return singular ? FitStatus::kDegenerate : FitStatus::kNotConverged; }
};

/// Minimises sum w_i (f(x_i; p) - y_i)^2 from \a initial with GSL's trust-region
/// Levenberg-Marquardt (gsl_multifit_nlinear_trs_lm), iterating by hand so that every outcome
/// comes back as a status (never through GSL's error handler).
NonlinearSolution solve_nonlinear(const ModelFunction& model, std::size_t parameters,
                                  const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<double>& weights,
                                  const std::vector<double>& initial, std::size_t max_iterations);

}  // namespace granflow::analysis::detail
