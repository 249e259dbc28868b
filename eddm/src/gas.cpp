#include "granflow/eddm/gas.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "granflow/eddm/eos.hpp"
#include "granflow/eddm/growth.hpp"
#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/engine/statistics.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"

namespace granflow::eddm {
namespace {

/// Uniform random velocities from the configuration's random stream, zero momentum, scaled
/// to temperature T (translation: sum m |v|^2 / 2 = N T).
void thermalize(Configuration& c, double temperature) {
  Rng rng = c.rng_state.empty() ? Rng(1) : rng_from_string(c.rng_state);
  Particles& p = c.particles;
  double px = 0.0, py = 0.0, m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 2.0 * uniform01(rng) - 1.0;
    p.vy[i] = 2.0 * uniform01(rng) - 1.0;
    px += p.mass[i] * p.vx[i];
    py += p.mass[i] * p.vy[i];
    m += p.mass[i];
  }
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] -= px / m;
    p.vy[i] -= py / m;
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
  }
  const double f = std::sqrt(temperature * static_cast<double>(p.size()) / e);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] *= f;
    p.vy[i] *= f;
  }
  c.rng_state = rng_to_string(rng);
}

nlohmann::json to_json(const MeanSem& m) { return {{"mean", m.mean}, {"sem", m.sem}}; }

}  // namespace

Configuration make_hard_gas(const HardGasSpec& spec) {
  if (spec.count < 2) throw InputError("--n: need at least 2 disks");
  BoxSpec box;
  box.count = spec.count;
  box.packing_fraction = spec.packing_fraction;
  box.diameters = spec.diameters;
  box.seed = spec.seed;
  Configuration c;
  bool grow = false;
  try {
    c = make_periodic_box(box);
  } catch (const InputError&) {
    if (spec.packing_fraction <= 0.45) throw;
    grow = true;  // the lattice cannot reach phi with these diameters
  }
  if (grow) {
    box.packing_fraction = 0.45;
    c = make_periodic_box(box);
    thermalize(c, spec.temperature);
    GrowthSpec g;
    g.packing_fraction = spec.packing_fraction;
    g.temperature = spec.temperature;
    c = grow_packing(c, g);
  }
  thermalize(c, spec.temperature);
  c.set_property("made_by", "hard-gas");
  return c;
}

nlohmann::json run_hard_gas(const HardGasSpec& spec) {
  spec.model.validate("--");
  if (spec.samples < 2 || spec.blocks < 2 || spec.blocks > spec.samples)
    throw InputError("hard-gas: need 2 <= blocks <= samples");
  const std::uint64_t n = spec.count;
  const std::uint64_t total = spec.collisions ? spec.collisions : 100 * n;
  const std::uint64_t per_sample = std::max<std::uint64_t>(1, total / spec.samples);
  const std::uint64_t trace_every =
      spec.trace_every ? spec.trace_every : std::max<std::uint64_t>(1, n / 10);
  Simulation sim(make_hard_gas(spec), CollisionModel{});
  sim.run_collisions(static_cast<std::uint64_t>(std::llround(spec.equilibrate * n)));
  sim.set_model(spec.model);

  std::unique_ptr<AtomicFileWriter> trace;
  if (!spec.trace.empty()) {
    trace = std::make_unique<AtomicFileWriter>(spec.trace);
    trace->append("collisions,time,T\n");
  }
  const double e0 = sim.kinetic_energy(), t0 = temperature(sim), time0 = sim.time();
  auto trace_row = [&](std::uint64_t done) {
    char line[96];
    std::snprintf(line, sizeof line, "%llu,%.17g,%.17g\n", static_cast<unsigned long long>(done),
                  sim.time() - time0, temperature(sim));
    trace->append(line);
  };
  const std::uint64_t c_start = sim.collisions(), events0 = sim.events();
  std::vector<double> z, rate, tc_share;
  double seconds = 0.0;
  if (trace) trace_row(0);
  for (std::size_t s = 0; s < spec.samples; ++s) {
    const CollisionTotals a = sim.totals();
    for (std::uint64_t done = 0; done < per_sample;) {
      const std::uint64_t step = trace ? std::min(trace_every, per_sample - done) : per_sample;
      const auto clock0 = std::chrono::steady_clock::now();
      sim.run_collisions(step);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
      done += step;
      if (trace) trace_row(sim.collisions() - c_start);
    }
    const IntervalAverages avg = interval_averages(sim, a, sim.totals());
    z.push_back(avg.compressibility(sim.cell().flow_area(), sim.flowing_count()));
    rate.push_back(avg.collision_rate);
    tc_share.push_back(avg.tc_elastic_fraction);
    if (spec.progress) spec.progress(static_cast<double>(s + 1) / spec.samples);
  }
  if (trace) trace->commit();
  const std::uint64_t measured = sim.collisions() - c_start;
  const double phi = spec.packing_fraction;
  nlohmann::json out;
  out["N"] = n;
  out["phi"] = phi;
  out["L"] = sim.cell().length;
  out["diameters"] = spec.diameters.to_string();
  out["restitution"] = spec.model.restitution;
  out["seed"] = spec.seed;
  out["Z"] = to_json(block_average(z, spec.blocks));
  // The mixture law with the moments of the diameters actually drawn (N of them).
  double m1 = 0.0, m2 = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    m1 += 2.0 * sim.radius(i) / static_cast<double>(n);
    m2 += 4.0 * sim.radius(i) * sim.radius(i) / static_cast<double>(n);
  }
  out["Z_eos"] = mixture_z(phi, m1, m2);
  out["diameter_moments"] = {m1, m2};
  out["collisions"] = measured;
  out["collisions_per_s"] = seconds > 0.0 ? static_cast<double>(measured) / seconds : 0.0;
  out["events_per_collision"] = static_cast<double>(sim.events() - events0) /
                                static_cast<double>(std::max<std::uint64_t>(measured, 1));
  out["collision_rate"] = to_json(block_average(rate, spec.blocks));
  out["time"] = sim.time() - time0;
  out["T_initial"] = t0;
  out["T_final"] = temperature(sim);
  out["energy_drift"] = (sim.kinetic_energy() - e0) / e0;
  out["momentum"] = std::hypot(sim.momentum_x(), sim.momentum_y());
  out["max_overlap"] = sim.max_overlap();
  out["tc_elastic_fraction"] = to_json(block_average(tc_share, spec.blocks));
  return out;
}

}  // namespace granflow::eddm
