#include "granflow/eddm/collision_rule.hpp"

#include <cmath>

#include "granflow/geometry/error.hpp"

namespace granflow::eddm {

const std::vector<FieldRule>& collision_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"restitution", "", "--restitution", 0, 1, false, "0 <= e_n <= 1"},
    {"friction", "", "--friction", 0, 1e300, false, "mu_p >= 0, finite"},
    {"tangential_restitution", "", "--tangential-restitution", -1, 1, false, "-1 <= beta_0 <= 1"},
    {"tc", "", "--tc", 0, 1e300, false, "t_c >= 0, finite (0: off)"},
  };
  // clang-format on
  return rules;
}

void CollisionModel::validate() const {
  const auto& rules = collision_rules();
  rule_of(rules, "restitution").check(restitution);
  rule_of(rules, "friction").check(friction);
  rule_of(rules, "tangential_restitution").check(tangential_restitution);
  rule_of(rules, "tc").check(tc);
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
