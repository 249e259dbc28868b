#pragma once
// Small builders shared by the tests.
#include <cstdint>
#include <vector>

#include "granflow/engine/material.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/configuration.hpp"

namespace granflow::test {

/// A large periodic box (no walls) holding the given disks at rest; density 1 / (pi/4).
inline Configuration empty_box(double length, double height) {
  Configuration c;
  c.cell.length = length;
  c.cell.periodic_y = true;
  c.cell.box_height = height;
  c.diameters = DiameterDistribution::parse("mono", "test");
  c.density = c.diameters.density();
  return c;
}

/// A cell with walls but no wall disks yet: y_b = 0, y_t = height.
inline Configuration empty_wall_cell(double length, double height) {
  Configuration c;
  c.cell.length = length;
  c.cell.wall_bottom = 0.0;
  c.cell.wall_top = height;
  c.cell.wall_thickness = 1.5;
  c.diameters = DiameterDistribution::parse("mono", "test");
  c.density = c.diameters.density();
  return c;
}

inline Material material(double kn, double e, double mu,
                         DampingConvention d = DampingConvention::kRestitution) {
  Material m;
  m.stiffness = kn;
  m.restitution = e;
  m.friction = mu;
  m.damping = d;
  return m;
}

/// Index of the disk with the given id.
inline std::size_t index_of(const Particles& p, std::uint32_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  return p.size();
}

}  // namespace granflow::test
