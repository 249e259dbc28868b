// The reference path: every pair tested at every step, contact history in a map keyed by
// the pair, each contact's force from the same assembly as the pair kernels
// (contact_force.hpp). Slow and obviously correct; the tests compare the fast path with it.
#include <cmath>
#include <map>
#include <string>

#include "contact_force.hpp"
#include "granflow/engine/simulation.hpp"
#include "pair_key.hpp"

namespace granflow {

void Simulation::compute_forces_reference(double spring_dt) {
  const double kn = model_.material.stiffness;
  const kernel::Law law{kn,
                        kn * model_.material.stiffness_ratio,
                        model_.material.friction,
                        model_.material.tangential_damping,
                        options_.max_overlap,
                        spring_dt};
  std::map<std::uint64_t, double> next;
  for (std::uint32_t a = 0; a < p_.size(); ++a) {
    for (std::uint32_t b = a + 1; b < p_.size(); ++b) {
      if (p_.body[a] != Body::kFlowing && p_.body[b] != Body::kFlowing) continue;
      const std::uint32_t i = p_.id[a] < p_.id[b] ? a : b, j = i == a ? b : a;
      const double dx = cell_.min_image_x(p_.x[i] - p_.x[j]);
      const double dy = cell_.min_image_y(p_.y[i] - p_.y[j]);
      const double r2 = dx * dx + dy * dy;
      const double reach = p_.radius[i] + p_.radius[j];
      if (reach - std::sqrt(r2) <= 0.0) continue;  // no overlap
      const std::uint64_t key = pair_key(p_.id[i], p_.id[j]);
      const auto it = reference_history_.find(key);
      const kernel::Contact f = kernel::contact_force(
          dx, dy, reach, r2, p_.vx[i] - p_.vx[j], p_.vy[i] - p_.vy[j], p_.omega[i], p_.radius[i],
          p_.omega[j], p_.radius[j], model_.normal_damping(reduced_mass(i, j)),
          it == reference_history_.end() ? 0.0 : it->second, law);
      if (f.too_deep)
        fail("overlap of disks " + std::to_string(p_.id[i]) + " and " + std::to_string(p_.id[j]) +
             " beyond the guard");
      next[key] = f.xi;
      GRANFLOW_ADD_CONTACT(f, i, j, fx_, fy_, torque_);
      if (record_) contacts_.push_back({i, j, dx, dy, f.fcx, f.fcy, f.fn, f.ft, f.overlap, f.xi});
    }
  }
  reference_history_.swap(next);
}

}  // namespace granflow
