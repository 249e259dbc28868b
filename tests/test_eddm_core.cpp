// Event-driven hard disks: the kernels, the collision rule and the event loop's invariants.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/eddm/collision_rule.hpp"
#include "granflow/eddm/kinematics.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"

using namespace granflow;
using namespace granflow::eddm;

namespace {

/// A periodic box of N hard disks with uniform random velocities, zero momentum.
Configuration gas(std::size_t n, double phi, std::uint64_t seed, const char* diameters = "mono") {
  BoxSpec spec;
  spec.count = n;
  spec.packing_fraction = phi;
  spec.seed = seed;
  spec.diameters = DiameterDistribution::parse(diameters, "test");
  Configuration c = make_periodic_box(spec);
  Rng rng(seed + 7);
  double px = 0.0, py = 0.0, m = 0.0;
  Particles& p = c.particles;
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] = 2.0 * uniform01(rng) - 1.0;
    p.vy[i] = 2.0 * uniform01(rng) - 1.0;
    px += p.mass[i] * p.vx[i];
    py += p.mass[i] * p.vy[i];
    m += p.mass[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] -= px / m;
    p.vy[i] -= py / m;
  }
  return c;
}

}  // namespace

TEST_CASE("time to contact: head-on, miss, grazing, touching", "[eddm][kinematics]") {
  // Unit disks (sigma = 1) 3 apart closing at 1: contact after 2.
  CHECK(time_to_contact(3.0, 0.0, -1.0, 0.0, 1.0, 0.0) == Approx(2.0));
  CHECK(time_to_contact(3.0, 0.0, 1.0, 0.0, 1.0, 0.0) == kNever);   // separating
  CHECK(time_to_contact(3.0, 1.5, -1.0, 0.0, 1.0, 0.0) == kNever);  // passing by
  // Grazing: impact parameter just below sigma gives a finite time near 3 - 0.
  const double t = time_to_contact(3.0, 1.0 - 1e-12, -1.0, 0.0, 1.0, 0.0);
  CHECK(t == Approx(3.0).margin(1e-5));
  // Touching or overlapping: at once if approaching, never if separating.
  CHECK(time_to_contact(1.0 - 1e-15, 0.0, -1.0, 0.0, 1.0, 0.0) == 0.0);
  CHECK(time_to_contact(1.0 - 1e-15, 0.0, 1e-3, 0.0, 1.0, 0.0) == kNever);
  // Growth catches a pair at rest: gap 1 closes at rate 0.5.
  CHECK(time_to_contact(2.0, 0.0, 0.0, 0.0, 1.0, 0.5) == Approx(2.0));
  CHECK(time_to_leave(0.2, 2.0, 0.0, 1.0) == Approx(0.4));
  CHECK(time_to_leave(0.2, -2.0, 0.0, 1.0) == Approx(0.1));
  CHECK(time_to_leave(1.2, 2.0, 0.0, 1.0) == 0.0);
}

TEST_CASE("Walton's rule: restitution, sticking and sliding branches", "[eddm][rule]") {
  // Two like disks (m = 1, r = 1/2, I = m r^2 / 2, so r^2 / I = 2): inv_mass 2, inv_rot 4.
  ContactKinematics k;
  k.inv_mass = 2.0;
  k.inv_rotation = 4.0;
  k.gn = -1.0;
  k.gt = 0.1;
  // Smooth inelastic: g_n' = -e g_n, no tangential impulse.
  Impulse j = collision_impulse(k, 0.8, 0.0, 1.0);
  CHECK(k.gn + j.normal * k.inv_mass == Approx(0.8));
  CHECK(j.tangential == 0.0);
  // Sticking (small g_t / g_n): g_t' = -beta0 g_t.
  j = collision_impulse(k, 0.8, 0.5, 0.4);
  CHECK_FALSE(j.sliding);
  CHECK(k.gt + j.tangential * (k.inv_mass + k.inv_rotation) == Approx(-0.4 * k.gt));
  // Sliding: |J_t| = mu J_n. The switch is at |g_t/g_n| = mu (1 + e)(1 + 1/q) / (1 + beta0)
  // for like disks, q = 1/2 (disk): 0.5 * 1.8 * 3 / 1.4 = 1.9286.
  const double switch_ratio = 0.5 * 1.8 * 3.0 / 1.4;
  k.gt = (switch_ratio - 1e-6);
  CHECK_FALSE(collision_impulse(k, 0.8, 0.5, 0.4).sliding);
  k.gt = (switch_ratio + 1e-6);
  j = collision_impulse(k, 0.8, 0.5, 0.4);
  CHECK(j.sliding);
  CHECK(std::abs(j.tangential) == Approx(0.5 * j.normal));
  CHECK(j.tangential < 0.0);
  // Not approaching: no impulse.
  k.gn = 1e-9;
  CHECK(collision_impulse(k, 0.8, 0.5, 0.4).normal == 0.0);
}

TEST_CASE("elastic hard-disk gas conserves energy and momentum, without overlaps",
          "[eddm][conservation]") {
  for (const char* d : {"mono", "uniform:0.5:1.5", "binary:1:1.4:0.5"}) {
    INFO(d);
    Simulation sim(gas(300, 0.4, 3, d), CollisionModel{});
    REQUIRE(sim.uses_cells());
    const double e0 = sim.kinetic_energy(), px0 = sim.momentum_x(), py0 = sim.momentum_y();
    sim.run_collisions(30000);
    CHECK(sim.collisions() == 30000);
    CHECK(std::abs(sim.kinetic_energy() - e0) / e0 < 1e-12);
    CHECK(std::abs(sim.momentum_x() - px0) < 1e-12);
    CHECK(std::abs(sim.momentum_y() - py0) < 1e-12);
    CHECK(sim.max_overlap() < 1e-12);
    sim.synchronize();
    CHECK(min_surface_gap(sim.configuration()) > -1e-12);
  }
}
