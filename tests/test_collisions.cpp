// Binary collisions in the engine against the clipped spring-dashpot closed form
// (damping.hpp; Schwager & Poeschel, Phys. Rev. E 78, 051304 (2008)).
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/engine/damping.hpp"
#include "granflow/engine/simulation.hpp"
#include "support.hpp"

using namespace granflow;
using granflow::test::index_of;

namespace {

/// Head-on collision of disks of radii ra and rb approaching at unit speed; returns the
/// measured restitution (separation speed / approach speed) and checks momentum.
double head_on(double ra, double rb, const Material& m, double gap_phase) {
  Configuration c = test::empty_box(40.0, 40.0);
  c.particles.add(0, Body::kFlowing, 10.0, 20.0, ra, c.density);
  c.particles.add(1, Body::kFlowing, 10.0 + ra + rb + 0.01 + gap_phase, 20.0, rb, c.density);
  c.particles.vx[0] = 0.5;
  c.particles.vx[1] = -0.5;
  const double p0 = c.particles.mass[0] * 0.5 - c.particles.mass[1] * 0.5;
  Simulation sim(c, ContactModel::make(m));
  for (int s = 0; s < 200000; ++s) {
    sim.step();
    const Particles& p = sim.particles();
    const double dx = std::abs(p.x[index_of(p, 1)] - p.x[index_of(p, 0)]);
    if (dx > ra + rb + 0.005 && p.vx[index_of(p, 1)] > p.vx[index_of(p, 0)]) break;
  }
  const Particles& p = sim.particles();
  const std::size_t a = index_of(p, 0), b = index_of(p, 1);
  CHECK(p.mass[a] * p.vx[a] + p.mass[b] * p.vx[b] == Approx(p0).margin(1e-12));
  return p.vx[b] - p.vx[a];
}

/// A disk dropped at unit speed onto a wall disk of radius rw (at rest); measured e.
double onto_wall(double r, double rw, const Material& m, double gap_phase) {
  Configuration c = test::empty_wall_cell(20.0, 10.0);
  c.particles.add(0, Body::kFlowing, 5.0, rw + r + 0.01 + gap_phase - 0.5 * rw, r, c.density);
  c.particles.add(1, Body::kBottomWall, 5.0, -0.5 * rw, rw, c.density);
  c.particles.vy[0] = -1.0;
  Simulation sim(c, ContactModel::make(m));
  for (int s = 0; s < 200000; ++s) {
    sim.step();
    const Particles& p = sim.particles();
    const std::size_t i = index_of(p, 0);
    if (p.y[i] - (-0.5 * rw) > r + rw + 0.005 && p.vy[i] > 0.0) break;
  }
  const Particles& p = sim.particles();
  return p.vy[index_of(p, 0)];
}

}  // namespace

Material resolved(double kn, double e, DampingConvention d) {
  Material m = test::material(kn, e, 0.0, d);
  m.dt_fraction = 1.0 / 2000.0;  // resolves the contact: discretisation error << 1e-3
  return m;
}

TEST_CASE("binary collisions bounce with the requested restitution", "[collision][physics]") {
  const double kn = 1e5;
  const auto kRest = DampingConvention::kRestitution, kLmp = DampingConvention::kLammps;
  for (double e : {0.1, 0.5, 0.9}) {
    for (double phase : {0.0, 0.00013}) {  // different offsets of the impact within a step
      INFO("e = " << e << ", phase = " << phase);
      // Restitution convention: every pair, whatever its masses, bounces with e.
      CHECK(head_on(0.5, 0.5, resolved(kn, e, kRest), phase) == Approx(e).margin(1e-3));
      CHECK(head_on(0.3, 0.7, resolved(kn, e, kRest), phase) == Approx(e).margin(1e-3));
      CHECK(onto_wall(0.5, 0.6, resolved(kn, e, kRest), phase) == Approx(e).margin(1e-3));
      // LAMMPS convention: eta = m_eff gamma_n with gamma_n = 2 zeta sqrt(k_n / (1/2)), so
      // mean grains bounce with e and another pair with the e of its own damping ratio
      // eta / (2 sqrt(k_n M)), M the mass that oscillates (m_eff; the grain's own mass
      // against an immovable wall disk).
      const double zeta = damping_ratio_for_restitution(e);
      CHECK(head_on(0.5, 0.5, resolved(kn, e, kLmp), phase) == Approx(e).margin(1e-3));
      const double ma = 0.3 * 0.3 / 0.25, mb = 0.7 * 0.7 / 0.25;  // a mean grain has mass 1
      const double m_eff = ma * mb / (ma + mb);
      CHECK(head_on(0.3, 0.7, resolved(kn, e, kLmp), phase) ==
            Approx(clipped_collision(zeta * m_eff / std::sqrt(0.5 * m_eff)).restitution)
                .margin(1e-3));
      const double mw = 0.6 * 0.6 / 0.25, m_wall = 1.0 * mw / (1.0 + mw);
      CHECK(
          onto_wall(0.5, 0.6, resolved(kn, e, kLmp), phase) ==
          Approx(clipped_collision(zeta * m_wall / std::sqrt(0.5 * 1.0)).restitution).margin(1e-3));
    }
  }
}

TEST_CASE("restitution at the default time step converges at first order", "[collision][physics]") {
  // Kick-drift-kick evaluates the damping with half-step velocities and the damping force
  // jumps at contact onset, so the error is O(dt), as in LAMMPS fix nve/sphere.
  for (double e : {0.1, 0.5, 0.9}) {
    double previous = 1.0;
    for (double fraction : {1.0 / 25.0, 1.0 / 100.0, 1.0 / 400.0}) {
      Material m = test::material(1e5, e, 0.0);
      m.dt_fraction = fraction;
      double worst = 0.0;
      for (double phase : {0.0, 0.0011, 0.0023, 0.0037})
        worst = std::max(worst, std::abs(head_on(0.5, 0.5, m, phase * fraction * 25.0) - e));
      INFO("e = " << e << ", dt/t_c = " << fraction << ", worst error " << worst);
      if (fraction == 1.0 / 25.0) CHECK(worst < 0.02);
      CHECK(worst < previous);
      previous = worst;
    }
    CHECK(previous < 2e-3);
  }
}
