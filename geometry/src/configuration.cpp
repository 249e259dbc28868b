#include "granflow/geometry/configuration.hpp"

#include <cmath>
#include <unordered_set>

#include "granflow/geometry/error.hpp"

namespace granflow {

std::string Configuration::property(const std::string& key, const std::string& fallback) const {
  for (const auto& [k, v] : properties)
    if (k == key) return v;
  return fallback;
}

void Configuration::set_property(const std::string& key, const std::string& value) {
  for (auto& [k, v] : properties)
    if (k == key) {
      v = value;
      return;
    }
  properties.emplace_back(key, value);
}

void Configuration::validate(const std::string& source) const {
  const Particles& p = particles;
  const std::size_t n = p.size();
  auto same = [&](std::size_t m, const char* name) {
    if (m != n)
      throw InputError(source + ": array '" + name + "' has " + std::to_string(m) +
                       " entries, expected " + std::to_string(n));
  };
  same(p.y.size(), "y");
  same(p.vx.size(), "vx");
  same(p.vy.size(), "vy");
  same(p.omega.size(), "omega");
  same(p.angle.size(), "angle");
  same(p.radius.size(), "radius");
  same(p.mass.size(), "mass");
  same(p.inertia.size(), "inertia");
  same(p.id.size(), "id");
  same(p.body.size(), "body");
  if (!fx.empty()) {
    same(fx.size(), "fx");
    same(fy.size(), "fy");
    same(torque.size(), "torque");
  }
  if (!list_x.empty()) {
    same(list_x.size(), "list_x");
    same(list_y.size(), "list_y");
  }
  if (!(cell.length > 0.0) || !std::isfinite(cell.length))
    throw InputError(source + ": cell length must be positive, got " + std::to_string(cell.length));
  if (cell.periodic_y && !(cell.box_height > 0.0))
    throw InputError(source + ": periodic box height must be positive");
  if (!cell.periodic_y && !(cell.wall_top > cell.wall_bottom))
    throw InputError(source + ": top wall must lie above the bottom wall");
  std::unordered_set<std::uint32_t> seen;
  for (std::size_t i = 0; i < n; ++i) {
    if (!seen.insert(p.id[i]).second)
      throw InputError(source + ": disk id " + std::to_string(p.id[i]) + " appears twice");
    const double vals[] = {p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], p.radius[i], p.mass[i]};
    for (double v : vals)
      if (!std::isfinite(v))
        throw InputError(source + ": disk id " + std::to_string(p.id[i]) +
                         " has a non-finite value");
    if (!(p.radius[i] > 0.0) || !(p.mass[i] > 0.0))
      throw InputError(source + ": disk id " + std::to_string(p.id[i]) +
                       " needs a positive radius and mass");
    if (cell.periodic_y && p.body[i] != Body::kFlowing)
      throw InputError(source + ": a periodic box cannot hold wall disks");
  }
}

}  // namespace granflow
