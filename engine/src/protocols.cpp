#include "granflow/engine/protocols.hpp"

#include <gsl/gsl_fit.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "granflow/engine/measure.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"
#include "granflow/geometry/json_reader.hpp"
#include "granflow/geometry/snapshot_io.hpp"
#include "granflow/geometry/statistics.hpp"
#include "granflow/geometry/steady_sampler.hpp"

namespace granflow {
namespace {

/// Strain rate imposed by the walls, |U_top - U_bottom| / H, in gamma_w.
double wall_shear_rate(const Simulation& sim) {
  return std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / sim.cell().flow_height();
}

}  // namespace

const std::vector<FieldRule>& shear_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"strain", "/protocol/steady_strain or /protocol/steady_only_strain", "--strain", 0, 1e6, true, "0 < strain <= 1e6"},
    {"discard", "", "--discard", 0, 1e6, false, "0 <= discard < strain"},
    // Below one step's strain (0 included): a sample every step.
    {"sample_every", "", "--sample-every", 0, 1e6, false, "0 <= strain between samples <= 1e6, at least two samples after the discard"},
    {"bins", "/sampling/bins", "--bins", 0, 10000, false, "0 (about one per d) <= bins <= 10000"},
    {"blocks", "", "--blocks", 1, 1e6, false, "1 <= blocks <= 1e6"},
    {"snapshot_every", "", "--snapshot-every", 0, 1e6, false, "0 <= strain between snapshots <= 1e6"},
    // Not a member: the walls' speed U_w = |U_top - U_bottom| / 2 the run shears at.
    {"wall_speed", "", "--wall-speed or --shear-rate", 0, 1e300, true, "U_w > 0 (the walls must move to shear)"},
  };
  // clang-format on
  return rules;
}

void ShearSpec::validate() const {
  const auto& rules = shear_rules();
  auto rule = [&](const char* field) -> const FieldRule& { return rule_of(rules, field); };
  rule("strain").check(strain);
  rule("discard").check(discard);
  if (!(discard < strain))
    rule("discard").refuse(rule_number(discard) + " is not below the strain " +
                           rule_number(strain));
  rule("sample_every").check(sample_every);
  rule("bins").check(static_cast<double>(bins));
  rule("blocks").check(static_cast<double>(blocks));
  rule("snapshot_every").check(snapshot_every);
}

namespace {

/// The most steps run_shear takes between two chances of a checkpoint.
constexpr std::uint64_t kCheckpointPiece = 1000;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// Runs \a steps time steps in pieces of at most kCheckpointPiece (Simulation::run is step()
/// repeated, so the pieces change nothing), with a chance of a checkpoint after each:
/// \a done counts the steps taken and \a seconds the wall time spent stepping.
template <class Chance>
void run_in_pieces(Simulation& sim, std::uint64_t steps, std::uint64_t& done, double& seconds,
                   Chance&& chance) {
  const std::uint64_t end = done + steps;
  while (done < end) {
    const std::uint64_t piece = std::min(kCheckpointPiece, end - done);
    const Clock::time_point t0 = Clock::now();
    sim.run(piece);
    seconds += seconds_since(t0);
    done += piece;
    chance();
  }
}

/// The steps of the run in ShearSpec's intervals (run_shear and sample_count share them).
struct ShearSteps {
  std::uint64_t total, skip, every;
};
ShearSteps shear_steps(const ShearSpec& spec, double rate, double dt) {
  return {static_cast<std::uint64_t>(std::llround(spec.strain / (rate * dt))),
          static_cast<std::uint64_t>(std::llround(spec.discard / (rate * dt))),
          std::max<std::uint64_t>(1, std::llround(spec.sample_every / (rate * dt)))};
}

}  // namespace

std::uint64_t ShearSpec::sample_count(double rate, double dt) const {
  const ShearSteps s = shear_steps(*this, rate, dt);
  return SampleSchedule::multiples(s.total, s.skip, s.every).count;
}

void ShearSpec::validate(double rate, double dt) const {
  validate();
  const std::uint64_t n = sample_count(rate, dt);
  if (n < 2)
    rule_of(shear_rules(), "sample_every")
        .refuse(rule_number(sample_every) + " leaves " + std::to_string(n) +
                (n == 1 ? " sample" : " samples") + " between the discarded strain " +
                rule_number(discard) + " and the strain " + rule_number(strain) +
                " (at least two)");
}

const std::vector<FieldRule>& prepare_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"pressure", "/state_points/P_e/*, /state_points/steady_only/P_e/* or /protocol/prepare_pressure", "--pressure", 0, 1e12, true, "0 < P_e <= 1e12"},
    {"strain", "/protocol/prepare_strain", "--strain", 0, 1e6, true, "0 < strain <= 1e6"},
    {"shear_rate", "", "--shear-rate", 0, 1e6, true, "0 < gamma_w <= 1e6"},
    {"wall_speed_limit", "/protocol/wall_speed_limit", "--wall-speed-limit", 0, 1e6, true, "0 < wall speed limit <= 1e6 d gamma_w"},
    {"blocks", "", "", 1, 1e6, false, "1 <= blocks <= 1e6"},
    // The gap phase (checked only with a target): 0 is no target.
    {"target_phi", "/state_points/phi_G/* or /state_points/steady_only/phi_G/*", "", 0.3, 0.9, false, "0.3 <= phi_G <= 0.9 (0: no target)"},
    {"gap_speed", "/protocol/gap_speed", "", 0, 10, true, "0 < gap speed <= 10 d gamma_w"},
    {"phi_tolerance", "/protocol/phi_G_tolerance", "", 0, 0.01, true, "0 < tolerance <= 0.01"},
    {"settle_strain", "", "", 0, 1e6, true, "0 < strain <= 1e6"},
  };
  // clang-format on
  return rules;
}

void PrepareSpec::validate() const {
  const auto& rules = prepare_rules();
  auto rule = [&](const char* field) -> const FieldRule& { return rule_of(rules, field); };
  rule("pressure").check(pressure);
  rule("strain").check(strain);
  rule("shear_rate").check(shear_rate);
  rule("wall_speed_limit").check(wall_speed_limit);
  rule("blocks").check(static_cast<double>(blocks));
  if (target_phi == 0.0) return;
  rule("target_phi").check(target_phi);
  rule("gap_speed").check(gap_speed);
  rule("phi_tolerance").check(phi_tolerance);
  rule("settle_strain").check(settle_strain);
}

Rng perturb_velocities(Configuration& config, std::uint64_t seed, double speed) {
  Rng rng(seed);
  Particles& p = config.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == Body::kFlowing) {
      p.vx[i] += 1e-6 * speed * (2.0 * uniform01(rng) - 1.0);
      p.vy[i] += 1e-6 * speed * (2.0 * uniform01(rng) - 1.0);
    }
  return rng;
}

void store_material(const Material& m, Configuration& config) {
  for (const MaterialField& f : material_fields())
    config.set_property(std::string("material.") + f.key,
                        f.number != nullptr ? exact_text(m.*f.number) : to_string(m.damping));
}

bool has_stored_material(const Configuration& config) {
  return !config.property("material.kn").empty();
}

Material stored_material(const Configuration& config, const Material& fallback) {
  Material m = fallback;
  for (const MaterialField& f : material_fields()) {
    const std::string key = std::string("material.") + f.key;
    const std::string v = config.property(key);
    if (v.empty()) continue;  // (the fallback's value)
    if (f.number == nullptr) {
      m.damping = parse_damping(v, "configuration property " + key);
      continue;
    }
    try {
      m.*f.number = std::stod(v);
    } catch (const std::exception&) {
      throw InputError("configuration property " + key + ": '" + v + "' is not a number");
    }
  }
  return m;
}

nlohmann::json model_json(const ContactModel& model) {
  // The material's one form with k_t itself in place of its ratio, and the model's values.
  const Material& m = model.material;
  nlohmann::json out = material_to_json(m);
  out.erase("kt_ratio");
  out["kt"] = m.stiffness * m.stiffness_ratio;
  out["zeta"] = model.zeta;
  out["gamma_n"] = model.gamma_n;
  out["collision_time"] = model.collision_time;
  out["dt"] = model.dt;
  return out;
}

nlohmann::json run_shear(Simulation& sim, const ShearSpec& spec) {
  const Cell& cell = sim.cell();
  const double rate = wall_shear_rate(sim);
  rule_of(shear_rules(), "wall_speed")
      .check(0.5 * std::abs(sim.walls().top_vx - sim.walls().bottom_vx));
  const double dt = sim.dt();
  spec.validate(rate, dt);  // (too few samples: refused now, not after the run)
  const ShearSteps steps_of = shear_steps(spec, rate, dt);
  const std::uint64_t total = steps_of.total;
  const SampleSchedule schedule =
      SampleSchedule::multiples(steps_of.total, steps_of.skip, steps_of.every);
  const auto snap_every =
      std::max<std::uint64_t>(1, std::llround(spec.snapshot_every / (rate * dt)));
  const std::size_t bins =
      spec.bins ? spec.bins : std::max<std::size_t>(4, std::lround(cell.flow_height()));
  const double shear_dir = shear_sign(sim.walls());

  // The profiles, in this order (the sampler's layout).
  enum Profile : std::size_t { kPhi, kU, kT, kSigmaXX, kTau, kP, kZ };
  SteadyLayout layout;
  layout.bins = bins;
  layout.profiles = {"phi", "u", "T", "sigma_xx", "tau", "P", "Z"};
  layout.coordination = true;
  // The strips' centres: the walls do not move in y in a steady shear at constant volume.
  const std::vector<double> centres = strip_centres(flow_bins(cell, bins), cell.centre_y());
  // How far the run has come: a new run from nothing, a resumed one from its checkpoint.
  ShearProgress p;
  if (spec.resume != nullptr) {
    p = *spec.resume;
    const std::size_t k = p.series.size();
    if (!spec.snapshots.empty())
      throw InputError("run_shear: a resumed run cannot write snapshots (they are not kept)");
    if (k > schedule.count || p.steps_done >= total || p.steps_done > sim.steps() ||
        (k > 0 && p.steps_done < schedule.at(k - 1)) ||
        (k < schedule.count && p.steps_done >= schedule.at(k)))
      throw InputError("run_shear: the checkpoint (" + std::to_string(k) + " samples after " +
                       std::to_string(p.steps_done) + " steps) does not belong to this run (" +
                       std::to_string(schedule.count) + " samples in " + std::to_string(total) +
                       " steps)");
  }
  const std::uint64_t start = sim.steps() - p.steps_done;
  // The list builds of the run as an uninterrupted run counts them (Simulation::rebuilds
  // since its construction): a resumed run's construction build stands for none.
  const std::uint64_t rebuilds_at_start = sim.rebuilds();
  const std::uint64_t rebuilds_before = spec.resume != nullptr ? p.rebuilds : rebuilds_at_start;
  auto rebuilds = [&] { return rebuilds_before + (sim.rebuilds() - rebuilds_at_start); };
  std::unique_ptr<AtomicFileWriter> snapshots;
  if (!spec.snapshots.empty()) snapshots = std::make_unique<AtomicFileWriter>(spec.snapshots);
  const LammpsTypes types;
  Clock::time_point last_checkpoint = Clock::now();
  // A checkpoint between two steps, once checkpoint_seconds have passed since the last.
  auto maybe_checkpoint = [&] {
    if (!spec.checkpoint || seconds_since(last_checkpoint) < spec.checkpoint_seconds) return;
    p.rebuilds = rebuilds();
    spec.checkpoint(p);
    last_checkpoint = Clock::now();
  };
  // Runs to step \a until, in chunks that end at each snapshot, recording contacts only on a
  // chunk's last step; a chunk's other steps go in pieces of at most kCheckpointPiece steps,
  // between which a checkpoint may be taken (Simulation::run is step() repeated, so the
  // pieces change nothing).
  auto run_to = [&](std::uint64_t until) {
    while (p.steps_done < until) {
      const std::uint64_t snapshot_at =
          snapshots ? (p.steps_done / snap_every + 1) * snap_every : total;
      const std::uint64_t target = std::min({total, until, snapshot_at});
      maybe_checkpoint();
      if (p.steps_done + 1 < target)
        run_in_pieces(sim, target - 1 - p.steps_done, p.steps_done, p.stepping_seconds, [&] {
          if (spec.progress)
            spec.progress(static_cast<double>(p.steps_done) / static_cast<double>(total));
          maybe_checkpoint();
        });
      const Clock::time_point t0 = Clock::now();
      sim.record_contacts(true);
      sim.step();
      sim.record_contacts(false);
      p.stepping_seconds += seconds_since(t0);
      p.steps_done = target;
      if (spec.progress)
        spec.progress(static_cast<double>(p.steps_done) / static_cast<double>(total));
      if (snapshots && p.steps_done == snapshot_at)
        snapshots->append(format_lammps_dump(sim.configuration(), types, sim.steps()));
    }
  };
  // One sample: the forces and contacts of its step.
  auto measure = [&](SteadySample& out) {
    const std::vector<double> edges = flow_bins(sim.cell(), bins);
    const StripFields f = measure_strips(sim, edges);
    const StripFields c = measure_strips(sim, central_band(sim.cell()));
    out.walls = wall_stress(sim);
    out.central_p = c.sigma_yy(0);
    out.central_tau = -shear_dir * c.sigma_xy(0);
    out.central_phi = c.phi[0];
    out.phi_g = strip_mean(f.phi);
    out.coordination = mean_coordination(sim);
    out.temperature = strip_mean(f.temperature);
    for (std::size_t k = 0; k < bins; ++k) {
      out.profiles[kPhi][k] = f.phi[k];
      out.profiles[kU][k] = f.u[k];
      out.profiles[kT][k] = f.temperature[k];
      out.profiles[kSigmaXX][k] = f.sigma_xx(k);
      out.profiles[kTau][k] = -shear_dir * f.sigma_xy(k);
      out.profiles[kP][k] = f.sigma_yy(k);
      out.profiles[kZ][k] = f.coordination[k];
    }
  };
  sample_steady(schedule, layout, p.series, run_to, measure);
  run_to(total);  // the steps after the last sample
  const SteadySeries& s = p.series;
  if (snapshots) snapshots->commit();
  const std::size_t samples = s.size();
  if (samples != spec.sample_count(rate, dt))
    throw std::logic_error("run_shear: " + std::to_string(samples) + " samples, " +
                           std::to_string(spec.sample_count(rate, dt)) + " expected");
  SteadyShearResult r = steady_statistics(s, layout, spec.blocks, centres);
  const std::size_t nb = r.blocks;
  // Inertial numbers: I = gamma d / sqrt(P / rho), block by block.
  const double density = sim.density();
  const double H = sim.cell().flow_height();
  const double band = H / 6.0;
  const std::size_t per_block = samples / nb;
  const std::vector<std::vector<double>>& u = s.profiles[kU];
  std::vector<double> central_i, central_rate, global_i;
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<double> u_mean(bins, 0.0);
    double pc = 0.0, pw = 0.0;
    for (std::size_t t = b * per_block; t < (b + 1) * per_block; ++t) {
      for (std::size_t k = 0; k < bins; ++k) u_mean[k] += u[k][t] / static_cast<double>(per_block);
      pc += s.central_p[t] / static_cast<double>(per_block);
      pw += s.wall_p[t] / static_cast<double>(per_block);
    }
    const double g = shear_dir * shear_rate_in(centres, u_mean, -band, band);
    central_rate.push_back(g);
    central_i.push_back(pc > 0.0 ? g / std::sqrt(pc / density) : 0.0);
    global_i.push_back(pw > 0.0 ? rate / std::sqrt(pw / density) : 0.0);
  }
  r.central.shear_rate = mean_sem(central_rate);
  r.central.I = mean_sem(central_i);
  r.global.I_G = mean_sem(global_i);
  nlohmann::json out = to_json(r);
  const std::uint64_t steps = sim.steps() - start;
  out["steps"] = steps;
  out["strain"] = spec.strain;
  out["discard"] = spec.discard;
  out["samples"] = samples;
  out["stepping_seconds"] = p.stepping_seconds;
  out["particle_steps_per_s"] = p.stepping_seconds > 0.0
                                    ? static_cast<double>(sim.flowing_count()) *
                                          static_cast<double>(steps) / p.stepping_seconds
                                    : 0.0;
  out["wall_speed"] = sim.walls().top_vx;
  out["shear_rate"] = rate;
  out["cell"] = {
      {"N", sim.flowing_count()}, {"L", cell.length}, {"H", H}, {"W", cell.wall_thickness}};
  out["model"] = model_json(sim.model());
  out["rebuilds"] = rebuilds();
  return out;
}

namespace {

/// The area fraction between the wall faces (all disk area in the flowing region, wall
/// caps included: the steady run's phi_G).
double packing_between_walls(const Simulation& sim) {
  return measure_strips(sim, {sim.cell().wall_bottom, sim.cell().wall_top}).phi[0];
}

/// The gap phase of a preparation with a target phi_G: the disk area between the faces is
/// A = phi H L, nearly independent of H (wall disks move with the wall), so the gap for the
/// target is A / (L target); the wall moves there while the cell shears, the packing
/// settles, and the aim is corrected until phi_G is within the tolerance. phi_G after an aim
/// is the mean of kGapSamples samples over the second half of the settling: one sample
/// fluctuates by a few 1e-4 as disk caps cross the faces (walls cut from a bulk packing
/// took 6-7 aims at three of five targets within 2e-4 that way, and one of 8 aims did not
/// land), and the accepted phi_G is always such a mean (at least one aim). Each aim is one
/// run of steps; \a p keeps the aims done and the one under way, with its samples.
template <class Chance>
nlohmann::json move_to_packing_fraction(Simulation& sim, const PrepareSpec& spec, double dt,
                                        PrepareRunProgress& p, Chance&& chance) {
  const auto settle_half =
      static_cast<std::uint64_t>(std::ceil(0.5 * spec.settle_strain / spec.shear_rate / dt));
  const std::uint64_t every = std::max<std::uint64_t>(1, settle_half / kGapSamples);
  for (; p.aiming || p.aims == 0 ||
         (p.aims < 8 && std::abs(p.gap_phi - spec.target_phi) > spec.phi_tolerance);) {
    if (!p.aiming) {
      const double h = sim.cell().flow_height();
      p.aim_top = sim.cell().wall_bottom + h * p.gap_phi / spec.target_phi;
      const double travel = std::abs(p.aim_top - sim.cell().wall_top) / spec.gap_speed;
      p.aim_steps = std::max<std::uint64_t>(
          static_cast<std::uint64_t>(
              std::ceil((travel + spec.settle_strain / spec.shear_rate) / dt)),
          kGapSamples * every);
      p.aim_done = 0;
      p.gap_sum = 0.0;
      p.gap_count = 0;
      p.aiming = true;
    }
    sim.set_gap_control(true, p.aim_top, spec.gap_speed);
    double stepping = 0.0;  // (the summary's seconds are the compression's)
    // The samples: at aim_steps - (kGapSamples - 1 - j) every, j = 0 ... kGapSamples - 1.
    for (std::size_t j = p.gap_count; j < kGapSamples; ++j) {
      const std::uint64_t at = p.aim_steps - (kGapSamples - 1 - j) * every;
      if (p.aim_done + 1 < at)
        run_in_pieces(sim, at - 1 - p.aim_done, p.aim_done, stepping, chance);
      sim.record_contacts(true);  // measure_strips reads the contacts of the last step
      sim.step();
      sim.record_contacts(false);
      p.aim_done = at;
      p.gap_sum += packing_between_walls(sim);
      ++p.gap_count;
    }
    p.gap_strain += static_cast<double>(p.aim_steps) * dt * spec.shear_rate;
    sim.set_gap_control(false);
    p.gap_phi = p.gap_sum / static_cast<double>(kGapSamples);
    p.aiming = false;
    ++p.aims;
    chance();
  }
  if (std::abs(p.gap_phi - spec.target_phi) > spec.phi_tolerance)
    throw RunError("the preparation could not reach phi_G = " + std::to_string(spec.target_phi) +
                   " within " + std::to_string(spec.phi_tolerance) + " (reached " +
                   std::to_string(p.gap_phi) + " after " + std::to_string(p.aims) + " aims)");
  return {{"target_phi_G", spec.target_phi},
          {"start_phi_G", p.start_phi},
          {"phi_G", p.gap_phi},
          {"aims", p.aims},
          {"samples_per_aim", kGapSamples},
          {"strain", p.gap_strain},
          {"H", sim.cell().flow_height()}};
}

}  // namespace

nlohmann::json run_prepare(Simulation& sim, const PrepareSpec& spec) {
  spec.validate();  // (the gap phase's fields too: refused before the compression, not after)
  const double dt = sim.dt();
  const auto total = static_cast<std::uint64_t>(std::llround(spec.strain / (spec.shear_rate * dt)));
  const auto every = std::max<std::uint64_t>(1, total / 400);
  PrepareRunProgress p = spec.resume ? *spec.resume : PrepareRunProgress{};
  if (spec.resume) {
    const std::size_t n = p.t.size();
    const std::uint64_t samples =
        p.steps_done == total ? (total + every - 1) / every : p.steps_done / every;
    const bool consistent = p.steps_done <= total && n == samples && p.height.size() == n &&
                            p.phi.size() == n && p.wall_p.size() == n && p.wall_tau.size() == n &&
                            (!p.gap || (p.steps_done == total && spec.target_phi > 0.0)) &&
                            (!p.aiming || (p.gap && p.aim_done < p.aim_steps));
    if (!consistent)
      throw InputError("run_prepare: the checkpoint (" + std::to_string(p.steps_done) + " steps, " +
                       std::to_string(n) + " samples) does not belong to this run (" +
                       std::to_string(total) + " steps, a sample every " + std::to_string(every) +
                       ")");
  }
  Clock::time_point last_checkpoint = Clock::now();
  auto chance = [&] {
    if (!spec.checkpoint || seconds_since(last_checkpoint) < spec.checkpoint_seconds) return;
    spec.checkpoint(sim, p);
    last_checkpoint = Clock::now();
  };
  if (!p.gap) {
    sim.set_pressure_control(true, spec.pressure, spec.wall_speed_limit);
    sim.set_shear_rate_follow(spec.shear_rate);
    while (p.steps_done < total) {
      const std::uint64_t target = std::min(total, (p.steps_done / every + 1) * every);
      if (p.steps_done + 1 < target)
        run_in_pieces(sim, target - 1 - p.steps_done, p.steps_done, p.seconds, chance);
      const Clock::time_point last = Clock::now();
      sim.record_contacts(true);
      sim.step();
      sim.record_contacts(false);
      p.steps_done = target;
      if (spec.progress)
        spec.progress(static_cast<double>(p.steps_done) / static_cast<double>(total));
      const StripFields f = measure_strips(sim, {sim.cell().wall_bottom, sim.cell().wall_top});
      const WallStress w = wall_stress(sim);
      p.t.push_back(static_cast<double>(p.steps_done) * dt * spec.shear_rate);
      p.height.push_back(sim.cell().flow_height());
      p.phi.push_back(f.phi[0]);
      p.wall_p.push_back(w.pressure);
      p.wall_tau.push_back(w.shear);
      p.seconds += seconds_since(last);
      // The gap phase starts from phi_G here (measured on the contacts of this step).
      if (p.steps_done == total && spec.target_phi > 0.0) {
        p.gap = true;
        p.start_phi = p.gap_phi = packing_between_walls(sim);
      }
      chance();
    }
  } else {
    sim.set_shear_rate_follow(spec.shear_rate);  // the gap phase shears as the compression
  }
  // Freeze the walls in y: from here on the volume is constant.
  sim.set_pressure_control(false);
  nlohmann::json gap;
  if (spec.target_phi > 0.0) gap = move_to_packing_fraction(sim, spec, dt, p, chance);
  sim.set_shear_rate_follow(0.0);
  sim.set_wall_speed(0.5 * spec.shear_rate * sim.cell().flow_height());
  const std::vector<double>&t = p.t, &height = p.height, &wall_p = p.wall_p, &wall_tau = p.wall_tau;
  auto tail = [](const std::vector<double>& v, double fraction) {
    return std::vector<double>(
        v.end() - static_cast<std::ptrdiff_t>(fraction * static_cast<double>(v.size())), v.end());
  };
  const std::size_t nb = spec.blocks;
  const auto h_tail = tail(height, 0.25), p_tail = tail(wall_p, 0.25),
             tau_tail = tail(wall_tau, 0.25);
  // Steadiness: slope of H over the last half of the strain, times that strain, relative to H.
  const auto h_half = tail(height, 0.5), t_half = tail(t, 0.5);
  double c0 = 0.0, c1 = 0.0, cov00, cov01, cov11, sumsq;
  if (h_half.size() >= 2)
    gsl_fit_linear(t_half.data(), 1, h_half.data(), 1, h_half.size(), &c0, &c1, &cov00, &cov01,
                   &cov11, &sumsq);
  const double span = t_half.empty() ? 0.0 : t_half.back() - t_half.front();
  nlohmann::json out;
  out["H"] = sim.cell().flow_height();
  out["H_mean"] = to_json(block_average(h_tail, nb));
  out["H_relative_drift"] = h_half.empty() ? 0.0 : c1 * span / sim.cell().flow_height();
  out["phi_G"] = global_packing_fraction(sim.configuration());
  out["walls"]["P"] = to_json(block_average(p_tail, nb));
  out["walls"]["tau"] = to_json(block_average(tau_tail, nb));
  out["walls"]["mu"] =
      to_json(block_ratio(tau_tail, p_tail, nb, [](double a, double b) { return a / b; }));
  out["pressure"] = spec.pressure;
  out["strain"] = spec.strain;
  out["steps"] = total;
  out["seconds"] = p.seconds;
  out["wall_speed"] = sim.walls().top_vx;
  out["cell"] = {{"N", sim.flowing_count()},
                 {"L", sim.cell().length},
                 {"H", sim.cell().flow_height()},
                 {"W", sim.cell().wall_thickness}};
  out["model"] = model_json(sim.model());
  if (!gap.is_null()) out["gap"] = gap;
  return out;
}

WallModel parse_wall_model(const std::string& text, const std::string& key) {
  if (text == "deposit") return WallModel::kDeposit;
  if (text == "bulk") return WallModel::kBulk;
  throw InputError(key + ": unknown wall model '" + text + "' (allowed: deposit, bulk)");
}

std::size_t bulk_wall_disks(const WallCellSpec& cell) {
  const double layer = cell.wall_thickness + kBulkWallMargin;
  return cell.flowing + static_cast<std::size_t>(std::ceil(2.0 * layer * cell.length * 0.84 /
                                                           cell.diameters.mean_area()));
}

namespace {

/// The bulk run that bulk walls are cut from (stage 0 of prepare_wall_cell), continued from
/// \a resume (with \a resume_state) if given; its summary in \a run.
Configuration bulk_run(const WallCellSpec& cell, const Material& m, const PrepareSpec& prep,
                       const SimulationOptions& options, nlohmann::json& run,
                       const std::function<void(const Simulation&, const PrepareRunProgress&)>& cp,
                       const PrepareRunProgress* resume, const Configuration* resume_state) {
  WallCellSpec big = cell;
  big.height = 0.0;  // from the initial packing fraction, with the extra disks
  big.flowing = bulk_wall_disks(cell);
  Configuration start = resume_state ? *resume_state : make_wall_cell(big);
  store_material(m, start);
  Simulation bulk(std::move(start), ContactModel::make(m), options);
  PrepareSpec spec = prep;
  spec.target_phi = 0.0;
  if (prep.progress) spec.progress = [&prep](double f) { prep.progress(0.5 * f); };
  spec.checkpoint = cp;
  spec.resume = resume;
  run = run_prepare(bulk, spec);
  // A cut from a packing still compressing has holes that let grains through the walls.
  if (run["H_relative_drift"].get<double>() < -0.02)
    throw RunError(
        "bulk walls: the bulk packing was still compressing after the preparation "
        "strain " +
        exact_text(prep.strain) + " (H drifted by " +
        exact_text(100.0 * run["H_relative_drift"].get<double>()) +
        " % over its second half); raise the preparation strain");
  Configuration cut = cut_walls(bulk.configuration(), cell.flowing, cell.wall_thickness);
  store_material(m, cut);
  run = {{"N", big.flowing},         {"H", run["H"]},           {"phi_G", run["phi_G"]},
         {"walls", run["walls"]},    {"strain", run["strain"]}, {"steps", run["steps"]},
         {"margin", kBulkWallMargin}};
  return cut;
}

}  // namespace

std::string format_prepare_progress(const PrepareProgress& p) {
  auto num = [](double v) { return exact_text(v); };
  auto list = [&](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  const PrepareRunProgress& r = p.run;
  const nlohmann::json run = {{"steps_done", r.steps_done},
                              {"t", list(r.t)},
                              {"height", list(r.height)},
                              {"phi", list(r.phi)},
                              {"wall_p", list(r.wall_p)},
                              {"wall_tau", list(r.wall_tau)},
                              {"seconds", num(r.seconds)},
                              {"gap", r.gap},
                              {"aims", r.aims},
                              {"gap_strain", num(r.gap_strain)},
                              {"start_phi", num(r.start_phi)},
                              {"gap_phi", num(r.gap_phi)},
                              {"aiming", r.aiming},
                              {"aim_top", num(r.aim_top)},
                              {"aim_steps", r.aim_steps},
                              {"aim_done", r.aim_done},
                              {"gap_sum", num(r.gap_sum)},
                              {"gap_count", r.gap_count}};
  return nlohmann::json{{"stage", p.stage}, {"bulk", p.bulk}, {"run", run}}.dump() + "\n";
}

PrepareProgress parse_prepare_progress(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not a preparation checkpoint (" + e.what() + ")");
  }
  const JsonReader d(j, source);
  // Numbers are kept as their exact text (NaN and infinities included).
  auto num = [](const JsonReader& v) {
    const std::string t = v.text();
    char* end = nullptr;
    const double x = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size()) v.fail("is not a number ('" + t + "')");
    return x;
  };
  const JsonReader r = d["run"];
  auto list = [&](const char* key) {
    const JsonReader a = r[key];
    std::vector<double> v(a.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = num(a[i]);
    return v;
  };
  PrepareProgress p;
  p.stage = static_cast<int>(d["stage"].integer());
  p.bulk = d["bulk"].value();
  PrepareRunProgress& q = p.run;
  q.steps_done = r["steps_done"].count();
  q.t = list("t");
  q.height = list("height");
  q.phi = list("phi");
  q.wall_p = list("wall_p");
  q.wall_tau = list("wall_tau");
  q.seconds = num(r["seconds"]);
  q.gap = r["gap"].boolean();
  q.aims = static_cast<int>(r["aims"].count());
  q.gap_strain = num(r["gap_strain"]);
  q.start_phi = num(r["start_phi"]);
  q.gap_phi = num(r["gap_phi"]);
  q.aiming = r["aiming"].boolean();
  q.aim_top = num(r["aim_top"]);
  q.aim_steps = r["aim_steps"].count();
  q.aim_done = r["aim_done"].count();
  q.gap_sum = num(r["gap_sum"]);
  q.gap_count = r["gap_count"].count();
  return p;
}

Configuration bulk_wall_start(const WallCellSpec& cell, const Material& m, const PrepareSpec& prep,
                              const SimulationOptions& options, nlohmann::json& summary) {
  nlohmann::json run;
  Configuration cut = bulk_run(cell, m, prep, options, run, {}, nullptr, nullptr);
  summary["bulk_walls"] = run;
  return cut;
}

PreparedCell prepare_wall_cell(
    const WallCellSpec& cell, const Material& m, PrepareSpec prep, WallModel walls,
    const SimulationOptions& options,
    const std::function<void(const Simulation&, const PrepareProgress&)>& checkpoint,
    const PrepareProgress* resume, const Configuration* resume_state) {
  prep.validate();  // before a bulk run
  prep.checkpoint = {};
  prep.resume = nullptr;
  if (resume && !resume_state)
    throw InputError("prepare_wall_cell: a checkpoint to resume needs its configuration");
  if (resume && (resume->stage < 0 || resume->stage > 1 ||
                 (resume->stage == 0 && walls != WallModel::kBulk) ||
                 (resume->stage == 1 && walls == WallModel::kBulk && !resume->bulk.is_object())))
    throw InputError("prepare_wall_cell: the checkpoint (stage " + std::to_string(resume->stage) +
                     ") does not belong to this preparation");
  // Stage 0: the bulk run of bulk walls (skipped when resuming at stage 1).
  nlohmann::json bulk;
  std::optional<Configuration> start;
  const bool at_cell = resume && resume->stage == 1;
  if (walls == WallModel::kBulk && !at_cell) {
    auto cp = [&](const Simulation& sim, const PrepareRunProgress& p) {
      if (checkpoint) checkpoint(sim, PrepareProgress{0, nlohmann::json(), p});
    };
    start = bulk_run(cell, m, prep, options, bulk, cp, resume ? &resume->run : nullptr,
                     resume ? resume_state : nullptr);
  } else if (at_cell) {
    start = *resume_state;
    bulk = resume->bulk;
  } else {
    start = make_wall_cell(cell);
  }
  store_material(m, *start);
  Simulation sim(std::move(*start), ContactModel::make(m), options);
  if (walls == WallModel::kBulk && prep.progress) {
    const ProgressFn whole = prep.progress;
    prep.progress = [whole](double f) { whole(0.5 + 0.5 * f); };
  }
  // Stage 1: the cell's own preparation.
  if (checkpoint)
    prep.checkpoint = [&](const Simulation& s, const PrepareRunProgress& p) {
      checkpoint(s, PrepareProgress{1, bulk, p});
    };
  if (at_cell) prep.resume = &resume->run;
  PreparedCell out;
  out.summary = run_prepare(sim, prep);
  if (walls == WallModel::kBulk) out.summary["bulk_walls"] = bulk;
  out.config = sim.configuration();
  return out;
}

}  // namespace granflow
