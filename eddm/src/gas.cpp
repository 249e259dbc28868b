#include "granflow/eddm/gas.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "granflow/eddm/eos.hpp"
#include "granflow/eddm/growth.hpp"
#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/statistics.hpp"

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

/// The cooling trace: collisions and time since the measured run began, and T, one CSV row
/// per call; written atomically on commit().
class Trace {
 public:
  Trace(const std::string& path, const Simulation& sim)
      : sim_(sim), c0_(sim.collisions()), t0_(sim.time()) {
    if (path.empty()) return;
    file_ = std::make_unique<AtomicFileWriter>(path);
    file_->append("collisions,time,T\n");
    row();
  }
  bool on() const { return file_ != nullptr; }
  void row() {
    std::string line = std::to_string(sim_.collisions() - c0_) + ",";
    append_exact(line, sim_.time() - t0_);
    line += ',';
    append_exact(line, temperature(sim_));
    line += '\n';
    file_->append(line);
  }
  void commit() {
    if (file_) file_->commit();
  }

 private:
  const Simulation& sim_;
  std::uint64_t c0_;
  double t0_;
  std::unique_ptr<AtomicFileWriter> file_;
};

/// The series of the measured run, one value per sample interval.
struct Series {
  std::vector<double> z, rate, tc_share;
  double seconds = 0.0;  // wall clock inside the event loop
};

/// Runs spec.samples intervals of equal collision count; a trace row every trace_every.
Series measure(Simulation& sim, const HardGasSpec& spec, std::uint64_t total, Trace& trace) {
  const std::uint64_t n = spec.count, per_sample = std::max<std::uint64_t>(1, total / spec.samples);
  const std::uint64_t trace_every =
      spec.trace_every ? spec.trace_every : std::max<std::uint64_t>(1, n / 10);
  Series s;
  for (std::size_t k = 0; k < spec.samples; ++k) {
    const CollisionTotals a = sim.totals();
    for (std::uint64_t done = 0; done < per_sample;) {
      const std::uint64_t step = trace.on() ? std::min(trace_every, per_sample - done) : per_sample;
      const auto clock0 = std::chrono::steady_clock::now();
      sim.run_collisions(step);
      s.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
      done += step;
      if (trace.on()) trace.row();
    }
    const IntervalAverages avg = interval_averages(sim, a, sim.totals());
    s.z.push_back(avg.compressibility(sim.cell().flow_area(), sim.flowing_count()));
    s.rate.push_back(avg.collision_rate);
    s.tc_share.push_back(avg.tc_elastic_fraction);
    if (spec.progress)
      spec.progress(static_cast<double>(k + 1) / static_cast<double>(spec.samples));
  }
  return s;
}

/// The mixture law with the moments of the diameters actually drawn (N of them).
nlohmann::json equation_of_state(const Simulation& sim, double phi) {
  const double n = static_cast<double>(sim.flowing_count());
  double m1 = 0.0, m2 = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    m1 += 2.0 * sim.radius(i) / n;
    m2 += 4.0 * sim.radius(i) * sim.radius(i) / n;
  }
  return {{"Z_eos", mixture_z(phi, m1, m2)}, {"diameter_moments", {m1, m2}}};
}

}  // namespace

const std::vector<FieldRule>& hard_gas_rules() {
  // (below 0.9: the lattice cannot hold more than pi / sqrt(12) = 0.9069)
  static const double kDensest = std::nextafter(0.9, 0.0);
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"count", "", "--n", 2, 1e7, false, "2 <= N <= 1e7"},
    {"packing_fraction", "", "--phi", 0, kDensest, true, "0 < phi < 0.9"},
    {"temperature", "", "--temperature", 0, 1e300, true, "T > 0, finite"},
    {"equilibrate", "", "--equilibrate", 0, 1e300, false, "c0 >= 0, finite"},
    {"collisions", "", "--collisions or --collisions-per-particle", 0, 1e15, false, "samples <= C <= 1e15 (0: 100 per disk)"},
    {"samples", "", "--samples", 2, 1e8, false, "2 <= samples <= 1e8"},
    {"blocks", "", "--blocks", 2, 1e6, false, "2 <= blocks <= samples"},
  };
  // clang-format on
  return rules;
}

void HardGasSpec::validate() const {
  const auto& rules = hard_gas_rules();
  auto rule = [&](const char* field) -> const FieldRule& { return rule_of(rules, field); };
  rule("count").check(static_cast<double>(count));
  rule("packing_fraction").check(packing_fraction);
  rule("temperature").check(temperature);
  rule("equilibrate").check(equilibrate);
  rule("collisions").check(static_cast<double>(collisions));
  rule("samples").check(static_cast<double>(samples));
  rule("blocks").check(static_cast<double>(blocks));
  const std::uint64_t measured = collisions ? collisions : 100 * static_cast<std::uint64_t>(count);
  if (measured < samples)
    rule("collisions")
        .refuse(std::to_string(measured) + " collisions cannot fill " + std::to_string(samples) +
                " samples");
  if (blocks > samples)
    rule("blocks").refuse(std::to_string(samples) + " samples cannot fill " +
                          std::to_string(blocks) + " blocks");
  model.validate();
}

Configuration make_hard_gas(const HardGasSpec& spec) {
  spec.validate();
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
  spec.validate();
  const std::uint64_t n = spec.count;
  Simulation sim(make_hard_gas(spec), CollisionModel{});
  sim.run_collisions(
      static_cast<std::uint64_t>(std::llround(spec.equilibrate * static_cast<double>(n))));
  sim.set_model(spec.model);
  const double e0 = sim.kinetic_energy(), t0 = temperature(sim), time0 = sim.time();
  const std::uint64_t c0 = sim.collisions(), events0 = sim.events();
  Trace trace(spec.trace, sim);
  const Series s = measure(sim, spec, spec.collisions ? spec.collisions : 100 * n, trace);
  trace.commit();
  const std::uint64_t measured = sim.collisions() - c0;
  nlohmann::json out = equation_of_state(sim, spec.packing_fraction);
  out["N"] = n;
  out["phi"] = spec.packing_fraction;
  out["L"] = sim.cell().length;
  out["diameters"] = spec.diameters.to_string();
  out["restitution"] = spec.model.restitution;
  out["seed"] = spec.seed;
  out["Z"] = to_json(block_average(s.z, spec.blocks));
  out["collisions"] = measured;
  out["collisions_per_s"] = s.seconds > 0.0 ? static_cast<double>(measured) / s.seconds : 0.0;
  out["events_per_collision"] = static_cast<double>(sim.events() - events0) /
                                static_cast<double>(std::max<std::uint64_t>(measured, 1));
  out["collision_rate"] = to_json(block_average(s.rate, spec.blocks));
  out["time"] = sim.time() - time0;
  out["T_initial"] = t0;
  out["T_final"] = temperature(sim);
  out["energy_drift"] = (sim.kinetic_energy() - e0) / e0;
  out["momentum"] = std::hypot(sim.momentum_x(), sim.momentum_y());
  out["max_overlap"] = sim.max_overlap();
  out["tc_elastic_fraction"] = to_json(block_average(s.tc_share, spec.blocks));
  return out;
}

}  // namespace granflow::eddm
