// Parts 2 and 3 of the stiff-limit crosscheck (the sheared cell), the part dispatch, the
// report of any set of parts and the conclusion.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "granflow/eddm/crosscheck.hpp"
#include "granflow/eddm/growth.hpp"
#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/sheared_cell.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/engine/damping.hpp"
#include "granflow/engine/measure.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/engine/statistics.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"

namespace granflow::eddm {
namespace {

constexpr double kTolerance = 0.01;  // "agrees within 1 %"

double mean_of(const nlohmann::json& j) { return j["mean"].get<double>(); }
double sem_of(const nlohmann::json& j) { return j["sem"].get<double>(); }

/// The soft material of a rung: the paper's contact law at k_n = S P d.
Material soft_material(const ShearedCrosscheckSpec& spec, double friction, double kn) {
  Material m;
  m.stiffness = kn;
  m.stiffness_ratio = spec.kt_ratio;
  m.restitution = spec.restitution;
  m.friction = friction;
  return m;
}

double beta0_of(const ShearedCrosscheckSpec& spec) {
  return std::isnan(spec.tangential_restitution)
             ? matched_tangential_restitution(spec.kt_ratio, spec.restitution)
             : spec.tangential_restitution;
}

/// The soft engine's mean-pair collision time at k_n = S P (the TC duration of eddm).
double soft_collision_time(const ShearedCrosscheckSpec& spec, double S, double P) {
  return ContactModel::make(soft_material(spec, 0.0, S * P)).collision_time;
}

void validate(const ShearedCrosscheckSpec& spec, const std::vector<double>& phis) {
  if (spec.count < 10) throw InputError("--cell-n: need at least 10 flowing disks");
  if (!(spec.length >= 6.0)) throw InputError("--cell-length: L must be at least 6 d");
  if (phis.empty()) throw InputError("--cell-phi: need at least one phi_G");
  for (double phi : phis)
    if (!(phi >= 0.5 && phi <= 0.82))
      throw InputError("--cell-phi: every phi_G must lie in [0.5, 0.82], got " +
                       std::to_string(phi));
  if (spec.frictions.empty()) throw InputError("--friction: need at least one mu_p");
  for (double mu : spec.frictions)
    if (!(mu >= 0.0 && mu <= 10.0)) throw InputError("--friction: every mu_p must lie in [0, 10]");
  if (!(spec.restitution > 0.0 && spec.restitution <= 1.0))
    throw InputError("--restitution: e_n must lie in (0, 1]");
  if (spec.stiffness.empty()) throw InputError("--cell-stiffness: need at least one S");
  for (double S : spec.stiffness)
    if (!(S >= 10.0 && std::isfinite(S)))
      throw InputError("--cell-stiffness: every S = k_n/(P d) must be finite and >= 10");
  if (!(spec.tc_stiffness == 0.0 || spec.tc_stiffness >= 10.0))
    throw InputError("--tc-stiffness: 0 (the largest S) or >= 10");
  if (!(spec.equilibrate > 0.0)) throw InputError("--equilibrate-strain must be positive");
  if (!(spec.strain > 0.0)) throw InputError("--cell-strain must be positive");
  if (!(spec.discard >= 0.0)) throw InputError("--discard must be >= 0");
  if (!(spec.sample_every > 0.0 && spec.sample_every * 2.0 <= spec.strain))
    throw InputError("--sample-every must be positive and leave at least two samples");
  if (spec.blocks < 2) throw InputError("--blocks: need at least 2");
  if (!(spec.max_collision_rate >= 0.0)) throw InputError("--max-collision-rate must be >= 0");
  const double beta0 = beta0_of(spec);
  if (!(beta0 >= -1.0 && beta0 <= 1.0))
    throw InputError("--tangential-restitution: beta_0 must lie in [-1, 1]");
}

/// The hard collision model of a case.
CollisionModel hard_model(const ShearedCrosscheckSpec& spec, double friction, double tc) {
  CollisionModel m;
  m.restitution = spec.restitution;
  m.friction = friction;
  m.tangential_restitution = friction > 0.0 ? beta0_of(spec) : -1.0;
  m.tc = tc;
  m.tc_friction = spec.tc_friction;
  return m;
}

/// Contact pairs (by ids) of the soft engine's last recorded step.
std::vector<std::uint64_t> contact_pairs(const granflow::Simulation& sim) {
  std::vector<std::uint64_t> out;
  const Particles& p = sim.particles();
  for (const ContactRecord& c : sim.contacts()) {
    const std::uint64_t a = p.id[c.i], b = p.id[c.j];
    out.push_back(std::min(a, b) << 32 | std::max(a, b));
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Steady shear of the soft engine measured like run_hard_shear: the wall stresses averaged
/// over every step (an instantaneous wall force of stiff disks is a few spikes), the profiles,
/// the central band and the coordination sampled every spec.sample_every, and the mean contact
/// duration by Little's law (mean number of contacts over the rate at which new ones appear,
/// from the contacts of the two steps ending each sample).
nlohmann::json soft_shear(granflow::Simulation& sim, const ShearedCrosscheckSpec& spec,
                          std::size_t bins) {
  const Cell& cell = sim.cell();
  const double rate = std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / cell.flow_height();
  const double per_strain = 1.0 / (rate * sim.dt());
  const auto skip = static_cast<std::uint64_t>(std::llround(spec.discard * per_strain));
  const auto every = std::max<std::uint64_t>(2, std::llround(spec.sample_every * per_strain));
  const auto samples = static_cast<std::size_t>(std::llround(spec.strain / spec.sample_every));
  const std::size_t nb = std::min(spec.blocks, samples);
  const double s = shear_sign(sim.walls());
  const std::vector<double> edges = flow_bins(cell, bins);
  const std::uint64_t start = sim.steps();
  sim.run(skip);
  std::vector<double> wall_p, wall_tau, cp, ctau, cphi, phi_g, temp, z;
  std::vector<std::vector<double>> phi(bins), u(bins), T(bins), tau(bins), P(bins);
  double contacts = 0.0, fresh = 0.0, overlap = 0.0, overlap_max = 0.0;
  for (std::size_t k = 0; k < samples; ++k) {
    double sum_p = 0.0, sum_tau = 0.0;
    for (std::uint64_t n = 0; n < every; ++n) {
      const bool record = n + 2 >= every;
      sim.record_contacts(record);
      sim.step();
      const WallStress w = wall_stress(sim);
      sum_p += w.pressure;
      sum_tau += w.shear;
      if (n + 2 == every) {
        const std::vector<std::uint64_t> before = contact_pairs(sim);
        sim.record_contacts(true);
        sim.step();
        const WallStress w2 = wall_stress(sim);
        sum_p += w2.pressure;
        sum_tau += w2.shear;
        const std::vector<std::uint64_t> after = contact_pairs(sim);
        contacts += static_cast<double>(after.size());
        for (std::uint64_t key : after)
          fresh += !std::binary_search(before.begin(), before.end(), key);
        break;
      }
    }
    sim.record_contacts(false);
    wall_p.push_back(sum_p / static_cast<double>(every));
    wall_tau.push_back(sum_tau / static_cast<double>(every));
    for (const ContactRecord& c : sim.contacts()) {
      overlap += c.overlap;
      overlap_max = std::max(overlap_max, c.overlap);
    }
    const StripFields f = measure_strips(sim, edges);
    const StripFields c = measure_strips(sim, central_band(cell));
    cp.push_back(c.sigma_yy(0));
    ctau.push_back(-s * c.sigma_xy(0));
    cphi.push_back(c.phi[0]);
    double phi_sum = 0.0, t_sum = 0.0;
    for (std::size_t j = 0; j < bins; ++j) {
      phi[j].push_back(f.phi[j]);
      u[j].push_back(f.u[j]);
      T[j].push_back(f.temperature[j]);
      tau[j].push_back(-s * f.sigma_xy(j));
      P[j].push_back(f.sigma_yy(j));
      phi_sum += f.phi[j];
      t_sum += f.temperature[j];
    }
    phi_g.push_back(phi_sum / static_cast<double>(bins));
    temp.push_back(t_sum / static_cast<double>(bins));
    z.push_back(mean_coordination(sim));
  }
  auto ratio = [](double a, double b) { return a / b; };
  nlohmann::json out;
  out["walls"] = {{"P", to_json(block_average(wall_p, nb))},
                  {"tau", to_json(block_average(wall_tau, nb))},
                  {"mu", to_json(block_ratio(wall_tau, wall_p, nb, ratio))}};
  out["central"] = {{"P", to_json(block_average(cp, nb))},
                    {"tau", to_json(block_average(ctau, nb))},
                    {"mu", to_json(block_ratio(ctau, cp, nb, ratio))},
                    {"phi", to_json(block_average(cphi, nb))}};
  out["global"] = {{"phi_G", to_json(block_average(phi_g, nb))},
                   {"T", to_json(block_average(temp, nb))},
                   {"Z", to_json(block_average(z, nb))}};
  out["profiles"] = profile_json(
      cell, edges, {{"phi", &phi}, {"u", &u}, {"T", &T}, {"tau", &tau}, {"P", &P}}, nb);
  out["steps"] = sim.steps() - start;
  out["contact_duration"] = fresh > 0.0 ? contacts * sim.dt() / fresh : 0.0;
  out["overlap"] = {{"mean", contacts > 0.0 ? overlap / contacts : 0.0}, {"max", overlap_max}};
  return out;
}

/// Relative difference (soft - hard) / hard and its standard error.
std::pair<double, double> relative(const nlohmann::json& soft, const nlohmann::json& hard) {
  const double h = mean_of(hard), d = (mean_of(soft) - h) / h;
  return {d, std::hypot(sem_of(soft), sem_of(hard)) / std::abs(h)};
}

/// Largest deviations of the soft profiles from the hard ones (same bins).
nlohmann::json profile_deviation(const nlohmann::json& soft, const nlohmann::json& hard,
                                 double wall_speed) {
  const auto& sp = soft["profiles"];
  const auto& hp = hard["profiles"];
  double dphi = 0.0, du = 0.0, dt2 = 0.0;
  const std::size_t n = hp["phi"]["mean"].size();
  for (std::size_t k = 0; k < n; ++k) {
    dphi = std::max(
        dphi, std::abs(sp["phi"]["mean"][k].get<double>() - hp["phi"]["mean"][k].get<double>()));
    du =
        std::max(du, std::abs(sp["u"]["mean"][k].get<double>() - hp["u"]["mean"][k].get<double>()));
    const double th = hp["T"]["mean"][k].get<double>();
    const double rel = th > 0.0 ? sp["T"]["mean"][k].get<double>() / th - 1.0 : 0.0;
    dt2 += rel * rel / static_cast<double>(n);
  }
  return {{"phi", dphi}, {"u", du / std::abs(wall_speed)}, {"T", std::sqrt(dt2)}};
}

/// Relative errors of the soft rung \a soft against the hard run \a hard: errors, errors_sem
/// and the agreement flags (point estimates; 1 % not excluded at two standard errors).
struct Comparison {
  nlohmann::json errors, errors_sem;
  bool agrees = false, agrees_2sem = false;
};
Comparison compare(const nlohmann::json& soft, const nlohmann::json& hard) {
  const auto [eP, sP] = relative(soft["walls"]["P"], hard["walls"]["P"]);
  const auto [eM, sM] = relative(soft["walls"]["mu"], hard["walls"]["mu"]);
  const auto [eT, sT] = relative(soft["global"]["T"], hard["global"]["T"]);
  const auto [eC, sC] = relative(soft["central"]["mu"], hard["central"]["mu"]);
  Comparison c;
  c.errors = {{"P", eP}, {"mu", eM}, {"T", eT}, {"mu_c", eC}};
  c.errors_sem = {{"P", sP}, {"mu", sM}, {"T", sT}, {"mu_c", sC}};
  c.agrees = std::abs(eP) <= kTolerance && std::abs(eM) <= kTolerance;
  c.agrees_2sem = std::abs(eP) <= kTolerance + 2.0 * sP && std::abs(eM) <= kTolerance + 2.0 * sM;
  return c;
}

/// One rung: the soft engine at S from the common start, k_n = S P with P the wall pressure
/// of the single reference \a hard; compared with \a own (the eddm run at the rung's own
/// t_c, hard_rung) when that did not collapse, else with \a hard.
nlohmann::json soft_rung(const ShearedCrosscheckSpec& spec, const Configuration& start,
                         double friction, double S, const nlohmann::json& hard,
                         const nlohmann::json* own) {
  const double P = mean_of(hard["walls"]["P"]);
  const Material m = soft_material(spec, friction, S * P);
  SimulationOptions options;
  options.max_overlap = 0.5;  // S = 1e2 overlaps by ~1 % on average, far more in fast impacts
  granflow::Simulation sim(start, ContactModel::make(m), options);
  const nlohmann::json soft = soft_shear(sim, spec, hard["bins"].get<std::size_t>());
  nlohmann::json r;
  r["S"] = S;
  r["kn"] = m.stiffness;
  r["dt"] = sim.dt();
  r["collision_time"] = sim.model().collision_time;
  r["steps"] = soft["steps"];
  r["walls"] = soft["walls"];
  r["central"] = soft["central"];
  r["global"] = soft["global"];
  r["profiles"] = soft["profiles"];
  r["contact_duration"] = soft["contact_duration"];
  r["overlap"] = soft["overlap"];
  const bool matched = own != nullptr && !(*own)["collapsed"].get<bool>();
  const nlohmann::json& ref = matched ? *own : hard;
  r["reference"] = own == nullptr ? "single" : matched ? "own_tc" : "single (own collapsed)";
  const Comparison mine = compare(soft, ref), single = compare(soft, hard);
  r["errors"] = mine.errors;
  r["errors_sem"] = mine.errors_sem;
  r["profile_deviation"] = profile_deviation(soft, ref, ref["wall_speed"].get<double>());
  const double free_time = mean_of(ref["mean_free_time"]);
  r["indicators"] = {{"Z", mean_of(soft["global"]["Z"])},
                     {"contact_over_free_time", soft["contact_duration"].get<double>() / free_time},
                     {"collision_time_over_free_time", sim.model().collision_time / free_time}};
  // A rung whose own reference collapsed has no hard limit to agree with.
  const bool comparable = own == nullptr || matched;
  r["agrees"] = comparable && mine.agrees;
  r["agrees_2sem"] = comparable && mine.agrees_2sem;
  r["errors_single"] = single.errors;
  r["errors_sem_single"] = single.errors_sem;
  r["agrees_single"] = single.agrees;
  if (own != nullptr) r["hard_rung"] = *own;
  return r;
}

/// The rung's own hard reference: eddm from the common start with t_c = \a tc (the rung's
/// soft collision time), run for spec.discard strain (the soft engine's, as the start was
/// equilibrated at another t_c), then measured like the single reference. A collision rate
/// beyond \a max_rate (20 times the single reference's) counts as collapse.
nlohmann::json hard_rung(const ShearedCrosscheckSpec& spec, const Configuration& start,
                         double friction, double S, double tc, const Options& options,
                         const HardShearSpec& hs, double max_rate) {
  nlohmann::json out = {{"tc", tc}, {"tc_stiffness", S}, {"discard", spec.discard}};
  Options guarded = options;
  guarded.max_collision_rate =
      options.max_collision_rate > 0.0 ? std::min(max_rate, options.max_collision_rate) : max_rate;
  try {
    Simulation sim(start, hard_model(spec, friction, tc), guarded);
    const double rate =
        std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / sim.cell().flow_height();
    if (spec.discard > 0.0) sim.advance_to(sim.time() + spec.discard / rate);
    nlohmann::json h = run_hard_shear(sim, hs);
    for (auto it = out.begin(); it != out.end(); ++it) h[it.key()] = it.value();
    h["collapsed"] = false;
    return h;
  } catch (const RunError& e) {
    out["collapsed"] = true;
    out["message"] = e.what();
    return out;
  }
}

/// The strain-averaged wall pressure of eddm over the next \a strain.
double hard_pressure(Simulation& sim, double strain) {
  const double rate =
      std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / sim.cell().flow_height();
  const CollisionTotals a = sim.totals();
  sim.advance_to(sim.time() + strain / rate);
  return interval_averages(sim, a, sim.totals()).walls.pressure;
}

nlohmann::json run_case(const ShearedCrosscheckSpec& spec, double phi, double friction,
                        const std::function<void(double)>& progress) {
  WallCellSpec cell;
  cell.flowing = spec.count;
  cell.length = spec.length;
  cell.wall_thickness = spec.wall_thickness;
  cell.diameters = spec.diameters;
  cell.seed = spec.seed;
  Configuration grown = grow_wall_cell(cell, phi);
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
  nlohmann::json c;
  c["phi_target"] = phi;
  c["friction"] = friction;
  c["tc_stiffness"] = S_tc;
  c["match_tc_per_rung"] = spec.match_tc_per_rung;
  c["ladder"] = nlohmann::json::array();
  // A hard reference that collapses (the guard's RunError) leaves the case without a ladder:
  // there is no hard limit to compare with.
  auto collapsed = [&](const RunError& e, const Configuration& at) {
    c["start"] = {{"phi_G", global_packing_fraction(at)},
                  {"H", H},
                  {"N", spec.count},
                  {"L", spec.length},
                  {"min_gap", min_surface_gap(at)}};
    c["tc"] = tc;
    c["hard"] = {{"collapsed", true}, {"message", e.what()}};
    if (progress) progress(1.0);
    return c;
  };
  Configuration start;
  try {
    Simulation eq(grown, hard_model(spec, friction, tc), options);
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
  c["start"] = {{"phi_G", global_packing_fraction(start)},
                {"H", H},
                {"N", spec.count},
                {"L", spec.length},
                {"min_gap", min_surface_gap(start)}};
  c["tc"] = tc;
  try {
    Simulation hard_sim(start, hard_model(spec, friction, tc), options);
    c["hard"] = run_hard_shear(hard_sim, hs);
    c["hard"]["collapsed"] = false;
  } catch (const RunError& e) {
    return collapsed(e, start);
  }
  // How much the hard reference depends on the TC duration: the same start with t_c / 10
  // over a tenth of the strain (at least 2). Where the collision rate and P still grow as t_c
  // shrinks, the disks cluster towards inelastic collapse and the hard limit is not binary.
  {
    Options guarded = options;
    const double rate_now = mean_of(c["hard"]["collision_rate"]);
    guarded.max_collision_rate = 20.0 * rate_now;  // a collapse shows as an exploding rate
    if (spec.max_collision_rate > 0.0)
      guarded.max_collision_rate = std::min(guarded.max_collision_rate, spec.max_collision_rate);
    HardShearSpec short_run = hs;
    short_run.strain = std::min(spec.strain, std::max(0.1 * spec.strain, 2.0));
    nlohmann::json check = {{"tc", tc / 10.0}, {"strain", short_run.strain}};
    try {
      Simulation sim(start, hard_model(spec, friction, tc / 10.0), guarded);
      const nlohmann::json h = run_hard_shear(sim, short_run);
      check["collapsed"] = false;
      check["walls"] = h["walls"];
      check["global"] = h["global"];
      check["collision_rate"] = h["collision_rate"];
      check["tc_fraction"] = h["tc_fraction"];
    } catch (const RunError& e) {
      check["collapsed"] = true;
      check["message"] = e.what();
    }
    c["hard_tc_check"] = check;
  }
  if (progress) progress(0.3);
  std::size_t done = 0;
  const double p_single = mean_of(c["hard"]["walls"]["P"]);
  const double max_rate = 20.0 * mean_of(c["hard"]["collision_rate"]);
  for (double S : spec.stiffness) {
    nlohmann::json own;
    if (spec.match_tc_per_rung)
      own = hard_rung(spec, start, friction, S, soft_collision_time(spec, S, p_single), options, hs,
                      max_rate);
    c["ladder"].push_back(
        soft_rung(spec, start, friction, S, c["hard"], spec.match_tc_per_rung ? &own : nullptr));
    if (progress)
      progress(0.3 +
               0.7 * static_cast<double>(++done) / static_cast<double>(spec.stiffness.size()));
  }
  return c;
}

nlohmann::json run_cell_part(int part, const ShearedCrosscheckSpec& spec) {
  std::vector<double> phis = spec.packing_fractions;
  if (phis.empty()) phis = part == 2 ? std::vector<double>{0.72} : std::vector<double>{0.78, 0.79};
  validate(spec, phis);
  nlohmann::json out;
  out["part"] = part;
  out["title"] =
      part == 2 ? "The sheared cell where collisions are binary" : "Towards the paper's densities";
  std::vector<double> ladder = spec.stiffness;
  std::sort(ladder.begin(), ladder.end());
  out["spec"] = {{"N", spec.count},
                 {"L", spec.length},
                 {"W", spec.wall_thickness},
                 {"diameters", spec.diameters.to_string()},
                 {"phi_G", phis},
                 {"restitution", spec.restitution},
                 {"frictions", spec.frictions},
                 {"kt_ratio", spec.kt_ratio},
                 {"tangential_restitution", beta0_of(spec)},
                 {"stiffness", ladder},
                 {"match_tc_per_rung", spec.match_tc_per_rung},
                 {"tc_friction", spec.tc_friction},
                 {"equilibrate", spec.equilibrate},
                 {"strain", spec.strain},
                 {"discard", spec.discard},
                 {"sample_every", spec.sample_every},
                 {"blocks", spec.blocks},
                 {"seed", spec.seed}};
  ShearedCrosscheckSpec sorted = spec;
  sorted.stiffness = ladder;
  out["cases"] = nlohmann::json::array();
  const double total = static_cast<double>(phis.size() * spec.frictions.size());
  double done = 0.0;
  for (double phi : phis)
    for (double mu : spec.frictions) {
      auto progress = [&](double f) {
        if (spec.progress) spec.progress((done + f) / total);
      };
      out["cases"].push_back(run_case(sorted, phi, mu, progress));
      done += 1.0;
    }
  return out;
}

std::string format(const char* fmt, auto... args) {
  char line[1024];
  std::snprintf(line, sizeof line, fmt, args...);
  return line;
}

std::string percent(double v) { return format("%+.2f %%", 100.0 * v); }

/// Smallest S from which on every rung agrees (null if none), by the flag \a key.
nlohmann::json smallest_agreeing(const nlohmann::json& ladder, const char* key = "agrees") {
  nlohmann::json best = nullptr;
  for (auto it = ladder.rbegin(); it != ladder.rend(); ++it) {
    if (!it->contains(key) || !(*it)[key].get<bool>()) break;
    best = (*it)["S"];
  }
  return best;
}

std::string cell_markdown(const nlohmann::json& part) {
  const auto& sp = part["spec"];
  std::string md = format("## Part %d: %s\n\n", part["part"].get<int>(),
                          part["title"].get<std::string>().c_str());
  md += format(
      "Walled cell N = %zu, L = %g, W = %g, diameters %s, e_n = %g, k_t/k_n = %g, Walton "
      "beta_0 = %.4f (matched: docs/crosscheck.md), eddm's TC collisions %s; constant volume, "
      "|gamma_w| = 2 U_w / H = 1; "
      "eddm equilibrated %g strain from the grown cell, then both engines from that start, the "
      "soft one discarding %g strain, both measuring %g strain. S = k_n / (P d), P the hard wall "
      "pressure. Errors are (soft - hard) / hard with their standard errors; the profile columns "
      "are max |d phi|, max |d u| / U_w and the rms relative deviation of T over the bins.\n\n",
      sp["N"].get<std::size_t>(), sp["L"].get<double>(), sp["W"].get<double>(),
      sp["diameters"].get<std::string>().c_str(), sp["restitution"].get<double>(),
      sp["kt_ratio"].get<double>(), sp["tangential_restitution"].get<double>(),
      sp.value("tc_friction", false) ? "keep Walton's friction" : "smooth",
      sp["equilibrate"].get<double>(), sp["discard"].get<double>(), sp["strain"].get<double>());
  for (const auto& c : part["cases"]) {
    const auto& h = c["hard"];
    if (h.value("collapsed", false)) {
      md += format(
          "### phi_G = %.4f (target %g), mu_p = %g\n\nH = %.3f d. Hard disks (eddm, TC t_c = "
          "%.3g, TC collisions %s): the reference collapsed (%s); no hard limit, no ladder.\n\n",
          c["start"]["phi_G"].get<double>(), c["phi_target"].get<double>(),
          c["friction"].get<double>(), c["start"]["H"].get<double>(), c["tc"].get<double>(),
          sp.value("tc_friction", false) ? "with friction" : "smooth",
          h["message"].get<std::string>().c_str());
      continue;
    }
    md += format(
        "### phi_G = %.4f (target %g), mu_p = %g\n\nH = %.3f d. Hard disks (eddm, TC t_c = %.3g "
        "= soft t_c at S = %g): P = %.4g +- %.2g, mu = %.4f +- %.4f, T = %.4g +- %.2g, mu_c = "
        "%.4f +- %.4f, wall tau top/bottom %.4g / %.4g, bulk sigma_xy %.4g; collision rate %.4g "
        "per disk, mean free time t_f = %.3g, TC fraction %.2e, sliding fraction %.3f.\n\n",
        mean_of(h["global"]["phi_G"]), c["phi_target"].get<double>(), c["friction"].get<double>(),
        c["start"]["H"].get<double>(), c["tc"].get<double>(), c["tc_stiffness"].get<double>(),
        mean_of(h["walls"]["P"]), sem_of(h["walls"]["P"]), mean_of(h["walls"]["mu"]),
        sem_of(h["walls"]["mu"]), mean_of(h["global"]["T"]), sem_of(h["global"]["T"]),
        mean_of(h["central"]["mu"]), sem_of(h["central"]["mu"]), mean_of(h["walls"]["tau_top"]),
        mean_of(h["walls"]["tau_bottom"]), mean_of(h["global"]["sigma_xy_bulk"]),
        mean_of(h["collision_rate"]), mean_of(h["mean_free_time"]), mean_of(h["tc_fraction"]),
        mean_of(h["sliding_fraction"]));
    const auto& hc = c["hard_tc_check"];
    if (hc["collapsed"].get<bool>())
      md += format(
          "With t_c / 10 (%.3g): collapse, the collision rate exceeded 20 times the "
          "one above (%s).\n\n",
          hc["tc"].get<double>(), hc["message"].get<std::string>().c_str());
    else
      md += format(
          "With t_c / 10 (%.3g, %g strain): P = %.4g +- %.2g, mu = %.4f +- %.4f, collision rate "
          "%.4g, TC fraction %.2e.\n\n",
          hc["tc"].get<double>(), hc["strain"].get<double>(), mean_of(hc["walls"]["P"]),
          sem_of(hc["walls"]["P"]), mean_of(hc["walls"]["mu"]), sem_of(hc["walls"]["mu"]),
          mean_of(hc["collision_rate"]), mean_of(hc["tc_fraction"]));
    const bool per_rung = c.value("match_tc_per_rung", false);
    if (per_rung)
      md +=
          "Each row is compared with its own reference (column `reference`): eddm from the "
          "same start with t_c = that rung's soft collision time (k_n = S P, P the hard P "
          "above), run " +
          format("%g strain before measuring %g strain; its P, mu and TC fraction are shown. ",
                 sp["discard"].get<double>(), sp["strain"].get<double>()) +
          "`vs single` gives the errors against the single reference above. `within 1 %`: "
          "|err P| and |err mu| <= 1 % (point estimates) / <= 1 % + 2 sem.\n\n";
    md += per_rung
              ? "| S | k_n | reference: t_c, P, mu, TC frac. | P | err P | mu | err mu | T err "
                "| mu_c err | phi / u / T profiles | Z | t_contact / t_f | vs single: err P "
                "/ err mu | within 1 % |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
                "---|---|\n"
              : "| S | k_n | reference | P | err P | mu | err mu | T err | mu_c err | phi / "
                "u / T profiles | Z | t_contact / t_f | within 1 % |\n|---|---|---|---|---|"
                "---|---|---|---|---|---|---|---|\n";
    for (const auto& r : c["ladder"]) {
      const auto& e = r["errors"];
      const auto& es = r["errors_sem"];
      const auto& pd = r["profile_deviation"];
      std::string ref = "single";
      if (r.contains("hard_rung")) {
        const auto& o = r["hard_rung"];
        ref = o["collapsed"].get<bool>()
                  ? format("own t_c = %.3g: guard (rate > 20x), vs single", o["tc"].get<double>())
                  : format("own t_c = %.3g: %.4g, %.4f, %.2f", o["tc"].get<double>(),
                           mean_of(o["walls"]["P"]), mean_of(o["walls"]["mu"]),
                           mean_of(o["tc_fraction"]));
      }
      const std::string agree =
          std::string(r["agrees"].get<bool>() ? "yes" : "no") + " / " +
          (r.contains("agrees_2sem") ? (r["agrees_2sem"].get<bool>() ? "yes" : "no") : "-");
      std::string vs_single;
      if (per_rung)
        vs_single = " " + percent(r["errors_single"]["P"].get<double>()) + " / " +
                    percent(r["errors_single"]["mu"].get<double>()) + " |";
      md += format(
          "| %.0e | %.3g | %s | %.4g | %s +- %.2f | %.4f | %s +- %.2f | %s | %s | %.3f / %.3f / "
          "%.3f | %.3f | %.3g |%s %s |\n",
          r["S"].get<double>(), r["kn"].get<double>(), ref.c_str(), mean_of(r["walls"]["P"]),
          percent(e["P"].get<double>()).c_str(), 100.0 * es["P"].get<double>(),
          mean_of(r["walls"]["mu"]), percent(e["mu"].get<double>()).c_str(),
          100.0 * es["mu"].get<double>(), percent(e["T"].get<double>()).c_str(),
          percent(e["mu_c"].get<double>()).c_str(), pd["phi"].get<double>(), pd["u"].get<double>(),
          pd["T"].get<double>(), r["indicators"]["Z"].get<double>(),
          r["indicators"]["contact_over_free_time"].get<double>(), vs_single.c_str(),
          agree.c_str());
    }
    const nlohmann::json s = smallest_agreeing(c["ladder"]);
    const nlohmann::json s2 = smallest_agreeing(c["ladder"], "agrees_2sem");
    md += s.is_null()
              ? "\nNo stiffness of the ladder agrees within 1 % (wall P and mu, point estimates)"
              : format("\nWall P and mu agree within 1 %% from S = %.0e on (point estimates)",
                       s.get<double>());
    md += s2.is_null() ? "; none within 1 % + 2 sem.\n\n"
                       : format("; within 1 %% + 2 sem from S = %.0e on.\n\n", s2.get<double>());
  }
  return md;
}

}  // namespace

double matched_tangential_restitution(double kt_ratio, double restitution) {
  if (!(kt_ratio > 0.0 && kt_ratio <= 10.0))
    throw InputError("--kt-ratio: k_t / k_n must lie in (0, 10]");
  const double duration = clipped_collision(damping_ratio_for_restitution(restitution)).duration;
  const double q = 0.5;  // I = q m r^2 for a disk
  return -std::cos(std::sqrt(kt_ratio * (1.0 + 1.0 / q)) * duration);
}

nlohmann::json run_crosscheck_part(int part, const CrosscheckSpec& gas,
                                   const ShearedCrosscheckSpec& cell) {
  if (part == 1) {
    nlohmann::json out;
    out["part"] = 1;
    out["title"] = "Elastic frictionless gas";
    out["gas"] = run_crosscheck(gas);
    return out;
  }
  if (part == 2 || part == 3) return run_cell_part(part, cell);
  throw InputError("--part: " + std::to_string(part) + " is not a part; allowed: 1, 2, 3");
}

nlohmann::json crosscheck_conclusion(const nlohmann::json& parts) {
  nlohmann::json out;
  out["tolerance"] = kTolerance;
  out["cases"] = nlohmann::json::array();
  out["part1"] = nlohmann::json::array();
  bool have2 = false;
  for (const auto& p : parts) have2 |= p["part"].get<int>() == 2;
  nlohmann::json overall = nullptr, overall2 = nullptr, overall_single = nullptr;
  bool none = false, none2 = false, none_single = false, any = false, per_rung = false;
  std::string detail;
  for (const auto& p : parts) {
    const int n = p["part"].get<int>();
    if (n == 1) {
      for (const auto& g : p["gas"]["parts"]) {
        nlohmann::json best = nullptr;
        const double zh = mean_of(g["Z_hard"]);
        const auto& ladder = g["ladder"];
        for (auto it = ladder.rbegin(); it != ladder.rend(); ++it) {
          if (std::abs(mean_of((*it)["Z"]) / zh - 1.0) > kTolerance) break;
          best = (*it)["S"];
        }
        out["part1"].push_back({{"phi", g["phi"]}, {"stiffness", best}});
      }
      continue;
    }
    for (const auto& c : p["cases"]) {
      const nlohmann::json s = smallest_agreeing(c["ladder"]);
      const nlohmann::json s2 = smallest_agreeing(c["ladder"], "agrees_2sem");
      const nlohmann::json s1 = smallest_agreeing(c["ladder"], "agrees_single");
      const bool own = c.value("match_tc_per_rung", false);
      if (c["hard"].value("collapsed", false)) {
        out["cases"].push_back({{"part", n},
                                {"phi_target", c["phi_target"]},
                                {"phi_G", c["start"]["phi_G"]},
                                {"friction", c["friction"]},
                                {"stiffness", nullptr},
                                {"stiffness_2sem", nullptr},
                                {"stiffness_single", nullptr},
                                {"reference", "collapsed"}});
        detail += format("; part %d, phi_G %.3f, mu_p %g: none (the hard reference collapses)", n,
                         c["start"]["phi_G"].get<double>(), c["friction"].get<double>());
        if (have2 && n != 2) continue;
        any = true;
        per_rung |= own;
        none = none2 = none_single = true;
        continue;
      }
      // How far the hard reference itself moves when its TC duration is divided by 10.
      const auto& hc = c["hard_tc_check"];
      const nlohmann::json shift =
          hc["collapsed"].get<bool>()
              ? nlohmann::json(nullptr)
              : nlohmann::json(mean_of(hc["walls"]["P"]) / mean_of(c["hard"]["walls"]["P"]) - 1.0);
      out["cases"].push_back({{"part", n},
                              {"phi_target", c["phi_target"]},
                              {"phi_G", c["hard"]["global"]["phi_G"]["mean"]},
                              {"friction", c["friction"]},
                              {"stiffness", s},
                              {"stiffness_2sem", s2},
                              {"stiffness_single", s1},
                              {"reference", own ? "own_tc" : "single"},
                              {"tc_fraction", c["hard"]["tc_fraction"]["mean"]},
                              {"hard_P_shift_tc_over_10", shift}});
      auto at = [](const nlohmann::json& v) {
        return v.is_null() ? std::string("none") : format("S = %.0e", v.get<double>());
      };
      std::string why;
      if (s.is_null() && !c["ladder"].empty()) {
        // What prevents agreement: the stiffest rung's errors against its reference.
        const auto& r = c["ladder"].back();
        why = format(" (at S = %.0e: P %s +- %.2f %%, mu %s +- %.2f %%", r["S"].get<double>(),
                     percent(r["errors"]["P"].get<double>()).c_str(),
                     100.0 * r["errors_sem"]["P"].get<double>(),
                     percent(r["errors"]["mu"].get<double>()).c_str(),
                     100.0 * r["errors_sem"]["mu"].get<double>());
        if (r.contains("hard_rung") && r["hard_rung"]["collapsed"].get<bool>())
          why += ", its own reference tripped the guard (rate > 20x: heating or collapse)";
        why += ")";
      }
      detail += format(
          "; part %d, phi_G %.3f, mu_p %g: %s%s, within 2 sem %s, vs the single reference %s (TC "
          "fraction %.2f, single hard P %s with t_c/10)",
          n, mean_of(c["hard"]["global"]["phi_G"]), c["friction"].get<double>(), at(s).c_str(),
          why.c_str(), at(s2).c_str(), at(s1).c_str(), mean_of(c["hard"]["tc_fraction"]),
          shift.is_null() ? "collapses" : percent(shift.get<double>()).c_str());
      if (have2 && n != 2) continue;
      any = true;
      per_rung |= own;
      auto fold = [](const nlohmann::json& v, nlohmann::json& worst, bool& missing) {
        if (v.is_null())
          missing = true;
        else if (worst.is_null() || v.get<double>() > worst.get<double>())
          worst = v;
      };
      fold(s, overall, none);
      fold(s2, overall2, none2);
      fold(s1, overall_single, none_single);
    }
  }
  if (none) overall = nullptr;
  if (none2) overall2 = nullptr;
  if (none_single) overall_single = nullptr;
  out["stiffness"] = overall;
  out["stiffness_2sem"] = overall2;
  out["stiffness_single"] = overall_single;
  const std::string cases = have2 ? "part-2" : "part-3";
  // How errors are treated, said in the line itself.
  const std::string rule =
      std::string(per_rung ? " (each rung against eddm at its own t_c" : " (against one eddm run") +
      "; agreement: |err P| and |err mu| <= 1 % as point estimates; with the standard errors: "
      "<= 1 % + 2 sem, i.e. 1 % not excluded at two sem";
  const std::string with_sem =
      overall2.is_null()
          ? "; with the standard errors: none in every " + cases + " case"
          : format("; with the standard errors from S = %.0e on", overall2.get<double>());
  std::string text;
  if (!any)
    text =
        "Conclusion: no sheared-cell part was run, so no stiffness for the rheology is "
        "established.";
  else if (overall.is_null())
    text =
        "Conclusion: no stiffness number of the ladder gives wall P and mu within 1 % of the "
        "hard limit in every " +
        cases + " case" + with_sem + rule + ")" + detail + ".";
  else
    text = format(
               "Conclusion: the soft engine's rheology (wall P and mu) agrees with the hard "
               "limit within 1 %% from S = k_n / (P d) = %.0e on, in every %s case",
               overall.get<double>(), cases.c_str()) +
           with_sem + rule + ")" + detail + ".";
  out["text"] = text;
  return out;
}

std::string crosscheck_markdown_parts(const nlohmann::json& parts) {
  std::vector<nlohmann::json> sorted(parts.begin(), parts.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return a["part"].template get<int>() < b["part"].template get<int>();
  });
  std::string md = "# Stiff-limit crosscheck: soft engine vs event-driven hard disks\n\n";
  for (const auto& p : sorted) {
    if (p["part"].get<int>() == 1) {
      std::string gas = crosscheck_markdown(p["gas"]);
      gas = gas.substr(gas.find('\n') + 1);  // the document title once
      std::string shifted;
      for (std::size_t at = 0; at < gas.size();) {
        const std::size_t end = std::min(gas.find('\n', at), gas.size());
        std::string line = gas.substr(at, end - at);
        if (line.rfind("## ", 0) == 0) line = "#" + line;
        shifted += line + "\n";
        at = end + 1;
      }
      md += "## Part 1: Elastic frictionless gas\n" + shifted;
    } else {
      md += cell_markdown(p);
    }
  }
  md += crosscheck_conclusion(nlohmann::json(sorted))["text"].get<std::string>() + "\n";
  return md;
}

}  // namespace granflow::eddm
