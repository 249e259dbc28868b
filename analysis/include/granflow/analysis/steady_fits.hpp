#pragma once
/// \file steady_fits.hpp
/// Fits over state points (SPEC "Fits"): the steady mu(I) law in the central region, the
/// packing-fraction laws phi_c = phi* - m I_c and phi_G = phi*_G - m_G I_G, and the plain
/// straight line they and the time-scale laws rest on. Points may carry errors on the
/// ordinate (e.g. block-average standard errors); errors on the abscissa are not used.
#include <array>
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
  /// The covariance of (mu1, mu2, I0), row-major 3 x 3, scaled like the errors (NaN when
  /// not known). mu2 and I0 are strongly correlated: a comparison of two fits needs it.
  std::array<double, 9> covariance{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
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

/// phi_c = phi*_k - m I_c over the cells k of a study: an intercept of its own per cell and
/// one slope for all (the paper: phi* = 0.813 (H1) and 0.818 (H2), m = 0.28 for both). One
/// straight line through cells with different phi* would bias m whenever their I_c ranges
/// differ.
struct CommonSlopePackingFit {
  std::vector<Estimate> phi_max;  ///< phi*_k, one per cell (NaN when the fit is not usable)
  Estimate slope_m;               ///< m, common to the cells
  FitQuality quality;
};

/// Weighted least squares (detail::solve_linear) of phi = sum_k phi*_k [point in cell k] - m I,
/// with phi_error either empty for every cell or given for every point. Refused: a cell with
/// no point (kTooFewPoints), no spread of I within any cell (kDegenerate: m undefined).
CommonSlopePackingFit fit_packing_laws_common_slope(
    const std::vector<std::vector<double>>& inertial_number,
    const std::vector<std::vector<double>>& phi,
    const std::vector<std::vector<double>>& phi_error = {});

/// fit_packing_laws_common_slope over each cell's points in range (i_c, phi_c), with the
/// errors of I_c as effective variances at a first fit's m, as fit_steady_laws does. A cell
/// without a point in range gets no phi* (NaN) and leaves the fit to the others.
CommonSlopePackingFit fit_cells_packing_law(const std::vector<std::vector<SteadyLawPoint>>& cells);

/// mu(I) over the points in range and those marked mu_only, phi_c(I_c), phi_c(I_c with the
/// mean normal stress) and phi_G(I_G) over the points in range. The errors of I enter as effective
/// variances, sigma^2 = sigma_y^2 + (dy/dI sigma_I)^2 at the slope of a first fit (Orear, Am. J.
/// Phys. 50, 912 (1982)): I_c and I_G come from the same noisy half periods as y.
SteadyLawFits fit_steady_laws(const std::vector<SteadyLawPoint>& points);

}  // namespace granflow::analysis
