#pragma once
/// \file derived.hpp
/// Derived quantities of the paper (shear-reversal-paper.md): the inertial number, the
/// steady mu(I) law and the departure Delta mu from it. Units: lengths in d, times in
/// 1/gamma_w, stresses in m_p gamma_w^2 (docs/units.md); I, mu and Delta mu are numbers.
#include <vector>

#include "granflow/analysis/fit_result.hpp"

namespace granflow::analysis {

/// The steady friction law mu(I) = mu1 + (mu2 - mu1) / (1 + I0 / I)
/// (Jop, Forterre & Pouliquen, Nature 441, 727 (2006); the paper's fit of its fig. 3(a)).
struct MuOfI {
  double mu1 = 0.277;  ///< mu at I -> 0+
  double mu2 = 0.85;   ///< mu at I -> infinity
  double i0 = 0.364;   ///< crossover inertial number
};

/// The paper's values (mu1 = 0.277, mu2 = 0.85, I0 = 0.364).
inline constexpr MuOfI kPaperMuOfI{};

/// mu(I), extended to I < 0 as an odd function, mu(-I) = -mu(I): the paper's introduction
/// ("lim_{I -> +-0} mu(I) = +-mu_0"); right after a reversal the central shear rate along
/// the new drive is negative. At I = 0 it returns 0 (the sign is undefined there).
double mu_of_i(const MuOfI& law, double inertial_number);

/// d mu / d I of the same law (odd extension: an even function of I).
double mu_of_i_slope(const MuOfI& law, double inertial_number);

/// Inertial number I = gamma d / sqrt(P / rho) (GDR MiDi, Eur. Phys. J. E 14, 341 (2004)):
/// gamma in gamma_w, P in m_p gamma_w^2 (2D: force per length), rho in m_p / d^2 (area
/// density of the grain material), d in d. NaN when P <= 0 (I is undefined without
/// pressure); the fits reject NaN inputs with kInvalidInput.
double inertial_number(double shear_rate, double pressure, double density, double diameter = 1.0);

/// The same, bin by bin (vectors of equal length).
std::vector<double> inertial_number_profile(const std::vector<double>& shear_rate,
                                            const std::vector<double>& pressure, double density,
                                            double diameter = 1.0);

/// Delta mu = (mu(I_c) - mu_c) / mu(I_c), the paper's eq. (1), with mu(I) the steady law.
/// NaN when mu(I_c) = 0 (I_c = 0 exactly).
double delta_mu(const MuOfI& law, double central_inertial_number, double central_mu);

/// Delta mu with its error propagated to first order from independent errors of I_c and
/// mu_c: dDelta/dmu_c = -1 / mu(I), dDelta/dI = mu_c mu'(I) / mu(I)^2 (the law taken exact).
Estimate delta_mu(const MuOfI& law, const Estimate& central_inertial_number,
                  const Estimate& central_mu);

/// Delta mu(t) for a whole series (vectors of equal length).
std::vector<double> delta_mu_series(const MuOfI& law, const std::vector<double>& inertial_number,
                                    const std::vector<double>& mu);

}  // namespace granflow::analysis
