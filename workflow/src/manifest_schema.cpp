// The manifest schema: one row per key. docs/manifest.md is checked against this table.
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "granflow/crosscheck/crosscheck.hpp"
#include "granflow/engine/material.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/engine/reversal.hpp"
#include "granflow/workflow/manifest.hpp"

namespace granflow::workflow {
namespace {

/// A schema row whose range is the library's rule (field_rule.hpp): one table for both.
SchemaKey ranged(std::string pointer, std::string type, std::string unit, std::string fallback,
                 const FieldRule& rule, std::string doc) {
  SchemaKey key;
  key.pointer = std::move(pointer);
  key.type = std::move(type);
  key.unit = std::move(unit);
  key.fallback = std::move(fallback);
  key.min = rule.min;
  key.max = rule.max;
  key.min_exclusive = rule.min_exclusive;
  key.doc = std::move(doc);
  return key;
}
const FieldRule& material(const char* field) { return rule_of(material_rules(), field); }
const FieldRule& prepare(const char* field) { return rule_of(prepare_rules(), field); }
const FieldRule& shear(const char* field) { return rule_of(shear_rules(), field); }
const FieldRule& reversal(const char* field) { return rule_of(reversal_rules(), field); }
const FieldRule& gas(const char* field) {
  return rule_of(crosscheck::gas_crosscheck_rules(), field);
}
const FieldRule& cell(const char* field) {
  return rule_of(crosscheck::sheared_crosscheck_rules(), field);
}

/// The keys of one set of state points under \a at: /state_points, or a cell's own
/// (/cells/*/state_points, whose keys mean the same for that cell). One table for both.
std::vector<SchemaKey> state_point_keys(const std::string& at, bool cell) {
  constexpr double kBig = 1e300;
  // What a key of a cell's own set means: that of /state_points, for this cell.
  auto doc = [&](const std::string& key, const char* top) {
    return cell ? "as /state_points" + key + ", for this cell" : std::string(top);
  };
  // clang-format off
  return {
    {at, "object", "", "", -kBig, kBig, false, "", "", cell ? "this cell's own state points, instead of /state_points (same keys): cells of different heights at their own phi_G ranges, e.g. the paper's H1 and H2" : "the state points of every cell without its own (required with /cells unless every cell has /cells/*/state_points)"},
    {at + "/P_e", "array", "m_p gamma_w^2", "", 1, 64, false, "", "", doc("/P_e", "imposed wall stresses of the preparation, one state point each (1 to 64, increasing phi_G with P_e); with phi_G: the preparation pressure of each target (and the P of the stiffness number)")},
    ranged(at + "/P_e/*", "number", "m_p gamma_w^2", "", prepare("pressure"), "one imposed wall stress P_e > 0"),
    {at + "/phi_G", "array", "", "", 1, 64, false, "", "", doc("/phi_G", "target global packing fractions, one state point each: the preparation compresses under P_e (or /protocol/prepare_pressure), then moves the wall to the gap of this phi_G (within /protocol/phi_G_tolerance)")},
    ranged(at + "/phi_G/*", "number", "", "", prepare("target_phi"), "one target phi_G"),
    {at + "/steady_only", "object", "", "", -kBig, kBig, false, "", "", doc("/steady_only", "more state points, prepared and sheared steadily only (no reversals): their steady values enter mu(I), phi(I) and phi_G(I_G), not the tau laws; P_e and phi_G as above")},
    {at + "/steady_only/P_e", "array", "m_p gamma_w^2", "", 1, 64, false, "", "", doc("/steady_only/P_e", "imposed wall stresses of the steady-only state points (with phi_G: one per target)")},
    ranged(at + "/steady_only/P_e/*", "number", "m_p gamma_w^2", "", prepare("pressure"), "one imposed wall stress P_e > 0"),
    {at + "/steady_only/phi_G", "array", "", "", 1, 64, false, "", "", doc("/steady_only/phi_G", "target global packing fractions of the steady-only state points")},
    ranged(at + "/steady_only/phi_G/*", "number", "", "", prepare("target_phi"), "one target phi_G"),
  };
  // clang-format on
}

}  // namespace

const std::vector<SchemaKey>& manifest_schema() {
  // clang-format off
  static const std::vector<SchemaKey> schema = [] {
  constexpr double kBig = 1e300;
  std::vector<SchemaKey> keys = {
    {"/schema", "integer", "", "", 1, 1, false, "", "", "manifest schema version; this granflow reads 1", true},
    {"/study", "string", "", "", 0, kBig, false, "", "name", "study name: names work/<study>/ and reports/<study>/ ([A-Za-z0-9_.-], at most 64)", true},
    {"/title", "string", "", "\"\"", 0, kBig, false, "", "", "title of the report (does not affect any simulation)"},
    {"/description", "string", "", "\"\"", 0, kBig, false, "", "", "free text for the report (does not affect any simulation)"},
    {"/seed", "integer", "", "1", 0, 4294967295.0, false, "", "", "master seed: the placement seed of a cell and the replica seeds derive from it"},
    {"/cells", "array", "", "", 1, 16, false, "", "", "cell heights of the study (1 to 16); required unless the study is a /crosscheck only"},
    {"/cells/*", "object", "", "", -kBig, kBig, false, "", "", "one cell"},
    {"/cells/*/name", "string", "", "", 0, kBig, false, "", "name", "cell name, e.g. H1 (unique)", true},
    {"/cells/*/N", "integer", "", "", 10, 1000000, false, "", "", "number of flowing disks (paper: 800 for H1, 1800 for H2)", true},
    {"/cells/*/L", "number", "d", "45", 5, 100000, false, "", "", "cell length, the period in x"},
    {"/cells/*/W", "number", "d", "1.5", 0.75, 10, false, "", "", "thickness of each rough wall layer"},
    {"/cells/*/walls", "string", "", "\"bulk\"", 0, kBig, false, "deposit|bulk", "", "wall model: deposit (a row of touching disks on each face, a random deposit on it) or bulk (cut from a sheared bulk packing; docs/model.md)"},
    {"/cells/*/diameters", "string", "d", "\"uniform:0.5:1.5\"", 0, kBig, false, "", "diameters", "diameter law: mono[:D] | uniform:LO:HI | binary:D1:D2:FRACTION"},
    {"/cells/*/initial_phi", "number", "", "0.45", 0.05, 0.5, false, "", "", "area fraction of the random start before compression (random placement jams near 0.5)"},
  };
  auto append = [&](const std::vector<SchemaKey>& more) {
    keys.insert(keys.end(), more.begin(), more.end());
  };
  append(state_point_keys("/cells/*/state_points", true));
  append({
    {"/cells/*/protocol", "object", "", "", -kBig, kBig, false, "", "", "this cell's own reversal protocol, instead of /protocol's for the keys it gives (the half period must exceed 10 tau_2, and tau_2 grows with the cell's height)"},
    ranged("/cells/*/protocol/half_period", "number", "", "", reversal("half_period"), "as /protocol/half_period, for this cell"),
    ranged("/cells/*/protocol/cycles", "integer", "", "", reversal("cycles"), "as /protocol/cycles, for this cell"),
    ranged("/cells/*/protocol/cycles_per_chunk", "integer", "", "", reversal("cycles"), "as /protocol/cycles_per_chunk, for this cell"),
  });
  append(state_point_keys("/state_points", false));
  const std::vector<SchemaKey> rest = {
    {"/material", "object", "", "{}", -kBig, kBig, false, "", "", "the grains' material"},
    ranged("/material/kn", "number", "m_p gamma_w^2", "", material("stiffness"), "normal stiffness k_n, the same for every state point (instead of stiffness_number; the paper: 1e10)"),
    {"/material/stiffness_number", "number", "", "1e6", 10, 1e12, false, "", "", "k_n / (P d) at reference_pressure (default: each state point's P_e); 1e6, the sensitivity study's choice (docs/model.md)"},
    {"/material/reference_pressure", "number", "m_p gamma_w^2", "", 0, 1e12, true, "", "", "P of the stiffness number; absent: each state point's P_e"},
    ranged("/material/kt_ratio", "number", "", "0.5", material("stiffness_ratio"), "k_t / k_n"),
    ranged("/material/restitution", "number", "", "0.5", material("restitution"), "normal restitution e_n of a binary collision, clip included"),
    {"/material/damping", "string", "", "\"restitution\"", 0, kBig, false, "restitution|lammps", "", "damping convention (docs/model.md)"},
    ranged("/material/friction", "number", "", "0.4", material("friction"), "Coulomb friction coefficient mu_p"),
    ranged("/material/tangential_damping", "number", "", "0", material("tangential_damping"), "eta_t / eta_n"),
    ranged("/material/dt_fraction", "number", "", "0.04", material("dt_fraction"), "time step dt / t_c, t_c the collision time of two mean grains (at most 0.2)"),
    {"/protocol", "object", "", "{}", -kBig, kBig, false, "", "", "the simulation protocol"},
    ranged("/protocol/prepare_strain", "number", "", "30", prepare("strain"), "shear strain of the preparation under P_e"),
    ranged("/protocol/prepare_pressure", "number", "m_p gamma_w^2", "1000", prepare("pressure"), "with /state_points/phi_G and no P_e: the compressing wall stress before the wall moves to the target gap"),
    ranged("/protocol/phi_G_tolerance", "number", "", "0.0002", prepare("phi_tolerance"), "largest accepted |phi_G - target| of a phi_G state point after the gap phase"),
    ranged("/protocol/gap_speed", "number", "d gamma_w", "0.02", prepare("gap_speed"), "speed of the top wall moving to the gap of a target phi_G"),
    ranged("/protocol/wall_speed_limit", "number", "d gamma_w", "2", prepare("wall_speed_limit"), "cap on the compressing wall's speed during preparation"),
    ranged("/protocol/steady_strain", "number", "", "20", shear("strain"), "constant-volume shear before the first reversal"),
    ranged("/protocol/steady_only_strain", "number", "", "100", shear("strain"), "constant-volume shear of a steady-only state point (its steady values: the last three quarters)"),
    ranged("/protocol/half_period", "number", "", "20", reversal("half_period"), "strain between two reversals (the paper: more than 10 tau_2)"),
    ranged("/protocol/cycles", "integer", "", "10", reversal("cycles"), "reversal cycles per state point and replica (each cycle: two half periods)"),
    ranged("/protocol/cycles_per_chunk", "integer", "", "5", reversal("cycles"), "cycles per task: the unit of parallelism and of loss on a kill"),
    {"/protocol/replicas", "integer", "", "1", 1, 1024, false, "", "", "independent replicas per state point (own seeds; run in parallel)"},
    {"/sampling", "object", "", "{}", -kBig, kBig, false, "", "", "what is measured after each reversal"},
    ranged("/sampling/first", "number", "", "0.01", reversal("times"), "first sample time after a reversal"),
    {"/sampling/last", "number", "", "0", 0, 1e6, false, "", "", "last sample time after a reversal (0: the half period)"},
    {"/sampling/count", "integer", "", "40", 2, 10000, false, "", "", "number of sample times per half period"},
    {"/sampling/spacing", "string", "", "\"log\"", 0, kBig, false, "log|linear", "", "spacing of the sample times (log: dense early, where the first phase is fast)"},
    ranged("/sampling/bins", "integer", "", "0", reversal("bins"), "y-bins of the profiles over H (0: about one per d)"),
    {"/analysis", "object", "", "{}", -kBig, kBig, false, "", "", "analysis options"},
    {"/analysis/bootstrap", "integer", "", "200", 0, 100000, false, "", "", "bootstrap resamples over cycles for tau_1 and tau_2 (0: none)"},
    {"/analysis/tail_delay", "number", "tau_1", "3", 0, 100, false, "", "", "start of the tau_2 fit after the maximum of phi_c, in that state point's tau_1 (the fast term must have died out; 0: at the maximum)"},
    {"/analysis/second_phase_window", "number", "tau_2", "2", 0, 100, true, "", "", "length of the second-phase window after the start of the tau_2 fit, in that state point's tau_2 (ends at the plateau at the latest): over it the departures of mu_c from mu(I) and of phi_c from phi(I) test the paper's claim that the second phase follows mu(I) and not phi(I), and Delta mu against the first phase's chi(kappa) its claim that the non-local law holds in the first phase only"},
    {"/analysis/kappa_band", "number", "d", "12", 2, 1e6, false, "", "", "height of the central band of the even 4th-degree fit of I(y) for kappa (the collapse's and the second phase's)"},
    {"/analysis/tail_asymptote", "string", "", "\"fit\"", 0, kBig, false, "fit|plateau", "", "what the tail of phi_c(t) relaxes to in the tau_2 fit: fit (a free constant of the exponential) or plateau (the relaxed plateau of the same half periods, its error propagated)"},
    {"/analysis/plateau_from", "number", "half period", "0.6", 0, 0.99, true, "", "", "start of the relaxed plateau of every half period, as a fraction of the half period (at 0.6 and a half period of 10 tau_2 it starts 6 tau_2 after the reversal)"},
    {"/analysis/plateau_min_tau2", "number", "tau_2", "5", 0, 100, false, "", "", "the plateau gives a state point's steady values only when it starts at least this many of its tau_2 after the reversal (else the steady run's, and the table says so)"},
    {"/analysis/steady_values", "string", "", "\"plateau\"", 0, kBig, false, "plateau|steady_run", "", "where the steady phi_c, mu_c, I_c and I_G of a state point come from: the relaxed plateaus of all its half periods, or the steady run before the first reversal"},
    {"/analysis/phi_G_range", "array", "", "[0.767, 0.809]", 2, 2, false, "", "", "[low, high]: the state points whose phi_G lies in it enter the phi(I) and phi_G(I_G) fits and the tau laws (default: the paper's range over both cells)"},
    {"/analysis/phi_G_range/*", "number", "", "", 0, 1, false, "", "", "one bound"},
    {"/analysis/loose_points_in_mu_fit", "boolean", "", "false", -kBig, kBig, false, "", "", "state points below the phi_G range also enter the mu(I) fit (they pin mu2 and I0 at large I_c)"},
    {"/crosscheck", "object", "", "", -kBig, kBig, false, "", "", "the stiff-limit cross-check of the soft engine against eddm (docs/crosscheck.md); one task per part"},
    {"/crosscheck/parts", "array", "", "[1, 2, 3]", 1, 3, false, "", "", "parts to run: 1 elastic gas, 2 sheared cell with binary collisions, 3 towards the paper's densities"},
    {"/crosscheck/parts/*", "integer", "", "", 1, 3, false, "", "", "one part, 1 to 3"},
    {"/crosscheck/gas", "object", "", "{}", -kBig, kBig, false, "", "", "part 1: an elastic frictionless gas in a periodic box"},
    ranged("/crosscheck/gas/N", "integer", "", "400", gas("count"), "disks per box"),
    {"/crosscheck/gas/phi", "array", "", "[0.5, 0.65]", 1, 8, false, "", "", "area fractions, one table each"},
    ranged("/crosscheck/gas/phi/*", "number", "", "", gas("packing_fractions"), "one area fraction in (0, 0.8]"),
    {"/crosscheck/gas/stiffness", "array", "", "[1e3, 3e3, 1e4, 3e4, 1e5, 3e5]", 3, 16, false, "", "", "the ladder of S = k_n d^2 / (k T)"},
    ranged("/crosscheck/gas/stiffness/*", "number", "", "", gas("stiffness"), "one stiffness S"),
    ranged("/crosscheck/gas/duration", "number", "d sqrt(m_p / kT)", "100", gas("duration"), "soft run per stiffness"),
    ranged("/crosscheck/gas/collisions", "number", "", "2000", gas("hard_collisions"), "eddm collisions per disk measured"),
    {"/crosscheck/cell", "object", "", "{}", -kBig, kBig, false, "", "", "parts 2 and 3: the paper's walled cell sheared at constant volume, both engines from one hard start"},
    ranged("/crosscheck/cell/N", "integer", "", "400", cell("count"), "flowing disks"),
    ranged("/crosscheck/cell/L", "number", "d", "22.5", cell("length"), "cell length (the height follows from N, L and phi_G)"),
    {"/crosscheck/cell/diameters", "string", "d", "\"uniform:0.5:1.5\"", 0, kBig, false, "", "diameters", "diameter law of flowing and wall disks (the paper's by default)"},
    {"/crosscheck/cell/phi_binary", "array", "", "[0.72]", 1, 8, false, "", "", "part 2: global area fractions where collisions are binary"},
    ranged("/crosscheck/cell/phi_binary/*", "number", "", "", cell("packing_fractions"), "one phi_G"),
    ranged("/crosscheck/cell/restitution_binary", "number", "", "0.9", cell("restitution"), "part 2: e_n of both engines, high enough that eddm needs no TC model (docs/crosscheck.md)"),
    {"/crosscheck/cell/tc_binary", "boolean", "", "false", -kBig, kBig, false, "", "", "part 2: eddm with the TC model at each rung's contact time (false: TC off, the true hard limit)"},
    ranged("/crosscheck/cell/strain_binary", "number", "", "300", cell("strain"), "part 2: strain measured by both engines (sem of P, mu below 1 %)"),
    {"/crosscheck/cell/phi_dense", "array", "", "[0.78, 0.79]", 1, 8, false, "", "", "part 3: global area fractions towards the paper's"},
    ranged("/crosscheck/cell/phi_dense/*", "number", "", "", cell("packing_fractions"), "one phi_G"),
    {"/crosscheck/cell/friction", "array", "", "[0, 0.4]", 1, 4, false, "", "", "mu_p of both engines, one case each (Walton's rule in eddm)"},
    ranged("/crosscheck/cell/friction/*", "number", "", "", cell("frictions"), "one mu_p"),
    ranged("/crosscheck/cell/restitution", "number", "", "0.5", cell("restitution"), "part 3: e_n of both engines (the paper's material)"),
    {"/crosscheck/cell/stiffness", "array", "", "[1e2, 1e3, 1e4, 1e5, 1e6]", 2, 16, false, "", "", "the ladder of S = k_n / (P d), P the hard-disk wall pressure"},
    ranged("/crosscheck/cell/stiffness/*", "number", "", "", cell("stiffness"), "one stiffness number"),
    ranged("/crosscheck/cell/equilibrate", "number", "", "50", cell("equilibrate"), "eddm shear strain from the grown cell to the common start"),
    ranged("/crosscheck/cell/strain", "number", "", "80", cell("strain"), "part 3: strain measured by both engines"),
    {"/variants", "array", "", "", 1, 256, false, "", "", "variants of the study, each run on every cell and state point beside the manifest itself (variant \"default\"); docs/manifest.md, Variants and sweeps"},
    {"/variants/*", "object", "", "", -kBig, kBig, false, "", "", "one variant"},
    {"/variants/*/name", "string", "", "", 0, kBig, false, "", "name", "variant name (unique, not \"default\"): names its state points and tables", true},
    {"/variants/*/set", "object", "", "", -kBig, kBig, false, "", "", "what the variant changes: JSON pointer -> value, e.g. {\"/material/stiffness_number\": 1e5}; null removes a key; each value is validated like the key itself", true},
    {"/sweep", "object", "", "", -kBig, kBig, false, "", "", "axes of a full grid, JSON pointer -> array of values: every combination is a variant, named after its values (with /variants, both)"},
    {"/report", "object", "", "{}", -kBig, kBig, false, "", "", "report options (do not affect any simulation)"},
    {"/report/figures", "boolean", "", "true", -kBig, kBig, false, "", "", "draw figures with gnuplot (the report says so if gnuplot is missing)"},
    {"/report/variant_figures", "string", "", "\"all\"", 0, kBig, false, "all|default", "", "whose cell figures are drawn in a study with variants: every variant's, or only the default model's (the tables and data cover every variant either way)"},
    {"/report/discussion", "string", "", "\"\"", 0, kBig, false, "", "", "Markdown file (relative to the manifest) whose text closes the report: a discussion of the results; enters only the report task"},
    {"/report/ladder", "array", "", "", 2, 16, false, "", "", "variants (or \"default\") ordered along one parameter, the reference last, e.g. the stiffness ladder [\"default\", \"kn1e5\", \"kn1e6\"]: the report compares every rung with the reference and names the lowest from which all agree on tau_1, tau_2, m and phi*_G within two combined errors"},
    {"/report/ladder/*", "string", "", "", 0, kBig, false, "", "name", "one rung: a variant's name or \"default\""},
    {"/report/paper_reference", "string", "", "\"H1\"", 0, kBig, false, "H1|H2|none|by_cell", "", "which of the paper's values to print beside the fits: one cell of the paper for every cell, none, or by_cell: each cell named H1 or H2 against the paper's cell of that name (other names: none)"},
  };
  append(rest);
  return keys;
  }();
  // clang-format on
  return schema;
}

}  // namespace granflow::workflow

namespace granflow::workflow {

std::string schema_markdown() {
  std::string out =
      "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const SchemaKey& k : manifest_schema()) {
    std::string range;
    auto num = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", v);
      return std::string(buf);
    };
    if (k.type == "number" || k.type == "integer") {
      if (k.min > -1e299) range += (k.min_exclusive ? "> " : ">= ") + num(k.min);
      if (k.max < 1e299) range += (range.empty() ? "<= " : ", <= ") + num(k.max);
    } else if (k.type == "array") {
      range = num(k.min) + " to " + num(k.max) + " elements";
    } else if (!k.choices.empty()) {
      range = k.choices;
      for (auto& c : range)
        if (c == '|') c = ',';
    } else if (k.pattern == "name") {
      range = "name: [A-Za-z0-9_][A-Za-z0-9_.-]{0,63}";
    } else if (k.pattern == "diameters") {
      range = "mono[:D], uniform:LO:HI, binary:D1:D2:F";
    }
    const std::string fallback = k.required           ? "required"
                                 : k.fallback.empty() ? "(none)"
                                                      : "`" + k.fallback + "`";
    out += "| `" + k.pointer + "` | " + k.type + " | " + k.unit + " | " + fallback + " | " + range +
           " | " + k.doc + " |\n";
  }
  return out;
}

}  // namespace granflow::workflow
