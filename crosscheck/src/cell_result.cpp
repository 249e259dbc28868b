// The typed result of parts 2 and 3 and its one JSON form (cell_result.hpp), written and
// read only here.
#include "granflow/crosscheck/cell_result.hpp"

#include "granflow/geometry/statistics.hpp"

namespace granflow::crosscheck {

namespace {

using json = nlohmann::json;

RelativeErrors relative_from_json(const JsonReader& j) {
  return {j["P"].number(), j["mu"].number(), j["T"].number(), j["mu_c"].number()};
}

/// A member that documents before the per-rung references lack: false when absent.
bool flag_or_false(const JsonReader& j, const char* key) {
  return j.has(key) ? j[key].boolean() : false;
}

}  // namespace

// --- writing ---------------------------------------------------------------------------

json to_json(const CellPartSpec& s) {
  return {{"N", s.N},
          {"L", s.L},
          {"W", s.W},
          {"diameters", s.diameters},
          {"phi_G", s.phi_G},
          {"restitution", s.restitution},
          {"frictions", s.frictions},
          {"kt_ratio", s.kt_ratio},
          {"tangential_restitution", s.tangential_restitution},
          {"stiffness", s.stiffness},
          {"match_tc_per_rung", s.match_tc_per_rung},
          {"tc_friction", s.tc_friction},
          {"equilibrate", s.equilibrate},
          {"strain", s.strain},
          {"discard", s.discard},
          {"sample_every", s.sample_every},
          {"blocks", s.blocks},
          {"seed", s.seed}};
}

json to_json(const HardReference& h) {
  if (h.collapsed()) return {{"collapsed", true}, {"message", h.message}};
  json out = eddm::to_json(*h.result);
  out["collapsed"] = false;
  return out;
}

json to_json(const TcCheck& c) {
  json out = {{"tc", c.tc}, {"strain", c.strain}, {"collapsed", c.collapsed}};
  if (c.collapsed) {
    out["message"] = c.message;
  } else {
    out["walls"] = to_json(c.walls);
    out["global"] = to_json(c.global);
    out["collision_rate"] = to_json(c.collision_rate);
    out["tc_fraction"] = to_json(c.tc_fraction);
  }
  return out;
}

json to_json(const HardRung& h) {
  json out = h.collapsed() ? json::object() : eddm::to_json(*h.result);
  out["tc"] = h.tc;
  out["tc_stiffness"] = h.tc_stiffness;
  out["discard"] = h.discard;
  out["collapsed"] = h.collapsed();
  if (h.collapsed()) out["message"] = h.message;
  return out;
}

json to_json(const RelativeErrors& e) {
  return {{"P", e.P}, {"mu", e.mu}, {"T", e.T}, {"mu_c", e.mu_c}};
}

json to_json(const Rung& r) {
  json out;
  out["S"] = r.S;
  out["kn"] = r.kn;
  out["dt"] = r.dt;
  out["collision_time"] = r.collision_time;
  out["steps"] = r.steps;
  const json steady = to_json(r.steady);
  for (const char* section : {"walls", "central", "global", "profiles"})
    out[section] = steady[section];
  out["contact_duration"] = r.contact_duration;
  out["overlap"] = {{"mean", r.overlap_mean}, {"max", r.overlap_max}};
  out["reference"] = r.reference;
  out["errors"] = to_json(r.errors);
  out["errors_sem"] = to_json(r.errors_sem);
  out["profile_deviation"] = {
      {"phi", r.profile_deviation.phi}, {"u", r.profile_deviation.u}, {"T", r.profile_deviation.T}};
  out["indicators"] = {
      {"Z", r.indicators.Z},
      {"contact_over_free_time", r.indicators.contact_over_free_time},
      {"collision_time_over_free_time", r.indicators.collision_time_over_free_time}};
  out["agrees"] = r.agrees;
  if (r.agrees_2sem) out["agrees_2sem"] = *r.agrees_2sem;
  if (r.single) {
    out["errors_single"] = to_json(r.single->errors);
    out["errors_sem_single"] = to_json(r.single->errors_sem);
    out["agrees_single"] = r.single->agrees;
  }
  if (r.hard_rung) out["hard_rung"] = to_json(*r.hard_rung);
  return out;
}

json to_json(const CrosscheckCase& c) {
  json out;
  out["phi_target"] = c.phi_target;
  out["friction"] = c.friction;
  out["tc_stiffness"] = c.tc_stiffness;
  out["match_tc_per_rung"] = c.match_tc_per_rung;
  out["ladder"] = json::array();
  for (const Rung& r : c.ladder) out["ladder"].push_back(to_json(r));
  out["start"] = {{"phi_G", c.start.phi_G},
                  {"H", c.start.H},
                  {"N", c.start.N},
                  {"L", c.start.L},
                  {"min_gap", c.start.min_gap}};
  out["tc"] = c.tc;
  out["hard"] = to_json(c.hard);
  if (c.hard_tc_check) out["hard_tc_check"] = to_json(*c.hard_tc_check);
  return out;
}

json to_json(const CellPart& p) {
  json out;
  out["part"] = p.part;
  out["title"] = p.title;
  out["spec"] = to_json(p.spec);
  out["cases"] = json::array();
  for (const CrosscheckCase& c : p.cases) out["cases"].push_back(to_json(c));
  return out;
}

// --- reading ---------------------------------------------------------------------------

CellPartSpec cell_part_spec_from_json(const JsonReader& j) {
  CellPartSpec s;
  s.N = j["N"].count();
  s.L = j["L"].number();
  s.W = j["W"].number();
  s.diameters = j["diameters"].text();
  s.phi_G = j["phi_G"].numbers();
  s.restitution = j["restitution"].number();
  s.frictions = j["frictions"].numbers();
  s.kt_ratio = j["kt_ratio"].number();
  s.tangential_restitution = j["tangential_restitution"].number();
  s.stiffness = j["stiffness"].numbers();
  s.match_tc_per_rung = flag_or_false(j, "match_tc_per_rung");
  s.tc_friction = flag_or_false(j, "tc_friction");
  s.equilibrate = j["equilibrate"].number();
  s.strain = j["strain"].number();
  s.discard = j["discard"].number();
  s.sample_every = j["sample_every"].number();
  s.blocks = j["blocks"].count();
  s.seed = j["seed"].count();
  return s;
}

HardReference hard_reference_from_json(const JsonReader& j) {
  HardReference h;
  if (flag_or_false(j, "collapsed"))
    h.message = j["message"].text();
  else
    h.result = eddm::hard_shear_result_from_json(j);
  return h;
}

TcCheck tc_check_from_json(const JsonReader& j) {
  TcCheck c;
  c.tc = j["tc"].number();
  c.strain = j["strain"].number();
  c.collapsed = j["collapsed"].boolean();
  if (c.collapsed) {
    c.message = j["message"].text();
  } else {
    c.walls = steady_walls_from_json(j["walls"]);
    c.global = steady_global_from_json(j["global"]);
    c.collision_rate = mean_sem_from_json(j["collision_rate"]);
    c.tc_fraction = mean_sem_from_json(j["tc_fraction"]);
  }
  return c;
}

HardRung hard_rung_from_json(const JsonReader& j) {
  HardRung h;
  h.tc = j["tc"].number();
  h.tc_stiffness = j["tc_stiffness"].number();
  h.discard = j["discard"].number();
  if (j["collapsed"].boolean())
    h.message = j["message"].text();
  else
    h.result = eddm::hard_shear_result_from_json(j);
  return h;
}

Rung rung_from_json(const JsonReader& j) {
  Rung r;
  r.S = j["S"].number();
  r.kn = j["kn"].number();
  r.dt = j["dt"].number();
  r.collision_time = j["collision_time"].number();
  r.steps = j["steps"].count();
  r.steady = steady_shear_result_from_json(j);
  r.contact_duration = j["contact_duration"].number();
  const JsonReader overlap = j["overlap"];
  r.overlap_mean = overlap["mean"].number();
  r.overlap_max = overlap["max"].number();
  if (j.has("reference")) r.reference = j["reference"].text();
  r.errors = relative_from_json(j["errors"]);
  r.errors_sem = relative_from_json(j["errors_sem"]);
  const JsonReader pd = j["profile_deviation"];
  r.profile_deviation = {pd["phi"].number(), pd["u"].number(), pd["T"].number()};
  const JsonReader ind = j["indicators"];
  r.indicators = {ind["Z"].number(), ind["contact_over_free_time"].number(),
                  ind["collision_time_over_free_time"].number()};
  r.agrees = j["agrees"].boolean();
  if (j.has("agrees_2sem")) r.agrees_2sem = j["agrees_2sem"].boolean();
  if (j.has("errors_single"))
    r.single =
        SingleComparison{relative_from_json(j["errors_single"]),
                         relative_from_json(j["errors_sem_single"]), j["agrees_single"].boolean()};
  if (j.has("hard_rung")) r.hard_rung = hard_rung_from_json(j["hard_rung"]);
  return r;
}

CrosscheckCase crosscheck_case_from_json(const JsonReader& j) {
  CrosscheckCase c;
  c.phi_target = j["phi_target"].number();
  c.friction = j["friction"].number();
  c.tc_stiffness = j["tc_stiffness"].number();
  c.match_tc_per_rung = flag_or_false(j, "match_tc_per_rung");
  const JsonReader start = j["start"];
  c.start.phi_G = start["phi_G"].number();
  c.start.H = start["H"].number();
  c.start.N = start["N"].count();
  c.start.L = start["L"].number();
  c.start.min_gap = start["min_gap"].number();
  c.tc = j["tc"].number();
  c.hard = hard_reference_from_json(j["hard"]);
  if (!c.hard.collapsed()) c.hard_tc_check = tc_check_from_json(j["hard_tc_check"]);
  const JsonReader ladder = j["ladder"];
  for (std::size_t k = 0; k < ladder.size(); ++k) {
    c.ladder.push_back(rung_from_json(ladder[k]));
    // With per-rung references every rung is also compared with the single one.
    if (c.match_tc_per_rung && !c.ladder.back().single)
      ladder[k].fail("is missing", "/errors_single");
  }
  return c;
}

CellPart cell_part_from_json(const JsonReader& j) {
  CellPart p;
  p.part = static_cast<int>(j["part"].integer());
  if (p.part != 2 && p.part != 3) j["part"].fail("is not a sheared-cell part (2 or 3)");
  p.title = j["title"].text();
  p.spec = cell_part_spec_from_json(j["spec"]);
  const JsonReader cases = j["cases"];
  for (std::size_t k = 0; k < cases.size(); ++k)
    p.cases.push_back(crosscheck_case_from_json(cases[k]));
  return p;
}

CrosscheckCase crosscheck_case_from_json(const nlohmann::json& j, const std::string& source) {
  return crosscheck_case_from_json(JsonReader(j, source));
}

CellPart cell_part_from_json(const nlohmann::json& j, const std::string& source) {
  return cell_part_from_json(JsonReader(j, source));
}

}  // namespace granflow::crosscheck
