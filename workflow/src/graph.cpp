#include "granflow/workflow/graph.hpp"

#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "granflow/engine/material.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/version.hpp"
#include "granflow/workflow/crosscheck_task.hpp"
#include "granflow/workflow/csv.hpp"
#include "granflow/workflow/sha256.hpp"
#include "granflow/workflow/task_kinds.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

/// A state point's value in its label: %g when that reads back exactly (every shipped
/// manifest), else as many digits as it takes, so two state points never share a label
/// (20 and 20.000001 did).
std::string pressure_label(double p) { return exact_number(p); }

/// Steps of \a strain at gamma_w = 1 with the time step of material \a m.
double steps_for(const Material& m, double strain) { return strain / ContactModel::make(m).dt; }

}  // namespace

std::string engine_version() { return std::string("granflow ") + kVersion; }

int task_revision(const std::string& kind) { return task_kind(kind).revision; }

std::uint64_t derived_seed(std::uint64_t master, const std::string& purpose) {
  const std::string h = sha256_hex(std::to_string(master) + "/" + purpose);
  return std::stoull(h.substr(0, 15), nullptr, 16);
}

std::string Task::dir() const {
  std::string name = kind + "-";
  for (char c : label)
    name += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  return name + "-" + id.substr(0, 12);
}

json Task::identity(const std::vector<Task>& all) const {
  json in = json::array();
  for (std::size_t i : inputs) in.push_back(all[i].id);
  return {{"kind", kind},
          {"params", params},
          {"inputs", in},
          {"engine", engine_version()},
          {"revision", task_revision(kind)},
          {"code", std::string(build::code_identity(kind))}};
}

std::size_t TaskGraph::find(const std::string& name) const {
  for (std::size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].id == name || tasks[i].dir() == name || tasks[i].label == name ||
        (name.size() >= 8 && tasks[i].id.compare(0, name.size(), name) == 0))
      return i;
  return tasks.size();
}

std::size_t TaskGraph::report() const {
  for (std::size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].kind == "report") return i;
  return tasks.size();
}

/// The tasks of every cell and state point of \a study (one variant) up to its fit tasks,
/// whose indices go to \a report_inputs; \a variant prefixes the labels ("": no variants).
template <typename Add>
void add_cells(const Study& study, const std::string& variant, Add& add,
               std::vector<std::size_t>& report_inputs) {
  const std::string prefix = variant.empty() ? "" : variant + "/";
  const ProtocolSpec& pr = study.protocol;
  for (const CellSpec& cell : study.cells) {
    const std::vector<double> times = study.sampling.times(cell.half_period);
    std::vector<std::size_t> aggregates;
    json cell_json = {{"N", cell.flowing},
                      {"L", cell.length},
                      {"W", cell.wall_thickness},
                      {"diameters", cell.diameters.to_string()},
                      {"initial_phi", cell.initial_phi},
                      {"seed", derived_seed(study.seed, "placement/" + cell.name)}};
    // (only for bulk walls: the tasks of deposit-wall cells keep their identity)
    if (cell.walls != "deposit") cell_json["walls"] = cell.walls;
    // The reversal state points, then the steady-only ones (prepare, steady, aggregate).
    const StatePointSet& points = cell.points;
    const std::size_t reversal_points = points.pressures.size();
    for (std::size_t sp = 0; sp < reversal_points + points.steady_pressures.size(); ++sp) {
      const bool steady_only = sp >= reversal_points;
      const std::size_t k = steady_only ? sp - reversal_points : sp;
      const std::vector<double>& targets =
          steady_only ? points.steady_target_phis : points.target_phis;
      const double pe = steady_only ? points.steady_pressures[k] : points.pressures[k];
      const double target = targets.empty() ? 0.0 : targets[k];
      Material m = study.material;
      m.stiffness = study.stiffness_for(pe);
      const std::string point =
          prefix + cell.name +
          (target > 0.0 ? "/phi_G=" + pressure_label(target) : "/P_e=" + pressure_label(pe));
      const double n = static_cast<double>(cell.flowing);
      Task prep{"prepare",
                point,
                {{"cell", cell_json},
                 {"P_e", pe},
                 {"material", material_to_json(m)},
                 {"strain", pr.prepare_strain},
                 {"wall_speed_limit", pr.wall_speed_limit}},
                {},
                "",
                n * steps_for(m, pr.prepare_strain)};
      if (cell.walls == "bulk") {  // the bulk run the walls are cut from, first
        WallCellSpec spec;
        spec.flowing = cell.flowing;
        spec.length = cell.length;
        spec.wall_thickness = cell.wall_thickness;
        spec.diameters = cell.diameters;
        prep.particle_steps *= 1.0 + static_cast<double>(bulk_wall_disks(spec)) / n;
      }
      if (target > 0.0) {  // (only then: the tasks of P_e state points keep their identity)
        prep.params["target_phi_G"] = target;
        prep.params["phi_G_tolerance"] = pr.phi_tolerance;
        prep.params["gap_speed"] = pr.gap_speed;
      }
      const std::size_t ip = add(prep);
      Task steady{"steady",
                  point,
                  {{"strain", steady_only ? pr.steady_only_strain : pr.steady_strain},
                   {"shear_rate", 1.0},
                   {"bins", study.sampling.bins}},
                  {ip},
                  "",
                  n * steps_for(m, steady_only ? pr.steady_only_strain : pr.steady_strain)};
      const std::size_t is = add(steady);
      std::vector<std::size_t> chunks;
      for (std::size_t r = 0; r < (steady_only ? 0 : pr.replicas); ++r) {
        std::size_t previous = is;
        for (std::size_t first = 0, c = 0; first < cell.cycles;
             first += cell.cycles_per_chunk, ++c) {
          const std::size_t cycles = std::min(cell.cycles_per_chunk, cell.cycles - first);
          // Only the first chunk of a replica uses its seed (a perturbation of the steady state).
          const std::uint64_t seed =
              (c == 0 && r > 0) ? derived_seed(study.seed, point + "/replica/" + std::to_string(r))
                                : 0;
          Task chunk{"reversal",
                     point + "/r" + std::to_string(r) + "/c" + std::to_string(c),
                     {{"half_period", cell.half_period},
                      {"cycles", cycles},
                      {"first_cycle", first},
                      {"replica_seed", seed},
                      {"times", times},
                      {"bins", study.sampling.bins}},
                     {previous},
                     "",
                     static_cast<double>(n) *
                         steps_for(m, 2.0 * cell.half_period * static_cast<double>(cycles))};
          previous = add(chunk);
          chunks.push_back(previous);
        }
      }
      // All half periods of all replicas of the state point, folded and averaged.
      Task agg{"aggregate", point, {{"fold", "u and tau along the drive"}, {"band", "|y| <= H/6"}},
               {is},        "",    0.0};
      agg.inputs.insert(agg.inputs.end(), chunks.begin(), chunks.end());
      aggregates.push_back(add(agg));
    }
    // The paper's fits over the cell's state points.
    Task fit{"fit",
             prefix + cell.name,
             {{"cell", variant.empty() ? cell.name : variant + "." + cell.name},
              {"variant", variant},
              {"cell_name", cell.name},
              {"bootstrap", study.analysis["bootstrap"]},
              {"kappa_band", study.analysis["kappa_band"]},
              {"tail_delay", study.analysis["tail_delay"]},
              {"tail_asymptote", study.analysis["tail_asymptote"]},
              {"second_phase_window", study.analysis["second_phase_window"]},
              {"plateau_from", study.analysis["plateau_from"]},
              {"plateau_min_tau2", study.analysis["plateau_min_tau2"]},
              {"steady_values", study.analysis["steady_values"]},
              {"phi_G_range", study.analysis["phi_G_range"]},
              {"loose_points_in_mu_fit", study.analysis["loose_points_in_mu_fit"]},
              {"half_period", cell.half_period},
              {"seed", derived_seed(study.seed, "bootstrap/" + cell.name)}},
             aggregates,
             "",
             0.0};
    report_inputs.push_back(add(fit));
  }
}

TaskGraph build_graph(const Study& study) {
  TaskGraph g;
  std::vector<std::size_t> report_inputs;
  // A task that two variants share (the same kind, parameters and inputs: e.g. variants
  // that differ only in the analysis) is one task.
  std::unordered_map<std::string, std::size_t> by_id;
  auto add = [&](Task t) {
    t.id = sha256_hex(t.identity(g.tasks).dump());
    const auto [it, fresh] = by_id.emplace(t.id, g.tasks.size());
    if (fresh) g.tasks.push_back(std::move(t));
    return it->second;
  };
  // The study itself, then its variants; with variants every label starts with the
  // variant's name ("default" for the study itself).
  std::vector<const Study*> runs{&study};
  for (const Study& v : study.variants) runs.push_back(&v);
  for (const Study* run : runs) {
    const std::string variant =
        study.variants.empty() ? "" : (run->variant.empty() ? "default" : run->variant);
    add_cells(*run, variant, add, report_inputs);
  }
  // The stiff-limit cross-check: one task per part, independent of the cells.
  if (!study.crosscheck.is_null())
    for (const json& part : study.crosscheck["parts"]) {
      const int n = part.get<int>();
      Task t{"crosscheck",
             "crosscheck/part" + std::to_string(n),
             // The study's seed itself, as `granflow crosscheck --seed` takes it, so a part
             // can be rerun by hand with the same options (docs/crosscheck.md).
             crosscheck_params(n, study.crosscheck, study.seed),
             {},
             "",
             0.0};
      t.particle_steps = crosscheck_cost(t.params);
      report_inputs.push_back(add(t));
    }
  // The report of the whole study; it depends on the manifest only through its fits,
  // except for the report options and the provenance it prints.
  Task report{"report",
              study.name,
              {{"study", study.name},
               {"title", study.title},
               {"report", study.report},
               {"manifest", study.canonical},
               {"manifest_sha256", sha256_hex(study.canonical.dump())}},
              report_inputs,
              "",
              0.0};
  add(report);
  return g;
}

}  // namespace granflow::workflow
