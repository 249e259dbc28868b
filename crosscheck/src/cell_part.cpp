// Parts 2 and 3 of the stiff-limit cross-check (the sheared cell): the common start, the
// single hard reference and its t_c / 10 check, the ladder of soft rungs each with its own
// hard reference, and the part dispatch.
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include "granflow/eddm/growth.hpp"
#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/sheared_cell.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "internal.hpp"

namespace granflow::crosscheck {

using eddm::CollisionTotals;
using eddm::HardShearSpec;
using eddm::Options;

namespace {

/// One rung: the soft engine at S from the common start, k_n = S P with P the wall pressure
/// of the single reference \a hard; compared with \a own (the eddm run at the rung's own
/// t_c, hard_rung) when that did not collapse, else with \a hard.
Rung soft_rung(const ShearedCrosscheckSpec& spec, const Configuration& start, double friction,
               double S, const eddm::HardShearResult& hard, const HardRung* own) {
  const double P = hard.steady.walls.P.mean;
  const Material m = soft_material(spec, friction, S * P);
  SimulationOptions options;
  options.max_overlap = 0.5;  // S = 1e2 overlaps by ~1 % on average, far more in fast impacts
  SoftSimulation sim(start, ContactModel::make(m), options);
  const SoftShearResult soft = soft_shear(sim, spec, hard.bins);
  Rung r;
  r.S = S;
  r.kn = m.stiffness;
  r.dt = sim.dt();
  r.collision_time = sim.model().collision_time;
  r.steps = soft.steps;
  r.steady = soft.steady;
  r.contact_duration = soft.contact_duration;
  r.overlap_mean = soft.overlap_mean;
  r.overlap_max = soft.overlap_max;
  const bool matched = own != nullptr && !own->collapsed();
  const eddm::HardShearResult& ref = matched ? *own->result : hard;
  r.reference = own == nullptr ? "single" : matched ? "own_tc" : "single (own collapsed)";
  const Comparison mine = compare(soft.steady, ref.steady),
                   single = compare(soft.steady, hard.steady);
  r.errors = mine.errors;
  r.errors_sem = mine.errors_sem;
  r.profile_deviation = profile_deviation(soft.steady, ref.steady, ref.wall_speed);
  const double free_time = ref.mean_free_time.mean;
  r.indicators = {soft.steady.global.Z.value().mean, soft.contact_duration / free_time,
                  sim.model().collision_time / free_time};
  // A rung whose own reference collapsed has no hard limit to agree with.
  const bool comparable = own == nullptr || matched;
  r.agrees = comparable && mine.agrees;
  r.agrees_2sem = comparable && mine.agrees_2sem;
  r.single = SingleComparison{single.errors, single.errors_sem, single.agrees};
  if (own != nullptr) r.hard_rung = *own;
  return r;
}

/// The rung's own hard reference: eddm from the common start with t_c = \a tc (the rung's
/// soft collision time), run for spec.discard strain (the soft engine's, as the start was
/// equilibrated at another t_c), then measured like the single reference. A collision rate
/// beyond \a max_rate (20 times the single reference's) counts as collapse.
HardRung hard_rung(const ShearedCrosscheckSpec& spec, const Configuration& start, double friction,
                   double S, double tc, const Options& options, const HardShearSpec& hs,
                   double max_rate) {
  HardRung rung;
  rung.tc = tc;
  rung.tc_stiffness = S;
  rung.discard = spec.discard;
  Options guarded = options;
  guarded.max_collision_rate =
      options.max_collision_rate > 0.0 ? std::min(max_rate, options.max_collision_rate) : max_rate;
  try {
    HardSimulation sim(start, hard_model(spec, friction, tc), guarded);
    const double rate =
        std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / sim.cell().flow_height();
    if (spec.discard > 0.0) sim.advance_to(sim.time() + spec.discard / rate);
    rung.result = eddm::hard_shear(sim, hs);
  } catch (const RunError& e) {
    rung.message = e.what();
  }
  return rung;
}

/// The strain-averaged wall pressure of eddm over the next \a strain.
double hard_pressure(HardSimulation& sim, double strain) {
  const double rate =
      std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / sim.cell().flow_height();
  const CollisionTotals a = sim.totals();
  sim.advance_to(sim.time() + strain / rate);
  return eddm::interval_averages(sim, a, sim.totals()).walls.pressure;
}

CaseStart start_of(const Configuration& at, double H, const ShearedCrosscheckSpec& spec) {
  return {global_packing_fraction(at), H, spec.count, spec.length, min_surface_gap(at)};
}

CrosscheckCase run_case(const ShearedCrosscheckSpec& spec, double phi, double friction,
                        const std::function<void(double)>& progress) {
  WallCellSpec cell;
  cell.flowing = spec.count;
  cell.length = spec.length;
  cell.wall_thickness = spec.wall_thickness;
  cell.diameters = spec.diameters;
  cell.seed = spec.seed;
  Configuration grown = eddm::grow_wall_cell(cell, phi);
  const double H = grown.cell.flow_height();
  const double S_tc = spec.tc_stiffness > 0.0
                          ? spec.tc_stiffness
                          : *std::max_element(spec.stiffness.begin(), spec.stiffness.end());
  Options options;
  options.max_collision_rate = spec.max_collision_rate;
  // Equilibration: the first half with the TC duration of a low pressure estimate (P = 1,
  // a longer t_c: safer against collapse) but at most 1e-3 (a t_c comparable to the mean
  // free time makes most collisions elastic and the sheared cell heats up without bound),
  // the second half with the t_c of its measured P.
  double tc = std::min(soft_collision_time(spec, S_tc, 1.0), 1e-3);
  CrosscheckCase c;
  c.phi_target = phi;
  c.friction = friction;
  c.tc_stiffness = S_tc;
  c.match_tc_per_rung = spec.match_tc_per_rung;
  // A hard reference that collapses (the guard's RunError) leaves the case without a ladder:
  // there is no hard limit to compare with.
  auto collapsed = [&](const RunError& e, const Configuration& at) {
    c.start = start_of(at, H, spec);
    c.tc = tc;
    c.hard.message = e.what();
    if (progress) progress(1.0);
    return c;
  };
  Configuration start;
  try {
    HardSimulation eq(grown, hard_model(spec, friction, tc), options);
    eq.set_wall_speed(0.5 * H);
    const double p_first = hard_pressure(eq, 0.5 * spec.equilibrate);
    tc = soft_collision_time(spec, S_tc, std::max(p_first, 1e-6));
    eq.set_model(hard_model(spec, friction, tc));
    hard_pressure(eq, 0.5 * spec.equilibrate);
    eq.synchronize();
    start = eq.configuration();
  } catch (const RunError& e) {
    return collapsed(e, grown);
  }
  if (progress) progress(0.1);

  HardShearSpec hs;
  hs.strain = spec.strain;
  hs.sample_every = spec.sample_every;
  hs.blocks = spec.blocks;
  c.start = start_of(start, H, spec);
  c.tc = tc;
  try {
    HardSimulation hard_sim(start, hard_model(spec, friction, tc), options);
    c.hard.result = eddm::hard_shear(hard_sim, hs);
  } catch (const RunError& e) {
    return collapsed(e, start);
  }
  const eddm::HardShearResult& hard = *c.hard.result;
  // How much the hard reference depends on the TC duration: the same start with t_c / 10
  // over a tenth of the strain (at least 2). Where the collision rate and P still grow as t_c
  // shrinks, the disks cluster towards inelastic collapse and the hard limit is not binary.
  {
    Options guarded = options;
    const double rate_now = hard.collision_rate.mean;
    guarded.max_collision_rate = 20.0 * rate_now;  // a collapse shows as an exploding rate
    if (spec.max_collision_rate > 0.0)
      guarded.max_collision_rate = std::min(guarded.max_collision_rate, spec.max_collision_rate);
    HardShearSpec short_run = hs;
    short_run.strain = std::min(spec.strain, std::max(0.1 * spec.strain, 2.0));
    TcCheck check;
    check.tc = tc / 10.0;
    check.strain = short_run.strain;
    try {
      HardSimulation sim(start, hard_model(spec, friction, tc / 10.0), guarded);
      const eddm::HardShearResult h = eddm::hard_shear(sim, short_run);
      check.walls = h.steady.walls;
      check.global = h.steady.global;
      check.collision_rate = h.collision_rate;
      check.tc_fraction = h.tc_fraction;
    } catch (const RunError& e) {
      check.collapsed = true;
      check.message = e.what();
    }
    c.hard_tc_check = check;
  }
  if (progress) progress(0.3);
  std::size_t done = 0;
  const double p_single = hard.steady.walls.P.mean;
  const double max_rate = 20.0 * hard.collision_rate.mean;
  for (double S : spec.stiffness) {
    HardRung own;
    if (spec.match_tc_per_rung)
      own = hard_rung(spec, start, friction, S, soft_collision_time(spec, S, p_single), options, hs,
                      max_rate);
    c.ladder.push_back(
        soft_rung(spec, start, friction, S, hard, spec.match_tc_per_rung ? &own : nullptr));
    if (progress)
      progress(0.3 +
               0.7 * static_cast<double>(++done) / static_cast<double>(spec.stiffness.size()));
  }
  return c;
}

CellPart run_cell_part(int part, const ShearedCrosscheckSpec& spec) {
  std::vector<double> phis = spec.packing_fractions;
  if (phis.empty()) phis = part == 2 ? std::vector<double>{0.72} : std::vector<double>{0.78, 0.79};
  validate(spec, phis);
  CellPart out;
  out.part = part;
  out.title =
      part == 2 ? "The sheared cell where collisions are binary" : "Towards the paper's densities";
  std::vector<double> ladder = spec.stiffness;
  std::sort(ladder.begin(), ladder.end());
  CellPartSpec& s = out.spec;
  s.N = spec.count;
  s.L = spec.length;
  s.W = spec.wall_thickness;
  s.diameters = spec.diameters.to_string();
  s.phi_G = phis;
  s.restitution = spec.restitution;
  s.frictions = spec.frictions;
  s.kt_ratio = spec.kt_ratio;
  s.tangential_restitution = beta0_of(spec);
  s.stiffness = ladder;
  s.match_tc_per_rung = spec.match_tc_per_rung;
  s.tc_friction = spec.tc_friction;
  s.equilibrate = spec.equilibrate;
  s.strain = spec.strain;
  s.discard = spec.discard;
  s.sample_every = spec.sample_every;
  s.blocks = spec.blocks;
  s.seed = spec.seed;
  ShearedCrosscheckSpec sorted = spec;
  sorted.stiffness = ladder;
  const double total = static_cast<double>(phis.size() * spec.frictions.size());
  double done = 0.0;
  for (double phi : phis)
    for (double mu : spec.frictions) {
      auto progress = [&](double f) {
        if (spec.progress) spec.progress((done + f) / total);
      };
      out.cases.push_back(run_case(sorted, phi, mu, progress));
      done += 1.0;
    }
  return out;
}

}  // namespace

nlohmann::json run_crosscheck_part(int part, const CrosscheckSpec& gas,
                                   const ShearedCrosscheckSpec& cell) {
  if (part == 1) {
    nlohmann::json out;
    out["part"] = 1;
    out["title"] = "Elastic frictionless gas";
    out["gas"] = run_crosscheck(gas);
    return out;
  }
  if (part == 2 || part == 3) return to_json(run_cell_part(part, cell));
  throw InputError("part (manifest /crosscheck/parts/*, option --part): " + std::to_string(part) +
                   " is not a part; allowed: 1, 2, 3");
}

}  // namespace granflow::crosscheck
