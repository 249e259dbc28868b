#pragma once
/// \file steady_fits.hpp
/// Fits over state points (SPEC "Fits"): the steady mu(I) law in the central region, the
/// packing-fraction laws phi_c = phi* - m I_c and phi_G = phi*_G - m_G I_G, and the plain
/// straight line they and the time-scale laws rest on. Points may carry errors on the
/// ordinate (e.g. block-average standard errors); errors on the abscissa are not used.
#include <vector>

#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/fit_result.hpp"

namespace granflow::analysis {

/// A straight line y = intercept + slope x.
struct LineFit {
  Estimate intercept;        ///< unit of y
  Estimate slope;            ///< unit of y / unit of x
  double covariance = kNaN;  ///< cov(intercept, slope), scaled like the errors
  FitQuality quality;
  /// The line's value at x (NaN when the fit is not usable).
  double at(double x) const { return intercept.value + slope.value * x; }
};

/// Least-squares line: gsl_fit_linear without errors, gsl_fit_wlinear (weights 1/sigma^2)
/// with them. Two points: exactly determined. kDegenerate when all x are equal.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& y_error = {});

/// Fitted mu(I) law with its errors.
struct MuOfIFit {
  MuOfI law;              ///< the fitted values (NaN when not usable)
  Estimate mu1, mu2, i0;  ///< the same with their standard errors
  FitQuality quality;
};

/// Fits mu_c = mu1 + (mu2 - mu1) / (1 + I0 / I_c) over steady state points (I_c > 0) with
/// gsl_multifit_nlinear, starting from \a guess (default: the paper's values). Fewer than
/// 3 points: kTooFewPoints. Exactly 3: the law interpolates them (kExactlyDetermined); the
/// errors are then those the data errors alone imply, NaN without data errors.
MuOfIFit fit_mu_of_i(const std::vector<double>& inertial_number, const std::vector<double>& mu,
                     const std::vector<double>& mu_error = {}, const MuOfI& guess = kPaperMuOfI);

/// A packing law phi = phi_max - m I (phi_c(I_c) with phi* in the centre, or phi_G(I_G)
/// globally with phi*_G; the paper: phi* = 0.813 (H1), 0.818 (H2), m = 0.28;
/// phi*_G = 0.805 (H1), 0.813 (H2)).
struct PackingLawFit {
  Estimate phi_max;  ///< phi* (or phi*_G): the packing fraction extrapolated to I -> 0
  Estimate slope_m;  ///< m (or m_G), so that phi = phi_max - m I
  FitQuality quality;
};

/// Fits phi = phi_max - m I as a straight line (fit_line; m is minus its slope).
PackingLawFit fit_packing_law(const std::vector<double>& inertial_number,
                              const std::vector<double>& phi,
                              const std::vector<double>& phi_error = {});

/// One state point's steady values, as the steady laws take them.
struct SteadyLawPoint {
  Estimate i_c, mu_c, phi_c;  ///< central band
  Estimate i_c_mean_normal;   ///< I_c with P the band's mean normal stress
  Estimate i_g, phi_g;        ///< global (between the walls)
  bool in_range = false;      ///< phi_G in the fits' phi_G range: enters every law
  bool mu_only = false;       ///< below the range, taken into mu(I) only
};

/// The steady laws over state points.
struct SteadyLawFits {
  MuOfIFit mu_of_i;
  PackingLawFit phi_of_i, phi_of_i_mean_normal, phi_g_of_i_g;
};

/// mu(I) over the points in range and those marked mu_only, phi_c(I_c), phi_c(I_c with the
/// mean normal stress) and phi_G(I_G) over the points in range. The errors of I enter as effective
/// variances, sigma^2 = sigma_y^2 + (dy/dI sigma_I)^2 at the slope of a first fit (Orear, Am. J.
/// Phys. 50, 912 (1982)): I_c and I_G come from the same noisy half periods as y.
SteadyLawFits fit_steady_laws(const std::vector<SteadyLawPoint>& points);

}  // namespace granflow::analysis
