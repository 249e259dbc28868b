#include "granflow/analysis/derived.hpp"

#include <cmath>
#include <stdexcept>

namespace granflow::analysis {

double mu_of_i(const MuOfI& law, double inertial_number) {
  if (inertial_number == 0.0) return 0.0;
  const double a = std::abs(inertial_number);
  const double mu = law.mu1 + (law.mu2 - law.mu1) / (1.0 + law.i0 / a);
  return std::copysign(mu, inertial_number);
}

double mu_of_i_slope(const MuOfI& law, double inertial_number) {
  // d/dI [ (mu2 - mu1) I / (I + I0) ] = (mu2 - mu1) I0 / (I + I0)^2, for I > 0.
  const double a = std::abs(inertial_number);
  return (law.mu2 - law.mu1) * law.i0 / ((a + law.i0) * (a + law.i0));
}

double inertial_number(double shear_rate, double pressure, double density, double diameter) {
  if (!(pressure > 0.0) || !(density > 0.0)) return kNaN;
  return shear_rate * diameter / std::sqrt(pressure / density);
}

std::vector<double> inertial_number_profile(const std::vector<double>& shear_rate,
                                            const std::vector<double>& pressure, double density,
                                            double diameter) {
  if (shear_rate.size() != pressure.size())
    throw std::invalid_argument("inertial_number_profile: shear rate and pressure sizes differ");
  std::vector<double> out(shear_rate.size());
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = inertial_number(shear_rate[k], pressure[k], density, diameter);
  return out;
}

double delta_mu(const MuOfI& law, double central_inertial_number, double central_mu) {
  const double local = mu_of_i(law, central_inertial_number);
  if (local == 0.0) return kNaN;
  return (local - central_mu) / local;
}

Estimate delta_mu(const MuOfI& law, const Estimate& central_inertial_number,
                  const Estimate& central_mu) {
  const double i = central_inertial_number.value;
  const double local = mu_of_i(law, i);
  Estimate out;
  if (local == 0.0) return out;
  out.value = (local - central_mu.value) / local;
  const double d_mu = -1.0 / local;
  const double d_i = central_mu.value * mu_of_i_slope(law, i) / (local * local);
  out.error = std::hypot(d_mu * central_mu.error, d_i * central_inertial_number.error);
  return out;
}

std::vector<double> delta_mu_series(const MuOfI& law, const std::vector<double>& inertial_number,
                                    const std::vector<double>& mu) {
  if (inertial_number.size() != mu.size())
    throw std::invalid_argument("delta_mu_series: I and mu sizes differ");
  std::vector<double> out(mu.size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = delta_mu(law, inertial_number[k], mu[k]);
  return out;
}

}  // namespace granflow::analysis
