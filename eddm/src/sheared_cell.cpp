#include "granflow/eddm/sheared_cell.hpp"

#include <algorithm>
#include <cmath>

#include "granflow/eddm/measure.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/fields.hpp"
#include "granflow/geometry/statistics.hpp"

namespace granflow::eddm {
namespace {

/// One series per measured field, one value per sample interval.
struct Series {
  std::vector<double> wall_p, wall_tau, tau_top, tau_bottom, central_p, central_tau, central_phi,
      phi_g, temperature, bulk_tau, rate, free_time, tc_share, sliding_share;
  std::vector<std::vector<double>> phi, u, temp, tau, p, tau_kin;  // [bin][sample]
};

}  // namespace

std::size_t comparison_bins(const Cell& cell) {
  return 3 *
         std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(cell.flow_height() / 3.0)));
}

nlohmann::json profile_json(const Cell& cell, const std::vector<double>& edges,
                            const std::vector<NamedProfile>& profiles, std::size_t blocks) {
  const std::size_t bins = edges.size() - 1;
  nlohmann::json prof;
  std::vector<double> y(bins);
  for (std::size_t j = 0; j < bins; ++j) y[j] = 0.5 * (edges[j] + edges[j + 1]) - cell.centre_y();
  prof["y"] = y;
  for (const auto& [name, data] : profiles) {
    std::vector<double> mean(bins), sem(bins);
    for (std::size_t j = 0; j < bins; ++j) {
      const MeanSem m = block_average((*data)[j], blocks);
      mean[j] = m.mean;
      sem[j] = m.sem;
    }
    prof[name] = {{"mean", mean}, {"sem", sem}};
  }
  return prof;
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

nlohmann::json run_hard_shear(Simulation& sim, const HardShearSpec& spec) {
  const Cell& cell = sim.cell();
  if (cell.periodic_y) throw InputError("hard shear: the cell needs walls (not a periodic box)");
  const double H = cell.flow_height(), L = cell.length;
  const double rate = std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / H;
  rule_of(hard_shear_rules(), "wall_speed")
      .check(0.5 * std::abs(sim.walls().top_vx - sim.walls().bottom_vx));
  spec.validate();
  const std::size_t bins = spec.bins ? spec.bins : comparison_bins(cell);
  const auto samples = static_cast<std::size_t>(std::llround(spec.strain / spec.sample_every));
  const std::size_t nb = std::min(spec.blocks, samples);
  const double s = shear_sign(sim.walls());
  const std::vector<double> edges = flow_bins(cell, bins);
  sim.set_stress_strips(edges);
  const double n = static_cast<double>(sim.flowing_count());
  const double dy = H / static_cast<double>(bins);
  const double t_start = sim.time();
  const std::uint64_t c_start = sim.collisions();

  Series f;
  for (auto* v : {&f.phi, &f.u, &f.temp, &f.tau, &f.p, &f.tau_kin}) v->assign(bins, {});
  CollisionTotals a = sim.totals();
  for (std::size_t k = 1; k <= samples; ++k) {
    sim.advance_to(t_start + static_cast<double>(k) * spec.sample_every / rate);
    const CollisionTotals b = sim.totals();
    const IntervalAverages avg = interval_averages(sim, a, b);
    const double dt = b.time - a.time;
    const StripFields strips = measure_strips(sim, edges);
    f.wall_p.push_back(avg.walls.pressure);
    f.wall_tau.push_back(avg.walls.shear);
    f.tau_top.push_back(-s * (b.top_x - a.top_x) / (L * dt));
    f.tau_bottom.push_back(s * (b.bottom_x - a.bottom_x) / (L * dt));
    const auto all = static_cast<double>(b.collisions - a.collisions);
    const auto wall = static_cast<double>(b.wall_collisions - a.wall_collisions);
    f.rate.push_back(all / (n * dt));
    const double per_disk = (2.0 * (all - wall) + wall) / (n * dt);
    f.free_time.push_back(per_disk > 0.0 ? 1.0 / per_disk : 0.0);
    f.tc_share.push_back(avg.tc_elastic_fraction);
    f.sliding_share.push_back(all > 0.0 ? static_cast<double>(b.sliding - a.sliding) / all : 0.0);
    double pc = 0.0, tc = 0.0, phic = 0.0, phi_sum = 0.0, t_sum = 0.0, tau_sum = 0.0;
    for (std::size_t j = 0; j < bins; ++j) {
      const double norm = 1.0 / (L * dy * dt);
      const double sxy = strips.kinetic_xy[j] + (b.strip_xy[j] - a.strip_xy[j]) * norm;
      const double syy = strips.kinetic_yy[j] + (b.strip_yy[j] - a.strip_yy[j]) * norm;
      f.phi[j].push_back(strips.phi[j]);
      f.u[j].push_back(strips.u[j]);
      f.temp[j].push_back(strips.temperature[j]);
      f.tau[j].push_back(-s * sxy);
      f.tau_kin[j].push_back(-s * strips.kinetic_xy[j]);
      f.p[j].push_back(syy);
      phi_sum += strips.phi[j];
      t_sum += strips.temperature[j];
      tau_sum += -s * sxy;
      if (j >= bins / 3 && j < 2 * bins / 3) {
        pc += syy;
        tc += -s * sxy;
        phic += strips.phi[j];
      }
    }
    // NOLINTNEXTLINE(bugprone-integer-division): bins is a multiple of 3 (validate)
    const double third = static_cast<double>(bins / 3), nbins = static_cast<double>(bins);
    f.central_p.push_back(pc / third);
    f.central_tau.push_back(tc / third);
    f.central_phi.push_back(phic / third);
    f.phi_g.push_back(phi_sum / nbins);
    f.temperature.push_back(t_sum / nbins);
    f.bulk_tau.push_back(tau_sum / nbins);
    a = b;
    if (spec.progress) spec.progress(static_cast<double>(k) / static_cast<double>(samples));
  }
  sim.set_stress_strips({});
  auto ratio = [](double t, double p) { return t / p; };
  nlohmann::json out;
  out["walls"]["P"] = to_json(block_average(f.wall_p, nb));
  out["walls"]["tau"] = to_json(block_average(f.wall_tau, nb));
  out["walls"]["mu"] = to_json(block_ratio(f.wall_tau, f.wall_p, nb, ratio));
  out["walls"]["tau_top"] = to_json(block_average(f.tau_top, nb));
  out["walls"]["tau_bottom"] = to_json(block_average(f.tau_bottom, nb));
  out["central"]["P"] = to_json(block_average(f.central_p, nb));
  out["central"]["tau"] = to_json(block_average(f.central_tau, nb));
  out["central"]["mu"] = to_json(block_ratio(f.central_tau, f.central_p, nb, ratio));
  out["central"]["phi"] = to_json(block_average(f.central_phi, nb));
  out["global"]["phi_G"] = to_json(block_average(f.phi_g, nb));
  out["global"]["T"] = to_json(block_average(f.temperature, nb));
  out["global"]["sigma_xy_bulk"] = to_json(block_average(f.bulk_tau, nb));
  out["profiles"] = profile_json(cell, edges,
                                 {{"phi", &f.phi},
                                  {"u", &f.u},
                                  {"T", &f.temp},
                                  {"tau", &f.tau},
                                  {"P", &f.p},
                                  {"tau_kinetic", &f.tau_kin}},
                                 nb);
  out["collision_rate"] = to_json(block_average(f.rate, nb));
  out["mean_free_time"] = to_json(block_average(f.free_time, nb));
  out["tc_fraction"] = to_json(block_average(f.tc_share, nb));
  out["sliding_fraction"] = to_json(block_average(f.sliding_share, nb));
  out["collisions"] = sim.collisions() - c_start;
  out["strain"] = spec.strain;
  out["samples"] = samples;
  out["bins"] = bins;
  out["max_overlap"] = sim.max_overlap();
  out["wall_speed"] = sim.walls().top_vx;
  out["shear_rate"] = rate;
  out["cell"] = {{"N", sim.flowing_count()}, {"L", L}, {"H", H}, {"W", cell.wall_thickness}};
  return out;
}

}  // namespace granflow::eddm
