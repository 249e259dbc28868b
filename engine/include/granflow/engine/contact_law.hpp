#pragma once
/// \file contact_law.hpp
/// The soft-contact law as small stateless parts, assembled into one contact's force in
/// one place (engine/src/contact_force.hpp) for the pair kernels and the reference loop.
/// Conventions: n points from grain j to grain i, t = (-n_y, n_x); forces are those on
/// grain i (grain j gets the opposite).
#include <cmath>

namespace granflow::contact {

/// Normal force: linear spring plus viscous damping, clipped at zero (no attraction).
/// \a overlap in d, \a normal_velocity = (v_i - v_j) . n in d gamma_w (negative when
/// approaching), \a stiffness k_n in m_p gamma_w^2, \a damping eta_n in m_p gamma_w.
inline double normal_force(double overlap, double normal_velocity, double stiffness,
                           double damping) {
  const double f = stiffness * overlap - damping * normal_velocity;
  return f > 0.0 ? f : 0.0;
}

/// Tangential relative velocity at the contact point along t, in d gamma_w: the grains'
/// relative velocity minus the surface velocities from spin (omega_i r_i + omega_j r_j).
inline double tangential_velocity(double dvx, double dvy, double tx, double ty, double omega_i,
                                  double radius_i, double omega_j, double radius_j) {
  return dvx * tx + dvy * ty - (omega_i * radius_i + omega_j * radius_j);
}

/// Cundall-Strack tangential force with a Coulomb limit. Advances the spring \a xi (in d) by
/// the tangential slip of this step, returns the force along t. On sliding the spring is
/// rescaled so that the spring-plus-damping force equals the Coulomb limit mu |F_n|
/// (the LAMMPS gran/hooke/history rule).
inline double tangential_force(double& xi, double tangential_velocity, double normal_force,
                               double stiffness, double damping, double friction, double dt) {
  xi += tangential_velocity * dt;
  double f = -stiffness * xi - damping * tangential_velocity;
  const double limit = friction * normal_force;
  if (std::abs(f) > limit) {
    f = std::copysign(limit, f);
    xi = stiffness > 0.0 ? -(f + damping * tangential_velocity) / stiffness : 0.0;
  }
  return f;
}

/// Torques on the two grains from a tangential force \a ft (along t), in m_p d^2 gamma_w^2:
/// both are -r ft, since the contact lies at -r_i n from i and at +r_j n from j.
inline double torque_on(double radius, double ft) { return -radius * ft; }

}  // namespace granflow::contact
