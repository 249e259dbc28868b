// One material for both engines: the soft contact law and the hard collision rule of a case,
// and Walton's beta_0 matched to the soft contact.
#include <cmath>

#include "granflow/engine/damping.hpp"
#include "internal.hpp"

namespace granflow::crosscheck {

Material soft_material(const ShearedCrosscheckSpec& spec, double friction, double kn) {
  Material m;
  m.stiffness = kn;
  m.stiffness_ratio = spec.kt_ratio;
  m.restitution = spec.restitution;
  m.friction = friction;
  return m;
}

double beta0_of(const ShearedCrosscheckSpec& spec) {
  return std::isnan(spec.tangential_restitution)
             ? matched_tangential_restitution(spec.kt_ratio, spec.restitution)
             : spec.tangential_restitution;
}

double soft_collision_time(const ShearedCrosscheckSpec& spec, double S, double P) {
  return ContactModel::make(soft_material(spec, 0.0, S * P)).collision_time;
}

CollisionModel hard_model(const ShearedCrosscheckSpec& spec, double friction, double tc) {
  CollisionModel m;
  m.restitution = spec.restitution;
  m.friction = friction;
  m.tangential_restitution = friction > 0.0 ? beta0_of(spec) : -1.0;
  m.tc = tc;
  m.tc_friction = spec.tc_friction;
  return m;
}

double matched_tangential_restitution(double kt_ratio, double restitution) {
  rule_of(sheared_crosscheck_rules(), "kt_ratio").check(kt_ratio);
  const double duration = clipped_collision(damping_ratio_for_restitution(restitution)).duration;
  const double q = 0.5;  // I = q m r^2 for a disk
  return -std::cos(std::sqrt(kt_ratio * (1.0 + 1.0 / q)) * duration);
}

}  // namespace granflow::crosscheck
