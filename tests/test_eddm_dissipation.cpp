// Event-driven hard disks with dissipation: homogeneous cooling (Haff's law), Walton's rule
// for rough disks, the TC model.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>

#include "granflow/eddm/gas.hpp"
#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/simulation.hpp"
#include "support.hpp"

using namespace granflow;
using namespace granflow::eddm;

namespace {

/// An equilibrated elastic gas of N monodisperse disks (m = 1, d = 1) at T = 1.
eddm::Simulation equilibrated(std::size_t n, double phi, std::uint64_t seed) {
  HardGasSpec s;
  s.count = n;
  s.packing_fraction = phi;
  s.seed = seed;
  eddm::Simulation sim(make_hard_gas(s), CollisionModel{});
  sim.run_collisions(20 * n);
  return sim;
}

double rotational_energy(const eddm::Simulation& sim) {
  double e = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i)
    e += 0.25 * sim.mass(i) * sim.radius(i) * sim.radius(i) * sim.omega(i) * sim.omega(i);
  return e;
}

}  // namespace

TEST_CASE("a free inelastic gas cools by Haff's law, per collision and in time", "[eddm][haff]") {
  // 2D homogeneous cooling, Maxwellian to lowest order in 1 - e (Haff, J. Fluid Mech. 134,
  // 401 (1983); 2D: e.g. Brilliantov & Poeschel, Kinetic Theory of Granular Gases (2004)):
  // each collision takes (1 - e^2) T on average, so T(C) = T0 exp(-(1 - e^2) C / N); the
  // collision frequency per disk goes as sqrt(T), so sqrt(T0 / T(t)) = 1 + (1 - e^2) w0 t / 4.
  const std::size_t n = 2000;
  const double e = 0.98, loss = 1.0 - e * e;
  eddm::Simulation sim = equilibrated(n, 0.15, 5);
  const CollisionTotals a = sim.totals();
  sim.run_collisions(5 * n);
  const double w0 = 2.0 * interval_averages(sim, a, sim.totals()).collision_rate;
  const double T0 = temperature(sim), t0 = sim.time();
  const std::uint64_t c0 = sim.collisions();
  CollisionModel model;
  model.restitution = e;
  sim.set_model(model);
  for (int k = 1; k <= 8; ++k) {
    sim.run_collisions(3 * n);  // up to C/N = 24: T falls to ~0.4 T0
    const double per_disk = static_cast<double>(sim.collisions() - c0) / n;
    const double T = temperature(sim);
    INFO("C/N = " << per_disk << ", T/T0 = " << T / T0);
    CHECK(T / T0 == Approx(std::exp(-loss * per_disk)).epsilon(0.02));
    CHECK(std::sqrt(T0 / T) - 1.0 == Approx(loss * w0 * (sim.time() - t0) / 4.0).epsilon(0.04));
  }
}

TEST_CASE("perfectly rough elastic disks conserve energy and equipartition into spin",
          "[eddm][walton]") {
  // beta_0 = 1 (always sticking: mu huge), e = 1: translation and rotation exchange energy at
  // no loss; at equilibrium a disk (I = m r^2 / 2, one rotational degree of freedom) holds
  // T/2 in rotation and T in translation, a share of 1/3.
  eddm::Simulation sim = equilibrated(500, 0.3, 7);
  CollisionModel rough;
  rough.friction = 1e6;
  rough.tangential_restitution = 1.0;
  sim.set_model(rough);
  const double e0 = sim.kinetic_energy();
  CHECK(rotational_energy(sim) == 0.0);
  sim.run_collisions(std::uint64_t{100} * 500);
  CHECK(sim.kinetic_energy() == Approx(e0).epsilon(1e-12));
  CHECK(sim.totals().sliding == 0);
  CHECK(rotational_energy(sim) / sim.kinetic_energy() == Approx(1.0 / 3.0).epsilon(0.05));
}

TEST_CASE("an oblique collision conserves momentum and angular momentum in both branches",
          "[eddm][walton]") {
  // Disk 0 at unit speed, spinning, hits disk 1 (at rest) off-centre; angular momentum
  // about the origin sum m (x v_y - y v_x) + I omega is conserved by any pair impulse (this
  // checks the sign of the torque), and Walton's branch follows from |g_t / g_n|.
  for (const double mu : {1e6, 0.05}) {
    INFO("mu = " << mu);
    Configuration c = test::empty_box(40.0, 40.0);
    c.particles.add(0, Body::kFlowing, 10.0, 20.0, 0.5, c.density);
    c.particles.add(1, Body::kFlowing, 12.0, 20.4, 0.5, c.density);
    c.particles.vx[0] = 1.0;
    c.particles.omega[0] = 3.0;
    CollisionModel m;
    m.restitution = 0.7;
    m.friction = mu;
    m.tangential_restitution = 0.4;
    eddm::Simulation sim(c, m);
    auto angular = [&] {
      double l = 0.0;
      for (std::size_t i = 0; i < 2; ++i)
        l += sim.mass(i) * (sim.x(i) * sim.vy(i) - sim.y(i) * sim.vx(i)) +
             0.5 * sim.mass(i) * sim.radius(i) * sim.radius(i) * sim.omega(i);
      return l;
    };
    // Contact-point velocities along n (from disk 1 to disk 0) and t = (-n_y, n_x), for the
    // velocities v (vx0, vy0, w0, vx1, vy1, w1) and the positions at the clock.
    const std::size_t a = sim.id(0) == 0 ? 0 : 1, b = 1 - a;
    auto velocities = [&] {
      return std::array<double, 6>{sim.vx(a), sim.vy(a), sim.omega(a),
                                   sim.vx(b), sim.vy(b), sim.omega(b)};
    };
    auto contact = [&](const std::array<double, 6>& v, double& gn, double& gt) {
      const double dx = sim.x(a) - sim.x(b), dy = sim.y(a) - sim.y(b), d = std::hypot(dx, dy);
      const double nx = dx / d, ny = dy / d, wx = v[0] - v[3], wy = v[1] - v[4];
      gn = wx * nx + wy * ny;
      gt = -wx * ny + wy * nx - 0.5 * (v[2] + v[5]);
    };
    const double l0 = angular(), px0 = sim.momentum_x(), py0 = sim.momentum_y();
    const auto before = velocities();
    sim.run_collisions(1);  // at t = 2 - sqrt(1 - 0.4^2): the clock stops at the contact
    double gn0 = 0.0, gt0 = 0.0, gn1 = 0.0, gt1 = 0.0;
    contact(before, gn0, gt0);
    contact(velocities(), gn1, gt1);
    CHECK(sim.time() == Approx(2.0 - std::sqrt(1.0 - 0.16)));
    CHECK(sim.momentum_x() == Approx(px0).margin(1e-14));
    CHECK(sim.momentum_y() == Approx(py0).margin(1e-14));
    CHECK(angular() == Approx(l0).margin(1e-12));
    CHECK(gn1 == Approx(-0.7 * gn0).epsilon(1e-9));
    if (mu > 1.0) {
      CHECK(sim.totals().sliding == 0);
      CHECK(gt1 == Approx(-0.4 * gt0).epsilon(1e-9));
    } else {
      // Sliding: the tangential impulse is mu J_n, J_n = m_eff (1 + e) |g_n|, m_eff = 1/2;
      // it changes g_t by J_t (1/m_eff)(1 + 1/q) = 6 J_t (q = 1/2).
      CHECK(sim.totals().sliding == 1);
      const double jn = 0.5 * 1.7 * std::abs(gn0);
      CHECK(std::abs(gt1 - gt0) == Approx(6.0 * mu * jn).epsilon(1e-9));
    }
  }
}

TEST_CASE("the TC model makes collisions within t_c elastic and reports their share",
          "[eddm][tc]") {
  // Luding & McNamara, Granular Matter 1, 113 (1998). With t_c -> infinity only a disk's
  // first collision can dissipate: at most N/2 inelastic collisions.
  const std::size_t n = 500;
  double previous = -1.0;
  for (const double tc : {0.0, 0.05, 1e9}) {
    INFO("t_c = " << tc);
    eddm::Simulation sim = equilibrated(n, 0.3, 9);
    CollisionModel m;
    m.restitution = 0.5;
    m.tc = tc;
    sim.set_model(m);
    const CollisionTotals a = sim.totals();
    sim.run_collisions(10 * n);
    const double share = interval_averages(sim, a, sim.totals()).tc_elastic_fraction;
    CHECK(share > previous);
    if (tc == 0.0) CHECK(share == 0.0);
    if (tc > 1.0) CHECK(share >= 1.0 - 0.5 * n / (10.0 * n));
    previous = share;
  }
}

namespace {

/// Two spinning disks about to collide obliquely; disk 0 remembers a collision at t = 0
/// (eddm.tc_recent), so their collision falls within t_c of the model below.
Configuration tc_pair() {
  Configuration c = test::empty_box(40.0, 40.0);
  c.particles.add(0, Body::kFlowing, 10.0, 20.0, 0.5, c.density);
  c.particles.add(1, Body::kFlowing, 12.0, 20.4, 0.5, c.density);
  c.particles.vx[0] = 1.0;
  c.particles.omega[0] = 3.0;
  c.set_property("eddm.tc_recent", "0:0");
  return c;
}

/// e_n = 0.5, Walton's rule with friction \a mu and beta_0 = 0.4, TC duration 10.
CollisionModel tc_pair_model(double mu) {
  CollisionModel m;
  m.restitution = 0.5;
  m.friction = mu;
  m.tangential_restitution = 0.4;
  m.tc = 10.0;
  return m;
}

}  // namespace

TEST_CASE("a TC-elastic oblique collision keeps Walton's tangential impulse", "[eddm][tc]") {
  // Luding & McNamara, Granular Matter 1, 113 (1998): within t_c the normal restitution is 1.
  // The tangential part keeps Walton's rule with the same mu_p and beta_0 (collision_rule.hpp,
  // docs/crosscheck.md), so the collision loses energy only through its tangential part:
  // dE = J_t (g_t + g_t') / 2 = (g_t'^2 - g_t^2) m_t / 2, m_t = 1 / (1/m_eff)(1 + 1/q) = 1/6.
  // Disk 0 remembers a collision at t = 0 (eddm.tc_recent), so its next one is within t_c.
  for (const double mu : {1e6, 0.05, 0.0}) {
    INFO("mu = " << mu);
    eddm::Simulation sim(tc_pair(), tc_pair_model(mu));
    const std::size_t a = sim.id(0) == 0 ? 0 : 1, b = 1 - a;
    auto contact = [&](double& gn, double& gt) {
      const double dx = sim.x(a) - sim.x(b), dy = sim.y(a) - sim.y(b), d = std::hypot(dx, dy);
      const double nx = dx / d, ny = dy / d;
      const double wx = sim.vx(a) - sim.vx(b), wy = sim.vy(a) - sim.vy(b);
      gn = wx * nx + wy * ny;
      gt = -wx * ny + wy * nx - 0.5 * (sim.omega(a) + sim.omega(b));
    };
    // The contact geometry of the collision instant from the pre-collision velocities: the
    // disks fly freely until then, so the positions at the clock after the run serve both.
    const std::array<double, 6> v0{sim.vx(a), sim.vy(a), sim.omega(a),
                                   sim.vx(b), sim.vy(b), sim.omega(b)};
    const double e0 = sim.kinetic_energy();  // spins included
    sim.run_collisions(1);
    REQUIRE(sim.totals().collisions == 1);
    CHECK(sim.totals().tc_elastic == 1);
    double gn1 = 0.0, gt1 = 0.0;
    contact(gn1, gt1);
    {
      // g before, at the collision positions.
      const double dx = sim.x(a) - sim.x(b), dy = sim.y(a) - sim.y(b), d = std::hypot(dx, dy);
      const double nx = dx / d, ny = dy / d, wx = v0[0] - v0[3], wy = v0[1] - v0[4];
      const double gn0 = wx * nx + wy * ny, gt0 = -wx * ny + wy * nx - 0.5 * (v0[2] + v0[5]);
      CHECK(gn1 == Approx(-gn0).epsilon(1e-9));  // e_n = 1
      if (mu > 1.0) {
        CHECK(sim.totals().sliding == 0);
        CHECK(gt1 == Approx(-0.4 * gt0).epsilon(1e-9));  // sticking, beta_0 kept
      } else if (mu > 0.0) {
        // Coulomb-limited: |J_t| = mu J_n with J_n = m_eff (1 + 1) |g_n| (e_n = 1).
        CHECK(sim.totals().sliding == 1);
        const double jn = 0.5 * 2.0 * std::abs(gn0);
        CHECK(std::abs(gt1 - gt0) == Approx(6.0 * mu * jn).epsilon(1e-9));
      } else {
        CHECK(gt1 == Approx(gt0).epsilon(1e-12));  // smooth: no tangential impulse
      }
      const double e1 = sim.kinetic_energy();
      CHECK(e1 - e0 == Approx((gt1 * gt1 - gt0 * gt0) / 12.0).margin(1e-12));
      if (mu > 0.0) CHECK(e1 < e0 - 1e-3);
    }
  }
}

TEST_CASE("tc_friction off makes a TC collision smooth and elastic (the earlier rule)",
          "[eddm][tc]") {
  CollisionModel m = tc_pair_model(0.05);
  m.tc_friction = false;
  eddm::Simulation sim(tc_pair(), m);
  const double e0 = sim.kinetic_energy(), w0 = sim.omega(sim.id(0) == 0 ? 0 : 1);
  sim.run_collisions(1);
  CHECK(sim.totals().tc_elastic == 1);
  CHECK(sim.totals().sliding == 0);
  CHECK(sim.kinetic_energy() == Approx(e0).epsilon(1e-12));
  CHECK(sim.omega(sim.id(0) == 0 ? 0 : 1) == w0);  // no tangential impulse, no torque
  // The choice travels with the configuration.
  CHECK_FALSE(stored_collision_model(sim.configuration(), CollisionModel{}).tc_friction);
}
