// granflow make / status / clean / validate / task: the manifest-driven pipeline.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <set>

#include "cli.hpp"
#include "granflow/default_manifest.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/execute.hpp"
#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/manifest.hpp"
#include "granflow/workflow/progress.hpp"
#include "granflow/workflow/runner.hpp"
#include "granflow/workflow/slurm.hpp"
#include "granflow/workflow/workspace.hpp"

namespace granflow::cli {
namespace {

namespace wf = granflow::workflow;

struct Loaded {
  wf::Study study;
  wf::TaskGraph graph;
  wf::Workspace work;
  std::vector<std::string> accepted_kinds;  ///< --accept-code's
};

/// Parses the common options (MANIFEST, --work, --reports) plus \a extra; false on --help.
bool parse_study_command(const std::vector<std::string>& args, po::options_description& o,
                         po::variables_map& vm, const std::string& usage) {
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("manifest", po::value<std::string>(), "the study manifest (JSON, comments allowed) [the built-in quick study, manifests/quick.json]")
    ("work", po::value<std::string>(), "work directory of the study [work/<study>]")
    ("reports", po::value<std::string>(), "report directory of the study [reports/<study>]")
    ("accept-code", po::value<std::string>(), "KINDS: keep finished results of these kinds (comma-separated, or all) made by older code, instead of rerunning them, and resume unfinished ones from older code's checkpoints (docs/manifest.md, Code changes)");
  // clang-format on
  po::positional_options_description pos;
  pos.add("manifest", 1).add("target", -1);
  try {
    po::store(po::command_line_parser(args).options(o).positional(pos).run(), vm);
    if (vm.count("help")) {
      std::cout << usage << "\n\n" << o << "\n";
      return false;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw InputError(std::string(e.what()) + " (see --help)");
  }
  return true;
}

Loaded load(const po::variables_map& vm) {
  Loaded l;
  l.study = vm.count("manifest") ? wf::load_manifest(vm["manifest"].as<std::string>())
                                 : wf::parse_manifest(kDefaultManifest, kDefaultManifestName);
  l.graph = wf::build_graph(l.study);
  l.work.root = vm.count("work") ? vm["work"].as<std::string>() : "work/" + l.study.name;
  l.work.reports =
      vm.count("reports") ? vm["reports"].as<std::string>() : "reports/" + l.study.name;
  if (vm.count("accept-code")) {
    std::vector<std::string> kinds;
    std::stringstream list(vm["accept-code"].as<std::string>());
    for (std::string k; std::getline(list, k, ',');)
      if (!k.empty()) kinds.push_back(k);
    if (kinds.empty()) throw InputError("--accept-code: name the kinds (comma-separated) or all");
    wf::RealFileSystem fs;
    wf::accept_older_code(l.graph, l.work, fs, kinds);
    l.accepted_kinds = kinds;
  }
  return l;
}

}  // namespace

namespace {

/// `--accept-code`'s checkpoints of older code become their tasks' own, for the tasks this
/// make is to run (work lock held, leftover task processes stopped): accepted again, as
/// what was read before the lock may have changed since.
void take_over_checkpoints(Loaded& l, wf::FileSystem& fs, const std::vector<std::string>& targets,
                           const std::function<std::string(const std::string&)>& in_use) {
  if (l.accepted_kinds.empty()) return;
  wf::accept_older_code(l.graph, l.work, fs, l.accepted_kinds);
  const std::vector<std::size_t> run = wf::select_tasks(l.graph, targets);
  const std::set<std::size_t> selected(run.begin(), run.end());
  for (auto it = l.graph.accepted_checkpoint.begin(); it != l.graph.accepted_checkpoint.end();)
    it = selected.count(it->first) ? std::next(it) : l.graph.accepted_checkpoint.erase(it);
  const wf::TakeOver r = wf::adopt_accepted_checkpoints(l.graph, l.work, fs, in_use);
  if (r.taken)
    std::cout << "granflow make: took over " << r.taken
              << " checkpoint(s) of older code (--accept-code); they resume from there\n";
  for (const std::string& line : r.left)
    std::cout << "granflow make: --accept-code: " << line << "\n";
}

/// Marks \a w as a granflow work directory (idempotent).
void mark_work(const wf::Workspace& w, wf::FileSystem& fs) {
  if (!fs.exists(w.marker()))
    fs.write_atomic(w.marker(),
                    "a granflow work directory: `granflow clean MANIFEST` removes it\n");
}

}  // namespace

int cmd_make(const std::vector<std::string>& args) {
  po::options_description o("granflow make");
  // clang-format off
  o.add_options()
    ("jobs,j", po::value<int>()->default_value(1), "tasks at once (local executor)")
    ("dry-run,n", po::bool_switch(), "list the tasks that would run, with the reason and the estimated cost")
    ("explain", po::bool_switch(), "say for every task why it is or is not up to date")
    ("keep-going", po::bool_switch(), "after a failure, run every task that does not depend on it")
    ("order", po::value<std::string>()->default_value("critical-path"), "which ready task starts first: critical-path (longest remaining path first) | depth-first (a started chain goes on first: state points finish one by one)")
    ("executor", po::value<std::string>()->default_value("local"), "local | slurm (submit every task as an sbatch job and exit; docs/slurm.md)")
    ("profile", po::value<std::string>(), "Slurm cluster profile (JSON: partition, account, time, mem, sbatch_args, granflow; docs/slurm.md)")
    ("speed", po::value<double>(), "engine speed for the cost estimate, particle-steps/s per core (default: the recorded speed of finished tasks, else a 2-s micro-benchmark of the H1 cell)")
    ("speed-from", po::value<std::vector<std::string>>(), "also take recorded speeds from the finished tasks of this work directory (repeatable): plan a study from a smaller one")
    ("target", po::value<std::vector<std::string>>(), "kinds, labels or label prefixes (default: all)");
  // clang-format on
  po::variables_map vm;
  if (!parse_study_command(
          args, o, vm,
          "Usage: granflow make [MANIFEST] [-j N] [-n|--dry-run] [--explain] [--keep-going]\n"
          "       [--order critical-path|depth-first] [--speed S] [--speed-from DIR]\n"
          "       [--executor local|slurm] [--profile FILE] [--work DIR] [TARGET...]\n\n"
          "Runs the study's tasks that are not up to date (prepare -> steady -> reversal\n"
          "chunks), independent ones in parallel, each as its own `granflow task` process.\n"
          "A second make while one runs is refused; a killed run's lock is taken over and\n"
          "its interrupted tasks resume from their checkpoints.\n"
          "--executor slurm submits every task as an sbatch job depending on its inputs'\n"
          "jobs and exits; `granflow status` follows the jobs; a later make resubmits only\n"
          "tasks whose job failed or is gone.\n"
          "Steady runs and preparations checkpoint every GRANFLOW_CHECKPOINT_SECONDS of wall\n"
          "time (default 600; reversal chunks after every cycle); a kill loses at most that\n"
          "much."))
    return 0;
  (void)wf::steady_checkpoint_seconds();  // a bad value is refused before anything runs
  Loaded l = load(vm);
  wf::MakeOptions opt;
  opt.jobs = vm["jobs"].as<int>();
  if (opt.jobs < 1) throw InputError("--jobs must be at least 1");
  opt.dry_run = vm["dry-run"].as<bool>();
  opt.explain = vm["explain"].as<bool>();
  opt.keep_going = vm["keep-going"].as<bool>();
  opt.order = wf::parse_order(vm["order"].as<std::string>());
  if (vm.count("target")) opt.targets = vm["target"].as<std::vector<std::string>>();
  opt.executor = vm["executor"].as<std::string>();
  if (opt.executor != "local" && opt.executor != "slurm")
    throw InputError("--executor: '" + opt.executor +
                     "' is not an executor; allowed: local, slurm");
  if (vm.count("profile") && opt.executor != "slurm")
    throw InputError("--profile: a cluster profile needs --executor slurm");
  if (!vm["order"].defaulted() && opt.executor != "local")
    throw InputError("--order: the local executor's; with --executor " + opt.executor +
                     " the cluster's scheduler starts the jobs whose dependencies are done");
  opt.terminal = ::isatty(STDOUT_FILENO) != 0;
  wf::RealFileSystem fs;
  double speed = 0.0;
  if (vm.count("speed")) {
    speed = vm["speed"].as<double>();
    if (!(speed > 0.0) || !std::isfinite(speed))
      throw InputError("--speed: " + std::to_string(speed) +
                       " is not a speed; give particle-steps/s per core, > 0");
  }
  std::vector<std::string> speed_dirs = {l.work.root};
  if (vm.count("speed-from"))
    for (const std::string& d : vm["speed-from"].as<std::vector<std::string>>()) {
      if (!fs.exists(d + "/tasks"))
        throw InputError("--speed-from: " + d +
                         " is not a granflow work directory (it has no tasks/)");
      speed_dirs.push_back(d);
    }
  // Only the dry run prints costs; a real run orders by them, for which the speed of tasks
  // that step is a common factor: no benchmark then.
  opt.cost = wf::cost_model(speed_dirs, fs, speed,
                            [&] { return opt.dry_run ? wf::benchmark_engine_speed() : 3e7; });
  wf::select_tasks(l.graph, opt.targets);  // reject unknown targets before touching anything
  if (opt.executor == "slurm") {
    // Validate the profile before touching anything; then submit under the lock and exit.
    const wf::SlurmProfile profile = vm.count("profile")
                                         ? wf::load_profile(fs, vm["profile"].as<std::string>())
                                         : wf::SlurmProfile{};
    wf::SlurmScheduler slurm;
    if (opt.dry_run) {
      return wf::make_slurm(l.graph, l.work, fs, slurm, profile, opt, std::cout);
    }
    fs.make_dirs(l.work.root);
    wf::WorkLock lock(l.work.lock());
    mark_work(l.work, fs);
    // In use: its task process, or a Slurm job of the older build that is still queued or
    // running (it would run the older directory).
    take_over_checkpoints(l, fs, opt.targets, [&](const std::string& dir) {
      const std::string holder = wf::lock_holder(dir + ".lock");
      if (!holder.empty()) return "its task process: " + holder;
      const std::optional<std::string> job = wf::recorded_slurm_job(fs, dir);
      if (!job) return std::string();
      const auto known = slurm.query({*job});
      const auto it = known.find(*job);
      return it != known.end() && it->second.live()
                 ? "its Slurm job " + *job + ", " + it->second.slurm_state
                 : std::string();
    });
    return wf::make_slurm(l.graph, l.work, fs, slurm, profile, opt, std::cout);
  }
  wf::PosixProcessRunner runner;
  if (opt.dry_run) {  // touches nothing: no work directory is created
    return wf::make(l.graph, l.work, fs, runner, opt, std::cout);
  }
  fs.make_dirs(l.work.root);
  wf::WorkLock lock(l.work.lock());
  mark_work(l.work, fs);
  if (lock.took_over()) std::cout << "granflow make: took over the lock of a run that was killed\n";
  const std::size_t stopped = wf::stop_leftover_tasks(l.work, fs);
  if (stopped)
    std::cout << "granflow make: stopped " << stopped
              << " task process(es) left running by an earlier make (they resume from their "
                 "checkpoints)\n";
  take_over_checkpoints(l, fs, opt.targets,
                        [&](const std::string& dir) { return wf::local_in_use(fs, dir); });
  return wf::make(l.graph, l.work, fs, runner, opt, std::cout);
}

int cmd_status(const std::vector<std::string>& args) {
  po::options_description o("granflow status");
  o.add_options()("json", po::bool_switch(), "print JSON");
  po::variables_map vm;
  if (!parse_study_command(args, o, vm,
                           "Usage: granflow status [MANIFEST] [--json] [--work DIR]\n\n"
                           "Tasks submitted by make --executor slurm show their job's state "
                           "(queued,\nrunning, failed with the log) from squeue."))
    return 0;
  Loaded l = load(vm);
  wf::RealFileSystem fs;
  // Slurm jobs first (only if a task records one), then the files: see task_jobs.
  wf::SlurmScheduler slurm;
  std::vector<std::optional<wf::TaskJob>> jobs(l.graph.tasks.size());
  std::string slurm_error;
  try {
    jobs = wf::task_jobs(l.graph, l.work, fs, {}, slurm);
  } catch (const RunError& e) {
    slurm_error = e.what();
  }
  const auto status = wf::scan(l.graph, l.work, fs);
  std::size_t done = 0;
  std::map<std::string, std::size_t> counts;  // job states of tasks not done
  nlohmann::json doc = {
      {"study", l.study.name}, {"work", l.work.root}, {"tasks", nlohmann::json::array()}};
  for (std::size_t i = 0; i < l.graph.tasks.size(); ++i) {
    const wf::Task& t = l.graph.tasks[i];
    done += status[i].up_to_date();
    nlohmann::json task = {{"kind", t.kind},
                           {"label", t.label},
                           {"id", t.id},
                           {"dir", t.dir()},
                           {"state", wf::to_string(status[i].state)},
                           {"reason", status[i].reason}};
    if (jobs[i] && !status[i].up_to_date()) {
      const wf::JobInfo& j = jobs[i]->info;
      // A job that ended without finishing its task (or that Slurm forgot) has failed.
      const std::string state = !slurm_error.empty() ? "unknown"
                                : j.live()           ? wf::to_string(j.state)
                                                     : "failed";
      ++counts[state];
      task["slurm"] = {{"job", jobs[i]->id},
                       {"state", state},
                       {"slurm_state", j.state == wf::JobState::kGone ? "gone" : j.slurm_state},
                       {"reason", j.reason},
                       {"exit_code", j.exit_code},
                       {"log", jobs[i]->log}};
    }
    doc["tasks"].push_back(task);
  }
  doc["up_to_date"] = done;
  doc["total"] = l.graph.tasks.size();
  // What the study has cost so far: the CPU time its finished tasks' records keep (over
  // every attempt, up to each one's last checkpoint; the last attempt's wall time for a
  // record of an older granflow), and what the checkpoints of the unfinished ones carry.
  // The cost of what is there: a task redone counts once, its record replaced.
  double finished_cpu = 0.0, checkpointed_cpu = 0.0;
  std::size_t checkpointed = 0;
  auto number = [](const nlohmann::json& j, const char* key) {
    return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
  };
  for (std::size_t i = 0; i < l.graph.tasks.size(); ++i) try {
      const wf::Task& t = l.graph.tasks[i];
      if (status[i].up_to_date()) {
        const nlohmann::json r =
            nlohmann::json::parse(fs.read(l.work.done_dir(t) + "/record.json"));
        finished_cpu += number(r, r.contains("cpu_seconds") ? "cpu_seconds" : "seconds");
      } else if (const std::string cp = wf::checkpoint_dir(l.graph, l.work, i) + "/checkpoint.json";
                 fs.exists(cp)) {
        checkpointed_cpu += number(nlohmann::json::parse(fs.read(cp)), "cpu_seconds");
        ++checkpointed;
      }
    } catch (const std::exception&) {  // an unreadable record or checkpoint counts nothing
    }
  doc["cpu"] = {{"finished_core_hours", finished_cpu / 3600.0},
                {"finished_tasks", done},
                {"checkpointed_core_hours", checkpointed_cpu / 3600.0},
                {"checkpointed_tasks", checkpointed}};
  if (!counts.empty() || !slurm_error.empty()) {
    doc["slurm"] = {
        {"queued", counts["queued"]}, {"running", counts["running"]}, {"failed", counts["failed"]}};
    if (!slurm_error.empty()) doc["slurm"]["error"] = slurm_error;
  }
  auto progress_of = [&](const nlohmann::json& t) {
    const std::optional<double> f =
        wf::read_progress(l.work.root + "/partial/" + t["dir"].get<std::string>(), fs);
    return f ? ", " + std::to_string(static_cast<int>(100.0 * *f)) + "% done" : std::string();
  };
  // Per kind, in the order the tasks run: done / all, and how many run now.
  std::vector<std::string> kinds;
  std::map<std::string, std::array<std::size_t, 3>> per_kind;  // done, all, running
  for (const auto& t : doc["tasks"]) {
    const std::string k = t["kind"];
    if (!per_kind.count(k)) kinds.push_back(k);
    auto& c = per_kind[k];
    c[0] += t["state"] == "up to date";
    ++c[1];
    c[2] += t["reason"].get<std::string>().rfind("running", 0) == 0 ||
            (t.contains("slurm") && t["slurm"]["state"] == "running");
  }
  doc["kinds"] = nlohmann::json::object();
  for (const auto& [k, c] : per_kind)
    doc["kinds"][k] = {{"up_to_date", c[0]}, {"total", c[1]}, {"running", c[2]}};
  if (vm["json"].as<bool>()) {
    std::cout << doc.dump(2) << "\n";
    return 0;
  }
  std::string line;
  for (const std::string& k : kinds) {
    const auto& c = per_kind[k];
    line += (line.empty() ? "" : ", ") + k + " " + std::to_string(c[0]) + "/" +
            std::to_string(c[1]) + (c[2] ? " (" + std::to_string(c[2]) + " running)" : "");
  }
  std::cout << l.study.name << ": " << line << "\n"
            << "  CPU so far: " << wf::format_core_hours(finished_cpu / 3600.0) << " in " << done
            << " finished tasks (their records), "
            << wf::format_core_hours(checkpointed_cpu / 3600.0) << " in the checkpoints of "
            << checkpointed << " unfinished ones\n";
  for (const auto& t : doc["tasks"]) {
    const std::string name = t["kind"].get<std::string>() + " " + t["label"].get<std::string>();
    if (!t.contains("slurm")) {
      const std::string reason = t["reason"];
      const bool running = reason.rfind("running", 0) == 0;
      std::cout << (t["state"] == "up to date" ? "  done  "
                    : running                  ? "  running "
                                               : "  todo  ")
                << name << ": " << reason << (running ? progress_of(t) : "") << "\n";
      continue;
    }
    const auto& s = t["slurm"];
    const std::string state = s["state"], job = "job " + s["job"].get<std::string>();
    const std::string reason = s["reason"].get<std::string>();
    const std::string why = reason.empty() || reason == "None" ? "" : " (" + reason + ")";
    if (state == "queued") {
      std::cout << "  queued  " << name << ": " << job << " " << s["slurm_state"].get<std::string>()
                << why << "\n";
    } else if (state == "running") {
      std::cout << "  running " << name << ": " << job << " " << s["slurm_state"].get<std::string>()
                << progress_of(t) << "\n";
    } else if (state == "failed") {
      std::cout << "  FAILED  " << name << ": " << job;
      if (s["slurm_state"] == "gone")
        std::cout << " is no longer known to Slurm and the task is "
                  << t["reason"].get<std::string>();
      else
        std::cout << " " << s["slurm_state"].get<std::string>() << why << ", exit "
                  << s["exit_code"].get<int>();
      std::cout << "; log: " << s["log"].get<std::string>() << "\n";
    } else {
      std::cout << "  todo    " << name << ": " << t["reason"].get<std::string>() << "; " << job
                << " (Slurm not reachable)\n";
    }
  }
  std::cout << l.study.name << ": " << done << " of " << l.graph.tasks.size()
            << " tasks up to date";
  if (doc.contains("slurm"))
    std::cout << "; Slurm jobs: " << counts["queued"] << " queued, " << counts["running"]
              << " running, " << counts["failed"] << " failed";
  std::cout << "\n";
  if (!slurm_error.empty()) std::cout << "granflow status: " << slurm_error << "\n";
  return 0;
}

int cmd_clean(const std::vector<std::string>& args) {
  if (std::none_of(args.begin(), args.end(),
                   [](const std::string& a) { return !a.empty() && a[0] != '-'; }) &&
      std::find(args.begin(), args.end(), "--help") == args.end())
    throw InputError(
        "give the study's MANIFEST (clean deletes its work directory; it "
        "does not guess which)");
  po::options_description o("granflow clean");
  o.add_options()("partial-only", po::bool_switch(),
                  "remove only interrupted tasks' partial directories")(
      "intermediates", po::bool_switch(),
      "keep every result, remove only the configurations and sample files of finished "
      "simulation tasks whose readers are all finished (make reruns one only if a task that "
      "needs it runs)");
  po::variables_map vm;
  if (!parse_study_command(
          args, o, vm,
          "Usage: granflow clean [MANIFEST] [--partial-only | --intermediates] [--work DIR]\n\n"
          "Removes the study's work directory (finished tasks, partial tasks)."))
    return 0;
  if (vm["partial-only"].as<bool>() && vm["intermediates"].as<bool>())
    throw InputError("--partial-only and --intermediates: give one of them");
  Loaded l = load(vm);
  wf::RealFileSystem fs;
  if (vm["intermediates"].as<bool>()) {
    if (!fs.exists(l.work.marker()))
      throw InputError(l.work.root + " is not a work directory of granflow make (it has no " +
                       ".granflow-work); nothing to prune");
    wf::WorkLock lock(l.work.lock());
    const wf::PruneResult r = wf::prune_intermediates(l.graph, l.work, fs);
    std::cout << "granflow clean: pruned the intermediate outputs of " << r.tasks
              << " finished tasks (" << std::fixed << std::setprecision(1)
              << static_cast<double>(r.bytes) / 1e6 << " MB) in " << l.work.root
              << "; every result and record stays, and make reruns a pruned task only if a "
                 "task that needs its outputs runs\n";
    return 0;
  }
  if (!fs.exists(l.work.root)) {
    std::cout << "granflow clean: nothing to remove (" << l.work.root << " does not exist)\n";
    return 0;
  }
  if (!fs.exists(l.work.marker()))
    throw InputError(l.work.root +
                     " was not made by granflow make (it has no .granflow-work); refusing to "
                     "delete it");
  {
    wf::WorkLock lock(l.work.lock());
    fs.remove_all(vm["partial-only"].as<bool>() ? l.work.partial() : l.work.tasks());
    if (!vm["partial-only"].as<bool>()) {
      fs.remove_all(l.work.partial());
      fs.remove_all(l.work.marker());
      lock.remove_file();  // last, still holding it
    }
  }
  // Only what granflow wrote is gone; the directory itself goes only if nothing else is in
  // it (a make that started meanwhile, or a user's file, keeps it).
  std::error_code ec;
  if (!vm["partial-only"].as<bool>()) std::filesystem::remove(l.work.root, ec);
  if (!vm["partial-only"].as<bool>() && fs.exists(l.work.root))
    std::cout << "granflow clean: removed granflow's files from " << l.work.root
              << " (other files are in it; it stays)\n";
  else
    std::cout << "granflow clean: removed "
              << (vm["partial-only"].as<bool>() ? l.work.partial() : l.work.root) << "\n";
  return 0;
}

namespace {
/// "1 cell(s) x 4 state point(s)", or with cells of their own state points each cell's
/// reversal and steady-only counts.
std::string points_summary(const wf::Study& s) {
  if (std::all_of(s.cells.begin(), s.cells.end(),
                  [&](const wf::CellSpec& c) { return c.points == s.points; }))
    return std::to_string(s.cells.size()) + " cell(s) x " +
           std::to_string(s.points.pressures.size()) + " state point(s)";
  std::string out = std::to_string(s.cells.size()) + " cell(s), state points per cell (";
  for (std::size_t i = 0; i < s.cells.size(); ++i)
    out += (i ? ", " : "") + s.cells[i].name + ": " +
           std::to_string(s.cells[i].points.pressures.size()) + " + " +
           std::to_string(s.cells[i].points.steady_pressures.size()) + " steady-only";
  return out + ")";
}
}  // namespace

int cmd_validate(const std::vector<std::string>& args) {
  if (args.size() == 1 && args[0] == "--schema-markdown") {  // the table of docs/manifest.md
    std::cout << wf::schema_markdown();
    return 0;
  }
  po::options_description o("granflow validate");
  po::variables_map vm;
  if (!parse_study_command(args, o, vm,
                           "Usage: granflow validate MANIFEST | --schema-markdown\n\nChecks a "
                           "manifest; exit 2 naming the key on error. --schema-markdown "
                           "prints\nthe reference table of docs/manifest.md."))
    return 0;
  Loaded l = load(vm);
  std::size_t counts[4] = {0, 0, 0, 0};  // prepare, steady, reversal, the rest
  for (const wf::Task& t : l.graph.tasks)
    counts[t.kind == "prepare" ? 0 : t.kind == "steady" ? 1 : t.kind == "reversal" ? 2 : 3]++;
  std::cout << (vm.count("manifest") ? vm["manifest"].as<std::string>() : kDefaultManifestName)
            << ": valid (schema " << wf::kManifestSchema << "), study '" << l.study.name
            << "': " << points_summary(l.study) << "; " << l.graph.tasks.size() << " tasks ("
            << counts[0] << " prepare, " << counts[1] << " steady, " << counts[2]
            << " reversal chunks, " << counts[3] << " analysis)\n";
  return 0;
}

int cmd_report(const std::vector<std::string>& args) {
  po::options_description o("granflow report");
  po::variables_map vm;
  if (!parse_study_command(
          args, o, vm,
          "Usage: granflow report [MANIFEST] [--work DIR] [--reports DIR]\n\n"
          "Regenerates reports/<study>/ from the finished tasks, without running any\n"
          "simulation (it is also the last task of granflow make)."))
    return 0;
  Loaded l = load(vm);
  wf::RealFileSystem fs;
  const std::size_t r = l.graph.report();
  if (r == l.graph.tasks.size()) throw InputError("the study has no report task");
  const auto status = wf::scan(l.graph, l.work, fs);
  std::string missing;
  for (std::size_t i : wf::select_tasks(l.graph, {"report"}))
    if (i != r && !status[i].up_to_date())
      missing += "\n  " + l.graph.tasks[i].kind + " " + l.graph.tasks[i].label;
  if (!missing.empty())
    throw InputError("these tasks are not finished (run granflow make " +
                     (vm.count("manifest") ? vm["manifest"].as<std::string>() : "") +
                     "):" + missing);
  wf::WorkLock lock(l.work.lock());
  const wf::Task& t = l.graph.tasks[r];
  fs.remove_all(l.work.done_dir(t));
  const std::string dir = l.work.partial_dir(t);
  fs.make_dirs(dir);
  fs.write_atomic(dir + "/task.json", wf::task_json(l.graph, r, l.work).dump(2) + "\n");
  wf::run_task(dir, fs);
  std::cout << "granflow report: " << l.work.reports << "/report.md\n";
  return 0;
}

int cmd_task(const std::vector<std::string>& args) {
  if (args.size() != 1 || args[0] == "--help" || args[0] == "-h") {
    std::cout << "Usage: granflow task PARTIAL_DIR\n\nRuns one task from its task.json (what the "
                 "executors "
                 "launch; see granflow make).\n";
    return args.size() == 1 ? 0 : 2;
  }
  wf::RealFileSystem fs;
  // One process per task: a second `granflow task` on the same directory is refused while
  // this one runs (the lock beside the directory, so none of it lands in the results).
  std::string dir = args[0];
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  wf::WorkLock lock(dir + ".lock", "task " + dir, 2000);
  wf::run_task(dir, fs);
  lock.remove_file();
  return 0;
}

}  // namespace granflow::cli
