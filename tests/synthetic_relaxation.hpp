#pragma once
// Synthetic relaxations with known answers: the per-half-period central series of one state
// point built from closed forms, plus noise that is correlated along the time since the
// reversal (as in a simulation: one configuration evolves through a half period).
//
//   Delta mu(t) = D exp(-t / tau1)               (the first phase, tau_1)
//   phi_c(t)   = phi_inf + B (exp(-t / tau2) - exp(-t / tau_rise))
//                                                (rise to a maximum, tail with tau_2)
//   P_c = P, gamma_c = I_c sqrt(P / rho), tau_c = P mu(I_c) (1 - Delta mu(t)),
//
// with the steady values on the paper's laws: phi_inf = phi* - m I_c and mu(I_c) the paper's
// mu(I) (mu1 = 0.277, mu2 = 0.85, I0 = 0.364; phi* = 0.813, m = 0.28). The rise is twice as
// fast as tau_1, so from t_max + 3 tau_1 on the tail is one exponential to 1e-4.
//
// Optionally I_c relaxes too, I_c(t) = I (1 + a exp(-t / tau2)), and then tau_c = P mu(I_c(t))
// (1 - Delta mu(t)): mu_c is on mu(I) once Delta mu has died out; phi_c may be put on phi(I)
// as well, phi_c(t) = phi* - m I_c(t) + offset, or keep its bump (+ offset), off phi(I).
#include <cmath>
#include <vector>

#include "granflow/analysis/central_relaxation.hpp"
#include "test_analysis_support.hpp"

namespace granflow::test {

struct SyntheticPoint {
  double tau1 = 0.15, tau2 = 1.0;  ///< the answers, in 1/gamma_w
  double inertial = 0.03;          ///< steady I_c
  double pressure = 100.0;         ///< P_c, in m_p gamma_w^2
  double density = 1.0 / (3.14159265358979323846 / 4.0 * 13.0 / 12.0);  ///< rho of the paper
  double phi_star = 0.813, m = 0.28;                                    ///< the paper's phi(I)
  double delta0 = 0.5;                                                  ///< D
  double bump = 0.02;  ///< B (the simulations: 0.015-0.06)
  /// Noise per half period and sample: sd of phi_c, of tau_c / (P mu), of P / P and of
  /// gamma / gamma; correlation time along t, in 1/gamma_w.
  double noise_phi = 4.5e-3, noise_mu = 0.25, noise_p = 0.02, noise_gamma = 0.05;
  double correlation_time = 0.2;
  /// Wall pressure, a constant factor times P_c (the walls carry the same P on average).
  double wall_factor = 1.0;
  double inertial_amplitude = 0.0;  ///< a of I_c(t) (0: I_c constant)
  bool phi_on_law = false;          ///< phi_c(t) = phi* - m I_c(t) + offset
  double phi_offset = 0.0;          ///< the law's misfit at this state point

  double tau_rise() const { return 0.5 * tau1; }
  double phi_inf() const { return phi_star - m * inertial; }
  double mu_inf() const { return analysis::mu_of_i(analysis::kPaperMuOfI, inertial); }
  double inertial_at(double t) const {
    return inertial * (1.0 + inertial_amplitude * std::exp(-t / tau2));
  }
  double shear_rate() const { return inertial * std::sqrt(pressure / density); }  ///< steady
  double shear_rate(double t) const { return inertial_at(t) * std::sqrt(pressure / density); }
  /// mu_c(t) / (1 - Delta mu(t)): mu(I_c(t)).
  double mu_law(double t) const { return analysis::mu_of_i(analysis::kPaperMuOfI, inertial_at(t)); }
  double delta_mu(double t) const { return delta0 * std::exp(-t / tau1); }
  double phi(double t) const {
    if (phi_on_law) return phi_star - m * inertial_at(t) + phi_offset;
    return phi_inf() + bump * (std::exp(-t / tau2) - std::exp(-t / tau_rise())) + phi_offset;
  }
  /// The maximum of phi(t): d/dt = 0.
  double t_max() const {
    const double r = tau_rise();
    return std::log(tau2 / r) * r * tau2 / (tau2 - r);
  }
};

/// Log-spaced sample times (the manifests' default spacing).
inline std::vector<double> log_sample_times(double first, double last, std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i)
    t[i] = first * std::pow(last / first, static_cast<double>(i) / (static_cast<double>(n) - 1.0));
  return t;
}

/// Ornstein-Uhlenbeck noise along \a t (unit variance, correlation exp(-dt / tc)).
inline std::vector<double> correlated_noise(const std::vector<double>& t, double tc, Rng& rng) {
  std::vector<double> x(t.size());
  for (std::size_t j = 0; j < t.size(); ++j) {
    const double rho = j == 0 ? 0.0 : std::exp(-(t[j] - t[j - 1]) / tc);
    x[j] = (j == 0 ? 0.0 : rho * x[j - 1]) + std::sqrt(1.0 - rho * rho) * gaussian(rng);
  }
  return x;
}

/// \a halves half periods of the state point at the times \a t.
inline analysis::CentralCycles synthetic_cycles(const SyntheticPoint& s,
                                                const std::vector<double>& t, std::size_t halves,
                                                Rng& rng) {
  analysis::CentralCycles c;
  for (analysis::CycleMatrix* m :
       {&c.phi_c, &c.pressure, &c.shear_stress, &c.shear_rate, &c.wall_pressure})
    *m = analysis::CycleMatrix{halves, t.size(), {}};
  for (std::size_t h = 0; h < halves; ++h) {
    const auto n_phi = correlated_noise(t, s.correlation_time, rng);
    const auto n_mu = correlated_noise(t, s.correlation_time, rng);
    const auto n_p = correlated_noise(t, s.correlation_time, rng);
    const auto n_g = correlated_noise(t, s.correlation_time, rng);
    for (std::size_t j = 0; j < t.size(); ++j) {
      const double p = s.pressure * (1.0 + s.noise_p * n_p[j]);
      c.phi_c.values.push_back(s.phi(t[j]) + s.noise_phi * n_phi[j]);
      c.pressure.values.push_back(p);
      c.shear_rate.values.push_back(s.shear_rate(t[j]) * (1.0 + s.noise_gamma * n_g[j]));
      c.shear_stress.values.push_back(p * s.mu_law(t[j]) *
                                      (1.0 - s.delta_mu(t[j]) + s.noise_mu * n_mu[j]));
      c.wall_pressure.values.push_back(s.wall_factor * p);
    }
  }
  return c;
}

}  // namespace granflow::test
