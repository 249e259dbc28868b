// The table of task kinds (task_kinds.hpp).
#include "granflow/workflow/task_kinds.hpp"

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/aggregate.hpp"
#include "granflow/workflow/crosscheck_task.hpp"
#include "granflow/workflow/fit_task.hpp"
#include "granflow/workflow/report.hpp"
#include "simulation_tasks.hpp"

namespace granflow::workflow {

const std::vector<TaskKind>& task_kinds() {
  // Revisions, and what raised them:
  // aggregate 2: halves.csv with chunk, half, the walls' P and tau; phi_G of the flowing disks.
  // fit 2: the first phase starts where the centre has turned (shear_turned_index); the
  // tail from tail_delay tau_1 after the maximum; laws only over complete relaxations.
  // fit 3: one estimator for the fit and the bootstrap, tau_2 towards its own asymptote from
  // tail_delay tau_1 after the maximum, steady values from the relaxed plateaus, fit ranges.
  // report 2: figures 1a, 2, 3b, 4b and 5.
  // report 3: fig. 5 panels without a usable point.
  // report 4: steady table with both phi_G and the plateau source, fig. 4c of the first phase.
  // report 5: md4c HTML, the sensitivity table, data/fits_<cell>.json, the steady source.
  // report 6: the tidy data (data/state_points.csv, series.csv, fits.json), steady-only rows.
  // report 7: the builds table, Markdown escaping, embedded figures, the fidelity table.
  // aggregate 3: the central band's contact-fabric shear component (halves.csv, central.csv).
  // fit 4: the fabric's relaxation time tau_F (fits.json "fabric", fabric.csv).
  // report 8: the fabric table and figure.
  // fit 5: I_c at the maximum of phi_c; the departures from mu(I) and phi(I) over the first
  // phase and the second-phase window (fits.json "second_phase"); the fabric's principal
  // axes (fits.json "fabric"/"orientation", fabric.csv anisotropy and direction).
  // report 9: the second-phase table; the fidelity table judges the second phase and the
  // maximum's I_c; the fabric's principal axes (table and figure).
  // aggregate 4: the band's fabric normal component a_n (halves.csv and central.csv).
  // aggregate 5: every half period's profiles u(y) and P(y) (half_profiles.csv).
  // fit 6: kappa from the half periods' profiles, and the second phase against chi(kappa)
  // (fits.json "second_phase"/"nonlocal"); chi's a-b covariance (fits.json "collapse").
  // report 10: the second phase against chi(kappa) (table and fidelity row), its tidy columns.
  // fit 7: kappa's bootstrap error per sample (series.csv and collapse.csv kappa_sem).
  // report 11: kappa's error bars (figs. 4b, 4c), series.csv kappa_sem.
  // fit 8: the first phase's departure from chi (fits.json second_phase/nonlocal).
  // report 12: the collapse judged per height by the state points' first-phase departures.
  // fit 9: chi's prediction <chi(kappa)> sample by sample, the first phase's median kappa,
  // fixed sample sets (skipped_samples).
  // report 13: a verdict only where chi's prediction is resolved; "neither" documented.
  // report 14: the heights' chi compared with the covariance of a and b (fidelity_cells).
  static const std::vector<TaskKind> kinds = {
      {"prepare",
       {"state.gfc", "summary.json"},
       run_prepare_task,
       true,
       "prepare",
       1,
       "",
       "a cell prepared under the imposed wall pressure (or to a target phi_G)",
       {"state.gfc"}},
      {"steady",
       {"state.gfc", "shear.json"},
       run_steady_task,
       true,
       "steady",
       1,
       "",
       "steady shear at constant volume, measured"},
      {"reversal",
       {"samples.csv", "state.gfc", "summary.json"},
       run_reversal_task,
       true,
       "reversal",
       1,
       "",
       "a chunk of shear-reversal cycles of one replica",
       {"samples.csv", "state.gfc"}},
      {"aggregate",
       {"central.csv", "half_profiles.csv", "halves.csv", "profiles.csv", "steady.json"},
       run_aggregate_task,
       false,
       "default",
       5,
       "",
       "a state point's series and profiles"},
      {"fit",
       {"collapse.csv", "fabric.csv", "fits.json", "series.csv"},
       run_fit_task,
       false,
       "default",
       9,
       "",
       "the fits of one cell (mu(I), phi(I), tau_1, tau_2, the tau laws)"},
      {"crosscheck",
       {"part.json", "part.md"},
       run_crosscheck_task,
       true,
       "default",
       1,
       "",
       "a part of the stiff-limit cross-check"},
      {"report",
       {"report/report.md", "report/report.html"},
       run_report_task,
       false,
       "default",
       14,
       "report",
       "the study's report"},
  };
  return kinds;
}

const TaskKind* find_task_kind(std::string_view name) {
  for (const TaskKind& k : task_kinds())
    if (k.name == name) return &k;
  return nullptr;
}

const TaskKind& task_kind(std::string_view name) {
  if (const TaskKind* k = find_task_kind(name)) return *k;
  throw InputError("unknown task kind '" + std::string(name) +
                   "'; the kinds are: " + task_kind_names());
}

std::string task_kind_names() {
  std::string names;
  for (const TaskKind& k : task_kinds()) names += (names.empty() ? "" : ", ") + std::string(k.name);
  return names;
}

std::vector<std::string> slurm_time_keys() {
  std::vector<std::string> out;
  for (const TaskKind& k : task_kinds())
    if (k.slurm_time_key != "default") out.emplace_back(k.slurm_time_key);
  out.emplace_back("default");
  return out;
}

}  // namespace granflow::workflow
