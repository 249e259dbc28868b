#pragma once
/// \file scaling.hpp
/// Fits across state points (SPEC "Fits"; the paper's figs. 4(c) and 5): the relaxation
/// times against the distance to the global maximum packing fraction, and the non-local
/// collapse of Delta mu against kappa in the first phase. Times in 1/gamma_w.
#include <cstddef>
#include <vector>

#include "granflow/analysis/fit_result.hpp"
#include "granflow/analysis/relaxation.hpp"
#include "granflow/analysis/steady_fits.hpp"

namespace granflow::analysis {

/// x = (phi*_G - phi_G)^exponent for every state point; NaN where phi_G > phi*_G and the
/// exponent is not an integer (the power is undefined there; the fits then refuse).
std::vector<double> distance_to_max_packing(const std::vector<double>& phi_g, double phi_star_g,
                                            double exponent = 1.0);

/// tau_1 = intercept + slope (phi*_G - phi_G): the paper's fig. 5(a).
LineFit fit_tau1_law(const std::vector<double>& phi_g, const std::vector<double>& tau1,
                     const std::vector<double>& tau1_error, double phi_star_g);

/// tau_2 = intercept + slope (phi*_G - phi_G)^(3/2): the paper's fig. 5(b). kInvalidInput
/// when some phi_G exceeds phi*_G.
LineFit fit_tau2_law(const std::vector<double>& phi_g, const std::vector<double>& tau2,
                     const std::vector<double>& tau2_error, double phi_star_g);

/// (kappa, Delta mu) points pooled over state points for the collapse of fig. 4(c).
struct CollapsePoints {
  std::vector<double> kappa;
  std::vector<double> delta_mu;
  std::vector<double> delta_mu_error;    ///< empty unless every added series had errors
  std::vector<std::size_t> state_point;  ///< which state point each point came from
  std::vector<std::size_t> sample;       ///< and which sample of its series
  std::size_t skipped = 0;  ///< first-phase samples dropped for a non-finite kappa or Delta mu
};

/// Adds the first-phase samples (t > 0 from \a start, e.g. shear_turned_index(), up to the
/// maximum of phi_c, peak.index) of one state point. kappa is NaN where its fit failed
/// (I(0) ~ 0): such samples are skipped and counted. Does nothing when the peak is not usable.
/// Errors may be empty.
void add_first_phase(CollapsePoints& points, std::size_t state_point, const std::vector<double>& t,
                     const std::vector<double>& kappa, const std::vector<double>& delta_mu,
                     const std::vector<double>& delta_mu_error, const PeakEstimate& peak,
                     std::size_t start = 0);

struct CollapseOptions {
  /// Largest |kappa| of the linear fit; 0: the median |kappa| (the smaller half of points).
  double linear_max_kappa = 0.0;
};

/// The non-local collapse Delta mu = chi(kappa) (the paper's eq. (2), mu_c = mu(I_c)
/// [1 - chi(kappa)], so chi = Delta mu).
///  - Linear regime: chi = c kappa through the origin (no non-local correction at kappa = 0),
///    the gradient expansion of Bouzid et al., PRL 111, 238301 (2013); gsl_fit_mul/wmul.
///  - Beyond it (our choice, as the paper says the data go "beyond the linear limit", cf.
///    Bouzid et al., EPL 109, 24002 (2015)): chi = a kappa / (1 + b |kappa|), odd, linear
///    with slope a at small kappa and saturating at +-a / b for b > 0 (gsl_multifit_nlinear).
struct NonlocalCollapse {
  Estimate linear_slope;  ///< c of chi = c kappa for |kappa| <= linear_max_kappa
  double linear_max_kappa = kNaN;
  FitQuality linear_quality;
  Estimate a, b;                ///< chi = a kappa / (1 + b |kappa|)
  double covariance_ab = kNaN;  ///< cov(a, b), scaled as a's and b's errors are
  FitQuality quality;           ///< of the saturating fit; rms_residual is the collapse scatter
  double scatter = kNaN;        ///< rms of Delta mu - chi(kappa) over all pooled points
  std::vector<double> scatter_by_state_point;  ///< the same per state point (index = id)
  double at(double kappa) const;               ///< the saturating chi(kappa)
};

/// Fits both forms to the pooled points. The saturating fit is kIllPosed when b < 0 puts
/// its pole 1 / |b| inside the range of |kappa|.
NonlocalCollapse fit_nonlocal_collapse(const CollapsePoints& points,
                                       const CollapseOptions& options = {});

}  // namespace granflow::analysis
