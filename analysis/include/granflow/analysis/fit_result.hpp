#pragma once
/// \file fit_result.hpp
/// What every fit of granflow::analysis returns besides its parameters: a status that says
/// clearly whether the numbers can be used and, if not, why. A fit never hands back a
/// silent number: when the status is not usable the parameters are NaN.
///
/// Standard errors (all fits): sqrt of the diagonal of the parameter covariance
/// C = (J^T W J)^-1, J the Jacobian of the model (the design matrix for linear models),
/// W = diag(1 / sigma_i^2) when the points' errors sigma_i are given, else W = 1; dof =
/// points - parameters (Press et al., Numerical Recipes, 2nd ed., sec. 15.4 and 15.5; the
/// GSL manual, "Least-Squares Fitting"). Without errors C is scaled by chi^2 / dof, the
/// only estimate of the noise. With errors C is scaled by chi^2 / dof only when that is
/// above 1 (the Particle Data Group's scale factor, PDG Review of Particle Physics,
/// "Introduction", sec. 5.2.2): scatter beyond the errors widens them, but residuals that
/// happen to be small (chi^2 / dof = 0.01 is not rare with 2 dof) do not shrink them below
/// what the data's errors imply. With as many points as parameters (dof = 0) chi^2 / dof
/// is undefined: the errors then come from the data errors alone (C unscaled), or are NaN
/// when no errors were given.
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "granflow/geometry/statistics.hpp"

namespace granflow::analysis {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A fitted or derived value with its standard error (same unit as the value).
struct Estimate {
  double value = kNaN;
  double error = kNaN;
};

/// A cycle or block average (engine/statistics.hpp) as an estimate.
inline Estimate estimate_of(const MeanSem& m) { return {m.mean, m.sem}; }

enum class FitStatus {
  kOk,                 ///< fitted; errors from the covariance (scaled as above)
  kExactlyDetermined,  ///< points == parameters: values exact, errors from data errors only
  kTooFewPoints,       ///< fewer points than parameters (or than the method needs)
  kInvalidInput,       ///< sizes differ, values not finite, errors not positive, ...
  kDegenerate,         ///< the design is singular (e.g. all abscissae equal)
  kNotConverged,       ///< the nonlinear solver stopped before its tolerances were met
  kNoMaximum,          ///< the series has no interior maximum
  kNotDecaying,        ///< an exponential fit found a growing (or flat) signal
  kNotExponential,     ///< the exponential describes the data badly (ExponentialOptions)
  kIllPosed,           ///< the quantity is undefined for these data (reason says why)
};

/// A short name of the status ("ok", "too few points", ...).
const char* to_string(FitStatus status);
/// The status of a name to_string gives; empty for any other text.
std::optional<FitStatus> fit_status_from_string(std::string_view name);

/// True when the parameters may be used (kOk or kExactlyDetermined).
inline bool usable(FitStatus status) {
  return status == FitStatus::kOk || status == FitStatus::kExactlyDetermined;
}

/// How a fit went.
struct FitQuality {
  FitStatus status = FitStatus::kInvalidInput;
  std::string reason;          ///< why the status is not kOk (empty when it is)
  std::size_t points = 0;      ///< points used
  std::size_t dof = 0;         ///< points - parameters
  double chi_squared = kNaN;   ///< sum of squared (weighted) residuals
  double r_squared = kNaN;     ///< 1 - SS_res / SS_tot (weighted like the fit)
  double rms_residual = kNaN;  ///< sqrt(mean of the unweighted squared residuals)
  /// Goodness of fit when the points' errors are given and dof > 0: the probability
  /// Q = P(chi^2_dof >= chi_squared) that a correct model leaves residuals this large
  /// (Press et al., Numerical Recipes, 2nd ed., sec. 15.2; GSL gsl_cdf_chisq_Q); else NaN.
  double p_value = kNaN;
  bool errors_scaled = false;  ///< true when the covariance was scaled by chi^2 / dof
                               ///< (no errors given, or chi^2 / dof > 1)
  bool usable() const { return analysis::usable(status); }
};

}  // namespace granflow::analysis
