#include "granflow/eddm/sheared_cell.hpp"

#include <algorithm>
#include <cmath>

#include "granflow/eddm/measure.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/fields.hpp"
#include "granflow/geometry/statistics.hpp"
#include "granflow/geometry/steady_sampler.hpp"

namespace granflow::eddm {
std::size_t comparison_bins(const Cell& cell) {
  return 3 *
         std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(cell.flow_height() / 3.0)));
}

const std::vector<FieldRule>& hard_shear_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"strain", "", "", 0, 1e6, true, "0 < strain <= 1e6"},
    {"sample_every", "", "", 0, 1e6, true, "0 < strain between samples, at least two samples in the strain"},
    {"bins", "", "", 0, 10000, false, "0 (comparison_bins) or a multiple of 3, at most 10000"},
    {"blocks", "", "", 2, 1e6, false, "2 <= blocks <= 1e6"},
    // Not a member: the walls' speed U_w = |U_top - U_bottom| / 2 the run shears at.
    {"wall_speed", "", "", 0, 1e300, true, "U_w > 0 (the walls must move to shear)"},
  };
  // clang-format on
  return rules;
}

void HardShearSpec::validate() const {
  const auto& rules = hard_shear_rules();
  auto rule = [&](const char* field) -> const FieldRule& { return rule_of(rules, field); };
  rule("strain").check(strain);
  rule("sample_every").check(sample_every);
  const long long samples = std::llround(strain / sample_every);
  if (samples < 2)
    rule("sample_every")
        .refuse(rule_number(sample_every) + " leaves " + std::to_string(samples) +
                (samples == 1 ? " sample" : " samples") + " in the strain " + rule_number(strain) +
                " (at least two)");
  rule("bins").check(static_cast<double>(bins));
  if (bins % 3 != 0)
    rule("bins").refuse(std::to_string(bins) + " is not a multiple of 3 (the central band)");
  rule("blocks").check(static_cast<double>(blocks));
}

HardShearResult hard_shear(Simulation& sim, const HardShearSpec& spec) {
  const Cell& cell = sim.cell();
  if (cell.periodic_y) throw InputError("hard shear: the cell needs walls (not a periodic box)");
  const double H = cell.flow_height(), L = cell.length;
  const double rate = std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / H;
  rule_of(hard_shear_rules(), "wall_speed")
      .check(0.5 * std::abs(sim.walls().top_vx - sim.walls().bottom_vx));
  spec.validate();
  const std::size_t bins = spec.bins ? spec.bins : comparison_bins(cell);
  const auto samples = static_cast<std::size_t>(std::llround(spec.strain / spec.sample_every));
  const double s = shear_sign(sim.walls());
  const std::vector<double> edges = flow_bins(cell, bins);
  sim.set_stress_strips(edges);
  const double n = static_cast<double>(sim.flowing_count());
  const double dy = H / static_cast<double>(bins);
  const double t_start = sim.time();
  const std::uint64_t c_start = sim.collisions();

  // The sampler's clock counts sampling intervals: sample k ends at t_start + k spec.sample_every
  // / rate, nothing discarded. Profiles and eddm's own series, in this order:
  enum Profile : std::size_t { kPhi, kU, kT, kTau, kP, kTauKinetic };
  enum Extra : std::size_t {
    kTauTop,
    kTauBottom,
    kBulkTau,
    kRate,
    kFreeTime,
    kTcShare,
    kSlidingShare,
    kExtras
  };
  SteadyLayout layout;
  layout.bins = bins;
  layout.profiles = {"phi", "u", "T", "tau", "P", "tau_kinetic"};
  layout.extras = kExtras;
  CollisionTotals a = sim.totals();
  std::size_t taken = 0;
  auto advance = [&](std::uint64_t k) {
    sim.advance_to(t_start + static_cast<double>(k) * spec.sample_every / rate);
  };
  // One sample: the interval averages since the last one, the strips at its end.
  auto measure = [&](SteadySample& out) {
    const CollisionTotals b = sim.totals();
    const IntervalAverages avg = interval_averages(sim, a, b);
    const double dt = b.time - a.time;
    const StripFields strips = measure_strips(sim, edges);
    out.walls = avg.walls;
    out.extras[kTauTop] = -s * (b.top_x - a.top_x) / (L * dt);
    out.extras[kTauBottom] = s * (b.bottom_x - a.bottom_x) / (L * dt);
    const auto all = static_cast<double>(b.collisions - a.collisions);
    const auto wall = static_cast<double>(b.wall_collisions - a.wall_collisions);
    out.extras[kRate] = all / (n * dt);
    const double per_disk = (2.0 * (all - wall) + wall) / (n * dt);
    out.extras[kFreeTime] = per_disk > 0.0 ? 1.0 / per_disk : 0.0;
    out.extras[kTcShare] = avg.tc_elastic_fraction;
    out.extras[kSlidingShare] = all > 0.0 ? static_cast<double>(b.sliding - a.sliding) / all : 0.0;
    double pc = 0.0, tc = 0.0, phic = 0.0;
    for (std::size_t j = 0; j < bins; ++j) {
      const double norm = 1.0 / (L * dy * dt);
      const double sxy = strips.kinetic_xy[j] + (b.strip_xy[j] - a.strip_xy[j]) * norm;
      const double syy = strips.kinetic_yy[j] + (b.strip_yy[j] - a.strip_yy[j]) * norm;
      out.profiles[kPhi][j] = strips.phi[j];
      out.profiles[kU][j] = strips.u[j];
      out.profiles[kT][j] = strips.temperature[j];
      out.profiles[kTau][j] = -s * sxy;
      out.profiles[kTauKinetic][j] = -s * strips.kinetic_xy[j];
      out.profiles[kP][j] = syy;
      if (j >= bins / 3 && j < 2 * bins / 3) {
        pc += syy;
        tc += -s * sxy;
        phic += strips.phi[j];
      }
    }
    // NOLINTNEXTLINE(bugprone-integer-division): bins is a multiple of 3 (validate)
    const double third = static_cast<double>(bins / 3);
    out.central_p = pc / third;
    out.central_tau = tc / third;
    out.central_phi = phic / third;
    out.phi_g = strip_mean(strips.phi);
    out.temperature = strip_mean(strips.temperature);
    out.extras[kBulkTau] = strip_mean(out.profiles[kTau]);
    a = b;
    ++taken;
    if (spec.progress) spec.progress(static_cast<double>(taken) / static_cast<double>(samples));
  };
  const SteadySeries series =
      sample_steady(SampleSchedule::after(0, 1, samples), layout, advance, measure);
  sim.set_stress_strips({});
  HardShearResult r;
  r.steady = steady_statistics(series, layout, spec.blocks, strip_centres(edges, cell.centre_y()));
  const std::vector<MeanSem>& e = r.steady.extras;
  r.steady.walls.tau_top = e[kTauTop];
  r.steady.walls.tau_bottom = e[kTauBottom];
  r.steady.global.sigma_xy_bulk = e[kBulkTau];
  r.collision_rate = e[kRate];
  r.mean_free_time = e[kFreeTime];
  r.tc_fraction = e[kTcShare];
  r.sliding_fraction = e[kSlidingShare];
  r.collisions = sim.collisions() - c_start;
  r.strain = spec.strain;
  r.samples = samples;
  r.bins = bins;
  r.max_overlap = sim.max_overlap();
  r.wall_speed = sim.walls().top_vx;
  r.shear_rate = rate;
  r.N = sim.flowing_count();
  r.L = L;
  r.H = H;
  r.W = cell.wall_thickness;
  return r;
}

nlohmann::json to_json(const HardShearResult& r) {
  nlohmann::json out = to_json(r.steady);
  out["collision_rate"] = to_json(r.collision_rate);
  out["mean_free_time"] = to_json(r.mean_free_time);
  out["tc_fraction"] = to_json(r.tc_fraction);
  out["sliding_fraction"] = to_json(r.sliding_fraction);
  out["collisions"] = r.collisions;
  out["strain"] = r.strain;
  out["samples"] = r.samples;
  out["bins"] = r.bins;
  out["max_overlap"] = r.max_overlap;
  out["wall_speed"] = r.wall_speed;
  out["shear_rate"] = r.shear_rate;
  out["cell"] = {{"N", r.N}, {"L", r.L}, {"H", r.H}, {"W", r.W}};
  return out;
}

HardShearResult hard_shear_result_from_json(const JsonReader& j) {
  HardShearResult r;
  r.steady = steady_shear_result_from_json(j);
  // eddm's own members of the sections, which it always writes.
  r.steady.walls.tau_top = mean_sem_from_json(j["walls"]["tau_top"]);
  r.steady.walls.tau_bottom = mean_sem_from_json(j["walls"]["tau_bottom"]);
  r.steady.global.sigma_xy_bulk = mean_sem_from_json(j["global"]["sigma_xy_bulk"]);
  r.collision_rate = mean_sem_from_json(j["collision_rate"]);
  r.mean_free_time = mean_sem_from_json(j["mean_free_time"]);
  r.tc_fraction = mean_sem_from_json(j["tc_fraction"]);
  r.sliding_fraction = mean_sem_from_json(j["sliding_fraction"]);
  r.collisions = j["collisions"].count();
  r.strain = j["strain"].number();
  r.samples = j["samples"].count();
  r.bins = j["bins"].count();
  r.max_overlap = j["max_overlap"].number();
  r.wall_speed = j["wall_speed"].number();
  r.shear_rate = j["shear_rate"].number();
  const JsonReader cell = j["cell"];
  r.N = cell["N"].count();
  r.L = cell["L"].number();
  r.H = cell["H"].number();
  r.W = cell["W"].number();
  return r;
}

nlohmann::json run_hard_shear(Simulation& sim, const HardShearSpec& spec) {
  return to_json(hard_shear(sim, spec));
}

}  // namespace granflow::eddm
