#include "granflow/eddm/collision_rule.hpp"

#include <cmath>

#include "granflow/geometry/error.hpp"

namespace granflow::eddm {

void CollisionModel::validate(const std::string& prefix) const {
  if (!(restitution >= 0.0 && restitution <= 1.0))
    throw InputError(prefix + "restitution must lie in [0, 1], got " + std::to_string(restitution));
  if (!(friction >= 0.0) || !std::isfinite(friction))
    throw InputError(prefix + "friction must be finite and >= 0, got " + std::to_string(friction));
  if (!(tangential_restitution >= -1.0 && tangential_restitution <= 1.0))
    throw InputError(prefix + "tangential-restitution must lie in [-1, 1], got " +
                     std::to_string(tangential_restitution));
  if (!(tc >= 0.0) || !std::isfinite(tc))
    throw InputError(prefix + "tc must be finite and >= 0, got " + std::to_string(tc));
}

Impulse collision_impulse(const ContactKinematics& k, double e, double mu, double beta0) {
  Impulse j;
  const double approach = k.gn - k.surface_rate;
  if (!(approach < 0.0)) return j;
  j.normal = -(1.0 + e) * approach / k.inv_mass;
  if (mu == 0.0 || k.gt == 0.0) return j;
  const double stick = -(1.0 + beta0) * k.gt / (k.inv_mass + k.inv_rotation);
  const double limit = mu * j.normal;
  if (std::abs(stick) <= limit) {
    j.tangential = stick;
  } else {
    j.tangential = k.gt > 0.0 ? -limit : limit;
    j.sliding = true;
  }
  return j;
}

}  // namespace granflow::eddm
