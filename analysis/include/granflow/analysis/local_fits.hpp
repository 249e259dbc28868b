#pragma once
/// \file local_fits.hpp
/// Local polynomial fits of profiles in y (SPEC "Measurements"; the paper: "The inertial
/// number profiles are obtained by locally fitting the velocity profile to low-degree
/// polynomials, to later derive them" and kappa "by fitting I(y) in a central region of
/// height 12d by an even 4th-degree polynomial"). Positions y in d, measured from the
/// cell centre y_c (reports use y - y_c, docs/units.md).
#include <cstddef>
#include <vector>

#include "granflow/analysis/fit_result.hpp"

namespace granflow::analysis {

/// A local polynomial least-squares fit around each point (a Savitzky-Golay derivative
/// filter for equally spaced bins; Savitzky & Golay, Anal. Chem. 36, 1627 (1964)).
struct LocalFitOptions {
  std::size_t window = 5;  ///< points per fit (bins); centred, shifted inwards at the ends
  std::size_t degree = 2;  ///< polynomial degree (window > degree + 1 gives error bars)
};

/// gamma(y) = du/dy at every bin centre, with standard errors from each local fit.
struct ShearRateProfile {
  std::vector<Estimate> shear_rate;  ///< du/dy at y[k], in gamma_w (u in d gamma_w)
  FitQuality quality;  ///< the worst status of the local fits; points / dof of one window
};

/// Local fits u(y') = sum_j c_j (y' - y_k)^j over the window around y_k (gsl_multifit
/// linear least squares, weighted by \a u_error if given): gamma(y_k) = c_1. y strictly
/// increasing. A polynomial of degree <= options.degree is differentiated exactly.
ShearRateProfile shear_rate_profile(const std::vector<double>& y, const std::vector<double>& u,
                                    const std::vector<double>& u_error = {},
                                    const LocalFitOptions& options = {});

/// Curvature number kappa = d^2 I''(0) / I(0) at the centre from the even fit
/// I(y) = a0 + a2 y^2 + a4 y^4 (y from the centre, in d): I''(0) = 2 a2, so
/// kappa = 2 a2 / a0 with d = 1 (Bouzid et al., PRL 111, 238301 (2013): kappa =
/// d^2 nabla^2 I / I; the paper's fig. 4(b)).
struct KappaFit {
  Estimate kappa;               ///< 2 a2 / a0 (dimensionless), error by first-order propagation
  Estimate a0, a2, a4;          ///< I(0), in 1/d^2, in 1/d^4
  double covariance_02 = kNaN;  ///< cov(a0, a2), used in the propagation
  FitQuality quality;
};

/// Fits the bins with |y - y_centre| <= band_height / 2 (the paper: 12 d). kIllPosed when
/// I(0) = a0 does not differ from zero by more than its error (kappa undefined, e.g. when
/// the central shear rate changes sign right after a reversal).
KappaFit fit_kappa(const std::vector<double>& y, const std::vector<double>& inertial_number,
                   const std::vector<double>& inertial_number_error = {}, double band_height = 12.0,
                   double y_centre = 0.0);

}  // namespace granflow::analysis
