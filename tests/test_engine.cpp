// Soft-contact engine: closed-form mechanics, conservation laws, the fast path against the
// reference path, restart bit-identity and the guards.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "granflow/engine/measure.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/engine/reversal.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/strip.hpp"
#include "support.hpp"

using namespace granflow;
using granflow::test::index_of;

TEST_CASE("a sliding disk ends rolling at 2/3 of its speed", "[engine][physics]") {
  // A uniform disk (I = m r^2 / 2) sliding on a frictional plane: friction mu m g slows it
  // and spins it up until v = omega r, which happens at v = 2/3 v0 (a sphere: 5/7);
  // e.g. Landau & Lifshitz, Mechanics, ch. VI. The "plane" is a wall disk of radius 1000.
  Configuration c = test::empty_wall_cell(5000.0, 10.0);
  const double R = 1000.0, r = 0.5, g = 1.0, mu = 0.4, kn = 1e5;
  c.particles.add(0, Body::kFlowing, 2500.0, r - 1.0 / kn, r, c.density);  // resting, m = 1
  c.particles.add(1, Body::kBottomWall, 2500.0, -R, R, c.density);
  c.particles.vx[0] = 1.0;
  Simulation sim(c, ContactModel::make(test::material(kn, 0.5, mu)));
  sim.set_gravity(0.0, -g);
  sim.record_contacts(true);
  const double t_slide = 1.0 / (3.0 * mu * g);  // v0 / (3 mu g)
  bool coulomb_ok = true;
  while (sim.time() < 3.0 * t_slide) {
    sim.step();
    for (const ContactRecord& k : sim.contacts())
      coulomb_ok = coulomb_ok && std::abs(k.ft) <= mu * k.fn * (1.0 + 1e-12);
  }
  CHECK(coulomb_ok);
  REQUIRE(sim.contacts().size() == 1);
  const Particles& p = sim.particles();
  const std::size_t i = index_of(p, 0);
  CHECK(p.vx[i] == Approx(2.0 / 3.0).epsilon(5e-3));
  CHECK(p.omega[i] * r == Approx(-p.vx[i]).epsilon(5e-3));  // rolling: clockwise for +x
}

namespace {

/// An elastic frictionless gas in a periodic box with random velocities (zero total momentum).
Configuration elastic_gas(std::size_t n, double phi, std::uint64_t seed) {
  BoxSpec spec;
  spec.count = n;
  spec.packing_fraction = phi;
  spec.seed = seed;
  Configuration c = make_periodic_box(spec);
  Rng rng(seed + 1);
  double px = 0.0, py = 0.0, m = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    c.particles.vx[i] = 2.0 * uniform01(rng) - 1.0;
    c.particles.vy[i] = 2.0 * uniform01(rng) - 1.0;
    px += c.particles.mass[i] * c.particles.vx[i];
    py += c.particles.mass[i] * c.particles.vy[i];
    m += c.particles.mass[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    c.particles.vx[i] -= px / m;
    c.particles.vy[i] -= py / m;
  }
  return c;
}

double max_energy_error(double dt_fraction, double duration) {
  Material mat = test::material(1e4, 1.0, 0.0);
  mat.dt_fraction = dt_fraction;
  Simulation sim(elastic_gas(200, 0.4, 5), ContactModel::make(mat));
  sim.record_contacts(true);
  sim.step();
  const double e0 = sim.kinetic_energy() + sim.elastic_energy();
  double worst = 0.0;
  while (sim.time() < duration) {
    sim.step();
    worst = std::max(worst, std::abs(sim.kinetic_energy() + sim.elastic_energy() - e0) / e0);
  }
  return worst;
}

}  // namespace

TEST_CASE("an elastic frictionless gas conserves energy and momentum", "[engine][physics]") {
  // Velocity Verlet is symplectic: no drift, fluctuations of order (omega dt)^2.
  const double coarse = max_energy_error(1.0 / 25.0, 5.0);
  const double fine = max_energy_error(1.0 / 50.0, 5.0);
  INFO("relative energy error: " << coarse << " at t_c/25, " << fine << " at t_c/50");
  CHECK(coarse < 1e-3);
  // Second order would give a quarter; the force's kink at contact onset (C1, not C2) adds a
  // lower-order part, measured 0.39.
  CHECK(fine < 0.5 * coarse);

  Material mat = test::material(1e4, 1.0, 0.0);
  Simulation sim(elastic_gas(300, 0.45, 9), ContactModel::make(mat));
  sim.record_contacts(true);
  std::size_t contacts_seen = 0;
  for (int s = 0; s < 3000; ++s) {
    sim.step();
    const Particles& p = sim.particles();
    double px = 0.0, py = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      px += p.mass[i] * p.vx[i];
      py += p.mass[i] * p.vy[i];
      scale += p.mass[i] * std::abs(p.vx[i]);
    }
    REQUIRE(std::abs(px) < 1e-12 * scale);
    REQUIRE(std::abs(py) < 1e-12 * scale);
    contacts_seen += sim.contacts().size();
  }
  CHECK(contacts_seen > 1000);
}

TEST_CASE("the integrator's vector builds give the plain recurrence's bits", "[engine][kernel]") {
  // kick_drift and kick are built for AVX-512, AVX2 and the baseline (target_clones), the
  // processor's best chosen at load time; element-wise products and sums without
  // contraction (-ffp-contract=off) give the same bits in every width. Here against the
  // velocity-Verlet recurrence written out in scalar code: a dilute gas (203 disks, not a
  // multiple of any vector width) under gravity, spinning, before any contact or rebuild.
  Material mat = test::material(1e4, 1.0, 0.0);
  Configuration c = elastic_gas(203, 0.02, 11);
  for (std::size_t i = 0; i < c.particles.size(); ++i) c.particles.omega[i] = 0.1 * double(i % 7);
  Simulation sim(c, ContactModel::make(mat));
  const double gx = 0.3, gy = -1.7, dt = sim.dt(), half = 0.5 * dt;
  sim.set_gravity(gx, gy);
  sim.record_contacts(true);
  Particles p = sim.particles();  // as the constructor ordered them
  const std::uint64_t rebuilds = sim.rebuilds();
  std::vector<double> fx(p.size(), 0.0), fy(p.size(), 0.0);  // the constructor's: no gravity
  for (int s = 0; s < 40; ++s) {
    sim.step();
    REQUIRE(sim.contacts().empty());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double im = 1.0 / p.mass[i];
      p.vx[i] += half * fx[i] * im;
      p.vy[i] += half * fy[i] * im;
      p.x[i] += dt * p.vx[i];
      p.y[i] += dt * p.vy[i];
      p.angle[i] += dt * p.omega[i];
      fx[i] = 0.0 + p.mass[i] * gx;
      fy[i] = 0.0 + p.mass[i] * gy;
      p.vx[i] += half * fx[i] * im;
      p.vy[i] += half * fy[i] * im;
    }
  }
  REQUIRE(sim.rebuilds() == rebuilds);
  const Particles& q = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    INFO("disk " << i);
    CHECK(q.x[i] == p.x[i]);
    CHECK(q.y[i] == p.y[i]);
    CHECK(q.vx[i] == p.vx[i]);
    CHECK(q.vy[i] == p.vy[i]);
    CHECK(q.omega[i] == p.omega[i]);
    CHECK(q.angle[i] == p.angle[i]);
  }
}

TEST_CASE("every contact obeys Newton's third law", "[engine]") {
  // The engine's own per-disk forces (not the records' numbers alone) must be what each
  // contact gives: +F to disk i and -F to disk j. Summing the recorded contact forces that
  // way per disk reproduces the force arrays the integrator used; a pair loop that gave j
  // anything but -F (or dropped a contact, or counted one twice) fails this disk by disk.
  // Soft (k_n = 100) so that a gas at 0.45 holds many contacts at once.
  Material mat = test::material(1e2, 0.5, 0.4);
  Configuration c = elastic_gas(300, 0.45, 4);
  for (std::size_t i = 0; i < c.particles.size(); ++i) c.particles.omega[i] = 0.3 * std::sin(i);
  Simulation sim(c, ContactModel::make(mat));
  sim.run(200);
  sim.record_contacts(true);
  sim.step();
  const Particles& p = sim.particles();
  std::map<std::uint32_t, std::pair<double, double>> from_contacts;
  double scale = 0.0;
  for (const ContactRecord& k : sim.contacts()) {
    // The record itself: F = fn n + ft t with n along the branch vector, t = (-n_y, n_x).
    const double len = std::hypot(k.lx, k.ly);
    const double nx = k.lx / len, ny = k.ly / len;
    CHECK(k.fn * nx - k.ft * ny == Approx(k.fx).margin(1e-9));
    CHECK(k.fn * ny + k.ft * nx == Approx(k.fy).margin(1e-9));
    auto& fi = from_contacts[p.id[k.i]];
    auto& fj = from_contacts[p.id[k.j]];
    fi.first += k.fx;
    fi.second += k.fy;
    fj.first -= k.fx;
    fj.second -= k.fy;
    scale = std::max(scale, std::abs(k.fx) + std::abs(k.fy));
  }
  REQUIRE(sim.contacts().size() > 30);
  const Configuration after = sim.configuration();
  double fx = 0.0, fy = 0.0;
  std::size_t touched = 0;
  for (std::size_t n = 0; n < after.particles.size(); ++n) {
    const auto it = from_contacts.find(after.particles.id[n]);
    const double ex = it == from_contacts.end() ? 0.0 : it->second.first;
    const double ey = it == from_contacts.end() ? 0.0 : it->second.second;
    touched += it != from_contacts.end();
    CHECK(after.fx[n] == Approx(ex).margin(1e-12 * scale));
    CHECK(after.fy[n] == Approx(ey).margin(1e-12 * scale));
    fx += after.fx[n];
    fy += after.fy[n];
  }
  CHECK(touched == from_contacts.size());
  CHECK(std::abs(fx) < 1e-12 * scale * static_cast<double>(after.particles.size()));
  CHECK(std::abs(fy) < 1e-12 * scale * static_cast<double>(after.particles.size()));
}

namespace {

Configuration sheared_cell(std::size_t n, double length, std::uint64_t seed) {
  WallCellSpec spec;
  spec.flowing = n;
  spec.length = length;
  spec.packing_fraction = 0.45;
  spec.seed = seed;
  return make_wall_cell(spec);
}

/// Compresses and shears a small cell so that it has many enduring frictional contacts.
Configuration dense_sheared(std::size_t n, double length) {
  Material mat = test::material(2e4, 0.5, 0.4);
  Simulation sim(sheared_cell(n, length, 2), ContactModel::make(mat));
  sim.set_pressure_control(true, 50.0, 0.5);
  sim.set_shear_rate_follow(1.0);
  sim.run(40000);
  sim.set_pressure_control(false);
  sim.set_shear_rate_follow(0.0);
  return sim.configuration();
}

}  // namespace

TEST_CASE("fast path and reference path agree, and history survives list rebuilds",
          "[engine][neighbours]") {
  Configuration start = dense_sheared(120, 12.0);
  REQUIRE(start.history.size() > 50);  // enduring contacts with loaded springs
  start.list_x.clear();                // let each path build its own bookkeeping
  start.list_y.clear();
  Material mat = test::material(2e4, 0.5, 0.4);
  SimulationOptions fast_opt, ref_opt;
  fast_opt.skin = 0.05;  // small skin: many rebuilds
  ref_opt.reference = true;
  Simulation fast(start, ContactModel::make(mat), fast_opt);
  Simulation ref(start, ContactModel::make(mat), ref_opt);
  fast.set_wall_speed(0.5 * start.cell.flow_height());
  ref.set_wall_speed(0.5 * start.cell.flow_height());
  const std::uint64_t rebuilds0 = fast.rebuilds();
  fast.run(400);
  ref.run(400);
  CHECK(fast.rebuilds() - rebuilds0 >= 10);
  const Particles& a = fast.particles();
  const Particles& b = ref.particles();
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = index_of(b, a.id[i]);
    worst = std::max(worst, std::abs(start.cell.min_image_x(a.x[i] - b.x[j])));
    worst = std::max(worst, std::abs(a.y[i] - b.y[j]));
  }
  CHECK(worst < 1e-9);
  // The springs themselves, pair by pair.
  const auto ha = fast.history(), hb = ref.history();
  REQUIRE(ha.size() == hb.size());
  for (std::size_t k = 0; k < ha.size(); ++k) {
    CHECK(ha[k].lo == hb[k].lo);
    CHECK(ha[k].hi == hb[k].hi);
    CHECK(ha[k].xi == Approx(hb[k].xi).margin(1e-10));
  }
}

TEST_CASE("the pair kernels give the scalar loop's bits", "[engine][kernel]") {
  // The scalar loop (one branch per pair) is the slow, plain version; the split loop and
  // its AVX2 form must reproduce it bit for bit: same positions, velocities, springs and
  // forces after thousands of steps of dense shear with sliding contacts and rebuilds.
  using Kernel = SimulationOptions::PairKernel;
  Configuration start = dense_sheared(120, 12.0);
  std::vector<Kernel> kernels = {Kernel::kSplit, Kernel::kAuto};
  Configuration probe = start;
  try {
    SimulationOptions o;
    o.pair_kernel = Kernel::kAvx2;
    Simulation s(probe, ContactModel::make(test::material(2e4, 0.5, 0.4)), o);
    kernels.push_back(Kernel::kAvx2);
  } catch (const InputError& e) {
    WARN("no AVX2 here, its kernel is not compared: " << e.what());
  }
  for (const double tangential_damping : {0.0, 0.5})
    for (const double stiffness_ratio : {0.5, 0.0}) {
      Material mat = test::material(2e4, 0.5, 0.4);
      mat.tangential_damping = tangential_damping;
      mat.stiffness_ratio = stiffness_ratio;
      std::uint64_t choices = 0;  // how often auto measured the kernels in its run
      auto run = [&](Kernel k) {
        SimulationOptions o;
        o.pair_kernel = k;
        o.skin = 0.1;
        Simulation s(start, ContactModel::make(mat), o);
        s.set_wall_speed(0.5 * start.cell.flow_height());
        s.run(3000);
        s.record_contacts(true);
        s.run(1);
        std::size_t sliding = 0;
        for (const ContactRecord& c : s.contacts())
          sliding += std::abs(std::abs(c.ft) - 0.4 * c.fn) <= 1e-12 * c.fn;
        CHECK(sliding > 0);  // the Coulomb cap is exercised
        s.record_contacts(false);
        s.run(200);
        choices = s.kernel_choices();
        return format_configuration(s.configuration());
      };
      const std::string scalar = run(Kernel::kScalar);
      CHECK(choices == 0);  // a fixed kernel is never measured
      for (const Kernel k : kernels) {
        INFO("kernel " << static_cast<int>(k) << ", eta_t " << tangential_damping << ", kt/kn "
                       << stiffness_ratio);
        CHECK(run(k) == scalar);
        // auto with AVX2 measured both kernels on copies of the step, more than once (and
        // maybe switched between them): still the scalar loop's bits.
        if (k == Kernel::kAuto) CHECK(choices >= (avx2_available() ? 2u : 0u));
      }
    }
}

TEST_CASE("runs are deterministic and a restart continues bit-identically", "[engine][restart]") {
  Configuration start = dense_sheared(100, 10.0);
  Material mat = test::material(2e4, 0.5, 0.4);
  auto make = [&](const Configuration& c) {
    Simulation s(c, ContactModel::make(mat));
    s.set_wall_speed(0.5 * c.cell.flow_height());
    return s;
  };
  Simulation straight = make(start);
  straight.run(3000);
  Simulation again = make(start);
  again.run(3000);
  CHECK(format_configuration(again.configuration()) ==
        format_configuration(straight.configuration()));

  Simulation first = make(start);
  first.run(1300);
  const std::string saved = format_configuration(first.configuration());
  Simulation resumed = make(parse_configuration(saved, "checkpoint"));
  resumed.run(1700);
  CHECK(resumed.rebuilds() > 0);
  CHECK(format_configuration(resumed.configuration()) ==
        format_configuration(straight.configuration()));
}

TEST_CASE("without pressure control the walls keep the volume constant", "[engine]") {
  // A configuration saved during a compression carries the top wall's y velocity; a run
  // without pressure control must not move the wall with it.
  Configuration c = sheared_cell(100, 10.0, 3);
  c.walls.top_vy = -5.0;
  Simulation sim(c, ContactModel::make(test::material(1e5, 0.5, 0.4)));
  sim.set_wall_speed(1.0);
  const double top = sim.cell().wall_top;
  sim.run(500);
  CHECK(sim.cell().wall_top == top);
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    if (sim.particles().body[i] == Body::kTopWall) CHECK(sim.particles().vy[i] == 0.0);
  // ... and with it, the stored velocity is where the compression resumes from.
  Simulation resumed(c, ContactModel::make(test::material(1e5, 0.5, 0.4)));
  resumed.set_pressure_control(true, 10.0);
  resumed.step();
  CHECK(resumed.cell().wall_top < top);
}

TEST_CASE("gap control moves the top wall to its target and holds it there", "[engine]") {
  Configuration c = sheared_cell(100, 10.0, 3);
  Simulation sim(c, ContactModel::make(test::material(1e5, 0.5, 0.4)));
  sim.set_wall_speed(1.0);
  const double top = sim.cell().wall_top, target = top - 0.3, speed = 0.05;
  sim.set_gap_control(true, target, speed);
  // Moving at the set speed: after n steps the wall has come n dt speed closer.
  sim.run(100);
  CHECK(sim.cell().wall_top == Approx(top - 100 * sim.dt() * speed).epsilon(1e-12));
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    if (sim.particles().body[i] == Body::kTopWall) CHECK(sim.particles().vy[i] == -speed);
  // Landing on the target exactly, then holding it.
  sim.run(static_cast<std::uint64_t>(0.3 / (speed * sim.dt())) + 10);
  CHECK(sim.cell().wall_top == Approx(target).margin(1e-12));
  sim.set_gap_control(false);
  const double held = sim.cell().wall_top;
  sim.run(50);
  CHECK(sim.cell().wall_top == held);
}

TEST_CASE("a preparation with a target phi_G ends at it", "[engine][protocol]") {
  Simulation sim(sheared_cell(150, 15.0, 4), ContactModel::make(test::material(1e6, 0.5, 0.4)));
  PrepareSpec spec;
  spec.pressure = 100.0;
  spec.strain = 8.0;
  spec.target_phi = 0.76;
  spec.gap_speed = 0.05;
  const nlohmann::json out = run_prepare(sim, spec);
  REQUIRE(out.contains("gap"));
  CHECK(std::abs(out["gap"]["phi_G"].get<double>() - 0.76) <= spec.phi_tolerance);
  CHECK(out["gap"]["samples_per_aim"] == kGapSamples);
  CHECK(out["H"].get<double>() == sim.cell().flow_height());
  // The area fraction between the wall faces measured afresh, as the steady run does: single
  // samples scatter by more than the tolerance (3.2e-4 here: disk caps crossing the faces),
  // which is why an aim takes the mean of kGapSamples; and that scatter is slow, so the mean
  // over 2 more strain at the same gap lies within a few tolerances of the target (4e-4
  // from the aim's mean here), not within one.
  sim.set_wall_speed(0.5 * sim.cell().flow_height());
  const auto every = static_cast<std::uint64_t>(2.0 / 64.0 / sim.model().dt);
  double sum = 0.0, square = 0.0;
  for (int k = 0; k < 64; ++k) {
    sim.run(every - 1);
    sim.record_contacts(true);
    sim.step();
    sim.record_contacts(false);
    const double phi = measure_strips(sim, {sim.cell().wall_bottom, sim.cell().wall_top}).phi[0];
    sum += phi;
    square += phi * phi;
  }
  const double mean = sum / 64.0, spread = std::sqrt(square / 64.0 - mean * mean);
  CHECK(std::abs(mean - 0.76) <= 4.0 * spec.phi_tolerance);
  CHECK(spread > spec.phi_tolerance);
  // Without a target there is no gap phase.
  Simulation plain(sheared_cell(150, 15.0, 4), ContactModel::make(test::material(1e6, 0.5, 0.4)));
  spec.target_phi = 0.0;
  CHECK_FALSE(run_prepare(plain, spec).contains("gap"));
}

TEST_CASE("guards stop a run with the cause and the step", "[engine][guards]") {
  Configuration c = test::empty_box(20.0, 20.0);
  c.particles.add(0, Body::kFlowing, 5.0, 10.0, 0.5, c.density);
  c.particles.add(1, Body::kFlowing, 6.2, 10.0, 0.5, c.density);
  // A time step too large for the stiffness is bad input.
  Material m = test::material(1e4, 0.5, 0.4);
  m.dt_fraction = 0.19;
  Configuration light = c;
  light.particles.mass[0] = light.particles.mass[1] = 0.1;  // light grains collide faster
  light.particles.inertia[0] = light.particles.inertia[1] = 0.1 * 0.125;
  // The error names the field as the library, the manifest and the command line spell it
  // (material_rules), whichever front end the value came from.
  CHECK_THROWS_WITH(Simulation(light, ContactModel::make(m)),
                    Catch::Contains("dt_fraction (manifest /material/dt_fraction, option "
                                    "--dt-fraction): the time step"));
  m.dt_fraction = 0.3;
  CHECK_THROWS_WITH(Simulation(c, ContactModel::make(m)),
                    Catch::Contains("dt_fraction (manifest /material/dt_fraction, option "
                                    "--dt-fraction): 0.3 is out of range; allowed: 0 < dt/t_c "
                                    "<= 0.2"));
  Material bad = test::material(1e4, 0.5, 0.4);
  bad.stiffness_ratio = -1.0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("stiffness_ratio (manifest /material/kt_ratio, "
                                                    "option --kt-ratio)"));
  // An overlap beyond the guard: a head-on collision far too fast for a soft spring.
  Configuration fast = c;
  fast.particles.vx[0] = 50.0;
  Simulation soft(fast, ContactModel::make(test::material(100.0, 0.5, 0.4)));
  CHECK_THROWS_WITH(soft.run(100000), Catch::Contains("overlap") && Catch::Contains("at step"));
  // A grain leaving through a wall.
  Configuration walled = test::empty_wall_cell(20.0, 10.0);
  walled.particles.add(0, Body::kFlowing, 5.0, 5.0, 0.5, walled.density);
  walled.particles.vy[0] = -100.0;
  Simulation leak(walled, ContactModel::make(test::material(1e4, 0.5, 0.4)));
  CHECK_THROWS_WITH(leak.run(100000),
                    Catch::Contains("left the cell") && Catch::Contains("at step"));
  // A NaN in the state.
  Configuration broken = c;
  broken.particles.vx[1] = std::nan("");
  CHECK_THROWS_AS(Simulation(broken, ContactModel::make(test::material(1e4, 0.5, 0.4))),
                  InputError);
}

TEST_CASE("strip stresses add up to the whole-cell stress", "[engine][measure]") {
  Configuration c = elastic_gas(300, 0.45, 8);
  Simulation sim(c, ContactModel::make(test::material(1e4, 0.5, 0.4)));
  sim.run(100);
  sim.record_contacts(true);
  sim.step();
  // Strips cover the box; disks and contacts across the periodic y boundary wrap around.
  const StressTensor whole = global_stress(sim);
  const StripFields f = measure_strips(sim, flow_bins(sim.cell(), 1));
  const StripFields bins = measure_strips(sim, flow_bins(sim.cell(), 13));
  double phi = 0.0, syy = 0.0;
  for (std::size_t k = 0; k < bins.size(); ++k) {
    phi += bins.phi[k] / 13.0;
    syy += bins.contact_yy[k] / 13.0;
  }
  CHECK(phi == Approx(global_packing_fraction(sim.configuration())).epsilon(1e-12));
  CHECK(syy == Approx(f.contact_yy[0]).epsilon(1e-12));
  // The whole-box virial from the contacts alone (global_stress minus its kinetic part).
  double virial_yy = 0.0, virial_xy = 0.0;
  for (const ContactRecord& k : sim.contacts()) {
    virial_yy += k.fy * k.ly;
    virial_xy += k.fx * k.ly;
  }
  virial_yy /= sim.cell().flow_area();
  virial_xy /= sim.cell().flow_area();
  CHECK(f.contact_yy[0] == Approx(virial_yy).epsilon(1e-12));
  CHECK(f.contact_xy[0] == Approx(virial_xy).margin(1e-12 * std::abs(virial_yy)));
  CHECK(whole.yy > virial_yy);  // plus the kinetic part
}

TEST_CASE("bulk walls: cut from a sheared packing, denser than the deposit, and they hold",
          "[engine][protocol][walls]") {
  WallCellSpec cell;
  cell.flowing = 150;
  cell.length = 12.0;
  cell.seed = 5;
  const Material m = test::material(1e6, 0.5, 0.4);
  PrepareSpec prep;
  prep.pressure = 100.0;
  prep.strain = 20.0;  // the compression from phi = 0.45 takes about 10 (H 40 -> 23 d)
  nlohmann::json summary;
  const Configuration start = bulk_wall_start(cell, m, prep, SimulationOptions{}, summary);
  const Particles& p = start.particles;
  REQUIRE(p.count(Body::kFlowing) == 150);
  CHECK(summary["bulk_walls"]["N"].get<std::size_t>() > 150 + 100);
  // The paper's definition, literally: every wall disk's centre within W of its face.
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] == Body::kBottomWall) CHECK((p.y[i] >= 0.0 && p.y[i] <= start.cell.wall_bottom));
    if (p.body[i] == Body::kTopWall)
      CHECK((p.y[i] >= start.cell.wall_top && p.y[i] <= start.cell.wall_top + 1.5));
    if (p.body[i] == Body::kFlowing)
      CHECK((p.y[i] >= start.cell.wall_bottom && p.y[i] <= start.cell.wall_top));
  }
  // The inner d of a wall cut from the sheared bulk is as dense as that bulk (its phi_G,
  // within the fluctuation of a 12 d strip), denser than the deposit's (reference: the
  // deposit wall of make_wall_cell, same disks and seed).
  auto inner_phi = [](const Configuration& c) {
    double area = 0.0;
    for (std::size_t i = 0; i < c.particles.size(); ++i)
      area += disk_strip_area(c.particles.y[i], c.particles.radius[i], c.cell.wall_bottom - 1.0,
                              c.cell.wall_bottom);
    return area / c.cell.length;
  };
  const double bulk_phi = summary["bulk_walls"]["phi_G"].get<double>();
  CHECK(bulk_phi > 0.75);
  CHECK(inner_phi(start) == Approx(bulk_phi).margin(0.04));
  CHECK(inner_phi(start) > inner_phi(make_wall_cell(cell)));
  // The cut cell prepares and shears without a disk crossing a wall.
  Simulation sim(start, ContactModel::make(m));
  const nlohmann::json out = run_prepare(sim, prep);
  CHECK(out["phi_G"].get<double>() > 0.7);
  CHECK(stored_material(start, Material{}).stiffness == m.stiffness);
  CHECK_THROWS_WITH(
      parse_wall_model("rough", "cell.walls"),
      Catch::Contains("cell.walls: unknown wall model 'rough' (allowed: deposit, bulk)"));
}

TEST_CASE("a replica's perturbation: flowing disks only, 1e-6 of the speed, two draws each",
          "[engine][protocol]") {
  Configuration c = test::empty_wall_cell(20.0, 10.0);
  c.particles.add(0, Body::kFlowing, 5.0, 5.0, 0.5, c.density);
  c.particles.add(1, Body::kBottomWall, 6.0, 0.5, 0.5, c.density);
  c.particles.add(2, Body::kFlowing, 8.0, 5.0, 0.5, c.density);
  const Configuration before = c;
  Rng after = perturb_velocities(c, 42, 3.0);
  // The same stream drawn by hand: x then y of disk 0, then of disk 2; the wall disk none.
  Rng rng(42);
  for (std::size_t i : {0u, 2u}) {
    CHECK(c.particles.vx[i] == before.particles.vx[i] + 3e-6 * (2.0 * uniform01(rng) - 1.0));
    CHECK(c.particles.vy[i] == before.particles.vy[i] + 3e-6 * (2.0 * uniform01(rng) - 1.0));
    CHECK(c.particles.vx[i] != before.particles.vx[i]);
  }
  CHECK(c.particles.vx[1] == before.particles.vx[1]);
  CHECK(c.particles.vy[1] == before.particles.vy[1]);
  CHECK(rng_to_string(after) == rng_to_string(rng));
}

TEST_CASE("the contact fabric against closed forms", "[engine][fabric]") {
  // Two contact directions theta_a +- phi (phi < pi/4): F = R diag(cos^2 phi, sin^2 phi) R^T,
  // so a = 2 (cos^2 phi - sin^2 phi) = 2 cos 2 phi along theta_a (fabric.hpp).
  const double theta_a = 0.3, phi = 0.2;
  FabricSum pair;
  pair.add(std::cos(theta_a + phi), std::sin(theta_a + phi));
  pair.add(-3.0 * std::cos(theta_a - phi), -3.0 * std::sin(theta_a - phi));  // any length, sign
  const Fabric f = pair.result();
  CHECK(f.contacts == 2);
  CHECK(f.tensor.trace() == Approx(1.0).epsilon(1e-14));
  CHECK(f.anisotropy() == Approx(2.0 * std::cos(2.0 * phi)).epsilon(1e-12));
  CHECK(f.direction() == Approx(theta_a).epsilon(1e-12));
  // Normals along one line: a = 2; a line near the vertical folds into (-pi/2, pi/2].
  FabricSum line;
  line.add(std::cos(2.0), std::sin(2.0));
  CHECK(line.result().anisotropy() == Approx(2.0).epsilon(1e-12));
  CHECK(line.result().direction() == Approx(2.0 - M_PI).epsilon(1e-12));
  CHECK(FabricSum().result().anisotropy() == 0.0);

  // The soft engine: a periodic triangular lattice of slightly overlapping disks has six
  // contacts per disk along 0, 60 and 120 degrees, and equally spaced directions over pi
  // give F = I / 2 exactly: isotropic.
  Configuration c;
  const int cols = 8, rows = 6;  // an even number of rows: periodic in y
  const double a = 0.99;         // spacing below d = 1: every neighbour pair overlaps
  c.cell.periodic_y = true;
  c.cell.length = cols * a;
  c.cell.box_height = rows * a * std::sqrt(3.0) / 2.0;
  c.diameters = DiameterDistribution::parse("mono", "test");
  c.density = c.diameters.density();
  std::uint32_t id = 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i)
      c.particles.add(id++, Body::kFlowing, (i + 0.5 * (j % 2)) * a,
                      (j + 0.5) * a * std::sqrt(3.0) / 2.0, 0.5, c.density);
  Simulation lattice(c, ContactModel::make(test::material(1e4, 0.5, 0.0)));
  lattice.record_contacts(true);
  lattice.step();
  const Fabric iso = contact_fabric(lattice, 0.0, c.cell.box_height);
  CHECK(iso.contacts == static_cast<std::size_t>(3 * cols * rows));
  CHECK(iso.anisotropy() == Approx(0.0).margin(1e-12));
  CHECK(iso.tensor(0, 0) == Approx(0.5).epsilon(1e-12));

  // A column of touching disks between the walls: every contact vertical (a = 2, theta_a =
  // pi/2); the band keeps only the contacts whose midpoint lies in it.
  Configuration col = test::empty_wall_cell(10.0, 6.0);
  for (std::uint32_t k = 0; k < 6; ++k)
    col.particles.add(k, Body::kFlowing, 5.0, 0.5 + 0.999 * k, 0.5, col.density);
  Simulation column(col, ContactModel::make(test::material(1e4, 0.5, 0.0)));
  CHECK_THROWS_AS(contact_fabric(column, 0.0, 6.0), std::logic_error);  // nothing recorded
  column.record_contacts(true);
  column.step();
  const Fabric vertical = contact_fabric(column, 0.0, 6.0);
  CHECK(vertical.contacts == 5);
  CHECK(vertical.anisotropy() == Approx(2.0).epsilon(1e-12));
  CHECK(vertical.direction() == Approx(M_PI / 2.0).epsilon(1e-12));
  CHECK(contact_fabric(column, 0.0, 2.0).contacts == 2);  // midpoints at ~1.0 and ~2.0-
}

TEST_CASE("the contact fabric through a reversal: strips in one pass, the shear part flips",
          "[engine][fabric]") {
  // A dense cell under steady shear; the reversal samples carry the fabric of every bin and
  // of the band.
  Simulation sim(sheared_cell(150, 15.0, 4), ContactModel::make(test::material(1e6, 0.5, 0.4)));
  PrepareSpec prep;
  prep.pressure = 100.0;
  prep.strain = 8.0;
  run_prepare(sim, prep);
  sim.set_wall_speed(0.5 * sim.cell().flow_height());
  sim.run(static_cast<std::uint64_t>(4.0 / sim.dt()));  // steady shear at gamma_w = 1
  std::vector<ReversalSample> samples;
  ReversalSpec spec;
  spec.half_period = 4.0;
  spec.cycles = 1;
  spec.times = {0.004, 3.5};
  spec.bins = 6;
  bool checked = false;
  spec.sample = [&](const ReversalSample& s) {
    samples.push_back(s);
    if (checked) return;
    // One pass over the contacts gives each strip what contact_fabric gives it alone (the
    // slow reference: one pass per strip), bit for bit.
    REQUIRE(s.bin_fabrics.size() == s.bins.size());
    for (std::size_t k = 0; k < s.bins.size(); ++k) {
      const Fabric one = contact_fabric(sim, s.bins.edges[k], s.bins.edges[k + 1]);
      CHECK(s.bin_fabrics[k].contacts == one.contacts);
      CHECK(s.bin_fabrics[k].tensor == one.tensor);
    }
    const Fabric band = contact_fabric(sim, s.band.edges[0], s.band.edges[1]);
    CHECK(s.band_fabric.tensor == band.tensor);
    CHECK(s.band_fabric.contacts > 5);
    checked = true;
  };
  run_reversals(sim, spec);
  REQUIRE(samples.size() == 4);
  // The shear component along the new drive, a_s = -4 s F_xy over the whole flowing region
  // (the bins' fabrics weighted by their contacts): in steady simple shear the normals
  // gather along the compression axis (theta_a = 135 degrees for du/dy > 0, F_xy < 0;
  // Rothenburg & Bathurst 1989), so a_s > 0 once the new direction has relaxed; just after
  // the reversal the structure is still the old one, a_s < 0.
  auto a_s = [](const ReversalSample& s) {
    double xy = 0.0, n = 0.0;
    for (const Fabric& f : s.bin_fabrics) {
      xy += f.tensor(0, 1) * static_cast<double>(f.contacts);
      n += static_cast<double>(f.contacts);
    }
    return -4.0 * s.direction * xy / n;
  };
  for (std::size_t h = 0; h < 2; ++h) {
    INFO("half period " << h);
    CHECK(samples[2 * h].direction == -samples[(2 * h + 2) % 4].direction);
    CHECK(a_s(samples[2 * h]) < -0.05);
    CHECK(a_s(samples[2 * h + 1]) > 0.05);
  }
}

TEST_CASE("one Material table: its JSON form, the configuration's properties and the model",
          "[engine][material]") {
  // Every field a value of its own (none the default), so a field a form drops or swaps
  // shows.
  Material m;
  m.stiffness = 1234.5;
  m.stiffness_ratio = 0.25;
  m.restitution = 0.3;
  m.damping = DampingConvention::kLammps;
  m.friction = 0.7;
  m.tangential_damping = 0.45;
  m.dt_fraction = 0.03;
  auto same = [](const Material& a, const Material& b) {
    CHECK(a.stiffness == b.stiffness);
    CHECK(a.stiffness_ratio == b.stiffness_ratio);
    CHECK(a.restitution == b.restitution);
    CHECK(a.damping == b.damping);
    CHECK(a.friction == b.friction);
    CHECK(a.tangential_damping == b.tangential_damping);
    CHECK(a.dt_fraction == b.dt_fraction);
  };
  const nlohmann::json j = material_to_json(m);
  CHECK(j.size() == material_fields().size());
  same(material_from_json(nlohmann::json::parse(j.dump()), "t"), m);
  // The configuration keeps the table's order (a .gfc's bytes depend on it).
  Configuration c = test::empty_wall_cell(10.0, 5.0);
  store_material(m, c);
  std::vector<std::string> keys;
  for (const auto& kv : c.properties)
    if (kv.first.rfind("material.", 0) == 0) keys.push_back(kv.first);
  CHECK(keys == std::vector<std::string>{"material.kn", "material.kt_ratio", "material.restitution",
                                         "material.damping", "material.friction",
                                         "material.tangential_damping", "material.dt_fraction"});
  same(stored_material(parse_configuration(format_configuration(c), "c"), Material{}), m);
  // A missing property keeps the fallback's value; a bad one is refused naming it.
  c.properties.erase(std::find_if(c.properties.begin(), c.properties.end(),
                                  [](const auto& kv) { return kv.first == "material.kt_ratio"; }));
  CHECK(stored_material(c, Material{}).stiffness_ratio == Material{}.stiffness_ratio);
  c.set_property("material.friction", "rough");
  CHECK_THROWS_WITH(stored_material(c, Material{}),
                    "configuration property material.friction: 'rough' is not a number");
  // The model document: k_t itself, not its ratio, beside the derived constants.
  const nlohmann::json model = model_json(ContactModel::make(m));
  CHECK(model["kt"].get<double>() == 1234.5 * 0.25);
  CHECK_FALSE(model.contains("kt_ratio"));
  CHECK(model["damping"] == "lammps");
  CHECK(model.contains("zeta"));
  CHECK(model.contains("dt"));
}
