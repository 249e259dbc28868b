// Event-driven hard disks between the paper's rough walls (disks of infinite mass moving
// rigidly at +-U_w), and dense starts by Lubachevsky-Stillinger growth.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "granflow/eddm/growth.hpp"
#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"

using namespace granflow;
using eddm::CollisionModel;

namespace {

/// A small wall cell (N = 150, L = 12) with random velocities of the flowing disks.
Configuration wall_cell(std::uint64_t seed) {
  WallCellSpec spec;
  spec.flowing = 150;
  spec.length = 12.0;
  spec.packing_fraction = 0.5;
  spec.seed = seed;
  Configuration c = make_wall_cell(spec);
  Rng rng(seed);
  for (std::size_t i = 0; i < c.particles.size(); ++i)
    if (c.particles.body[i] == Body::kFlowing) {
      c.particles.vx[i] = 2.0 * uniform01(rng) - 1.0;
      c.particles.vy[i] = 2.0 * uniform01(rng) - 1.0;
    }
  return c;
}

}  // namespace

TEST_CASE("static walls reflect elastic disks without loss or escape", "[eddm][walls]") {
  eddm::Simulation sim(wall_cell(2), CollisionModel{});
  REQUIRE(sim.uses_cells());
  const double e0 = sim.kinetic_energy();
  sim.run_collisions(40000);
  CHECK(sim.totals().wall_collisions > 1000);
  CHECK(sim.kinetic_energy() == Approx(e0).epsilon(1e-12));
  CHECK(sim.max_overlap() < 1e-12);
  const Cell& cell = sim.cell();
  for (std::size_t i = 0; i < sim.size(); ++i)
    if (sim.body(i) == Body::kFlowing) {
      CHECK(sim.y(i) > cell.wall_bottom - cell.wall_thickness);
      CHECK(sim.y(i) < cell.wall_top + cell.wall_thickness);
    }
}

TEST_CASE("sheared walls drag the disks: wall stresses along the drive in both directions",
          "[eddm][walls]") {
  // Rough TC-inelastic disks sheared at U_w = +-1; the wall shear stress tau is reported
  // along the drive (units.hpp), so it is positive for both signs, as is the pressure.
  CollisionModel m;
  m.restitution = 0.9;
  m.friction = 0.4;
  m.tangential_restitution = 0.2;
  m.tc = 1e-4;
  eddm::Simulation sim(wall_cell(4), m);
  for (const double u : {1.0, -1.0}) {
    INFO("U_w = " << u);
    sim.set_wall_speed(u);
    sim.advance_to(sim.time() + 20.0);  // spin-up
    const eddm::CollisionTotals a = sim.totals();
    sim.advance_to(sim.time() + 40.0);
    const eddm::IntervalAverages avg = eddm::interval_averages(sim, a, sim.totals());
    CHECK(avg.walls.pressure > 0.0);
    CHECK(avg.walls.shear > 0.0);
    CHECK(avg.walls.shear < avg.walls.pressure);  // mu < 1
    CHECK(avg.temperature > 0.0);
    // Mean flow follows the walls: the top half moves with the top wall.
    const auto strips = eddm::measure_strips(sim, flow_bins(sim.cell(), 2));
    CHECK(strips.u[1] * u > 0.0);
    CHECK(strips.u[0] * u < 0.0);
    CHECK(0.5 * (strips.phi[0] + strips.phi[1]) ==
          Approx(global_packing_fraction(sim.configuration())).epsilon(1e-12));
  }
  CHECK(sim.max_overlap() < 1e-10);
}

TEST_CASE("Lubachevsky-Stillinger growth reaches a dense polydisperse packing", "[eddm][growth]") {
  BoxSpec spec;
  spec.count = 300;
  spec.packing_fraction = 0.45;
  spec.seed = 8;
  Configuration c = make_periodic_box(spec);  // uniform [0.5, 1.5]
  Rng rng(3);
  std::map<std::uint32_t, double> radii;
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    c.particles.vx[i] = 2.0 * uniform01(rng) - 1.0;
    c.particles.vy[i] = 2.0 * uniform01(rng) - 1.0;
    radii[c.particles.id[i]] = c.particles.radius[i];
  }
  eddm::GrowthSpec g;
  g.packing_fraction = 0.72;
  const Configuration dense = eddm::grow_packing(c, g);
  CHECK(global_packing_fraction(dense) == Approx(0.72).epsilon(1e-12));
  CHECK(min_surface_gap(dense) > -1e-12);
  for (std::size_t i = 0; i < dense.particles.size(); ++i)
    CHECK(dense.particles.radius[i] == radii.at(dense.particles.id[i]));
  g.packing_fraction = 0.3;
  CHECK_THROWS_AS(eddm::grow_packing(c, g), InputError);
}
