#include "granflow/workflow/runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/workflow/report.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

}  // namespace

std::string format_core_hours(double core_hours) {
  char buf[64];
  if (core_hours < 1.0 / 60.0)
    std::snprintf(buf, sizeof buf, "%.0f core-s", core_hours * 3600.0);
  else if (core_hours < 1.0)
    std::snprintf(buf, sizeof buf, "%.1f core-min", core_hours * 60.0);
  else
    std::snprintf(buf, sizeof buf, "%.2f core-h", core_hours);
  return buf;
}

namespace {

std::string tail_of(const FileSystem& fs, const std::string& path, std::size_t lines) {
  std::string text;
  try {
    text = fs.read(path);
  } catch (const std::exception&) {
    return "  (no log)\n";
  }
  std::size_t pos = text.size(), found = 0;
  while (pos > 0 && found <= lines) {
    pos = text.rfind('\n', pos - 1);
    if (pos == std::string::npos) {
      pos = 0;
      break;
    }
    ++found;
  }
  std::istringstream in(text.substr(pos));
  std::string out, line;
  while (std::getline(in, line))
    if (!line.empty()) out += "  | " + line + "\n";
  return out;
}

}  // namespace

std::vector<std::size_t> select_tasks(const TaskGraph& g, const std::vector<std::string>& targets) {
  std::vector<bool> want(g.tasks.size(), targets.empty());
  for (const std::string& target : targets) {
    bool any = false;
    for (std::size_t i = 0; i < g.tasks.size(); ++i) {
      const Task& t = g.tasks[i];
      if (t.kind == target || t.label == target || t.label.rfind(target + "/", 0) == 0 ||
          t.dir() == target || (target.size() >= 8 && t.id.rfind(target, 0) == 0)) {
        want[i] = true;
        any = true;
      }
    }
    if (!any)
      throw InputError(
          "target '" + target +
          "' matches no task; targets are kinds (prepare, steady, reversal), labels or label "
          "prefixes such as H1/P_e=100 (granflow status lists them)");
  }
  for (std::size_t i = g.tasks.size(); i-- > 0;)  // inputs come before their users
    if (want[i])
      for (std::size_t in : g.tasks[i].inputs) want[in] = true;
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (want[i]) out.push_back(i);
  return out;
}

double engine_speed(const TaskGraph& g, const Workspace& w, const FileSystem& fs) {
  double steps = 0.0, seconds = 0.0;
  for (const Task& t : g.tasks) {
    const std::string record = w.done_dir(t) + "/record.json";
    if (!fs.exists(record)) continue;
    try {
      const json r = json::parse(fs.read(record));
      steps += t.particle_steps;
      seconds += r["seconds"].get<double>();
    } catch (const std::exception&) {
    }
  }
  if (seconds > 1.0) return steps / seconds;
  // No history: what the tasks simulate, small: a wall cell compressed under P_e = 100 at
  // k_n / P = 1e4, then timed in steady shear for about 0.3 s (about a second in all).
  WallCellSpec spec;
  spec.flowing = 300;
  spec.length = 15.0;
  Material stiff;
  stiff.stiffness = 1e6;
  Simulation pre(make_wall_cell(spec), ContactModel::make(stiff));
  pre.set_pressure_control(true, 100.0, 2.0);
  pre.set_shear_rate_follow(1.0);
  pre.run(static_cast<std::uint64_t>(8.0 / pre.dt()));
  Configuration c = pre.configuration();
  c.list_x.clear();
  c.list_y.clear();
  Simulation sim(std::move(c), ContactModel::make(stiff));
  sim.set_wall_speed(0.5 * sim.cell().flow_height());
  sim.run(500);
  const auto t0 = Clock::now();
  std::uint64_t n = 0;
  while (std::chrono::duration<double>(Clock::now() - t0).count() < 0.3) {
    sim.run(500);
    n += 500;
  }
  return static_cast<double>(sim.flowing_count()) * static_cast<double>(n) /
         std::chrono::duration<double>(Clock::now() - t0).count();
}

int make(const TaskGraph& g, const Workspace& w, FileSystem& fs, ProcessRunner& runner,
         const MakeOptions& o, std::ostream& out) {
  if (o.executor != "local")
    throw InputError("make() is the local executor; --executor " + o.executor +
                     " has its own entry point (slurm: make_slurm)");
  const std::vector<std::size_t> selected = select_tasks(g, o.targets);
  const std::vector<TaskStatus> status = scan(g, w, fs);
  std::vector<std::size_t> todo;
  for (std::size_t i : selected)
    if (!status[i].up_to_date()) todo.push_back(i);
  if (o.explain)
    for (std::size_t i : selected)
      out << g.tasks[i].label << " [" << g.tasks[i].kind << "]: " << status[i].reason << "\n";
  if (o.dry_run) {
    double total = 0.0;
    for (std::size_t i : todo) {
      const double hours = g.tasks[i].particle_steps / o.particle_steps_per_s / 3600.0;
      total += hours;
      out << "would run " << g.tasks[i].kind << " " << g.tasks[i].label << ": " << status[i].reason
          << " (~" << format_core_hours(hours) << ")\n";
    }
    out << todo.size() << " of " << selected.size() << " tasks would run, estimated "
        << format_core_hours(total) << " at " << o.particle_steps_per_s
        << " particle-steps/s per core\n";
    return 0;
  }
  // A published report that is missing or was changed is put back from its finished task
  // (a make output like any other; Snakemake restores missing outputs the same way).
  if (!o.dry_run && !w.reports.empty())
    for (std::size_t i : selected)
      if (g.tasks[i].kind == "report" && status[i].up_to_date() &&
          !report_published(w.done_dir(g.tasks[i]) + "/report", w.reports, fs)) {
        publish_report(w.done_dir(g.tasks[i]) + "/report", w.reports, fs);
        out << "granflow make: restored the published report " << w.reports
            << " (it was missing or changed)\n";
      }
  if (todo.empty()) {
    out << "granflow make: nothing to do (" << selected.size() << " tasks up to date)\n";
    return 0;
  }
  // Local executor: a task starts when all its inputs are done; at most `jobs` at once.
  enum class Run { kWaiting, kRunning, kDone, kFailed, kSkipped };
  std::map<std::size_t, Run> state;
  for (std::size_t i : todo) state[i] = Run::kWaiting;
  std::map<int, std::size_t> running;  // process handle -> task
  std::map<std::size_t, Clock::time_point> started;
  bool stop = false;
  int failures = 0;
  const auto t0 = Clock::now();
  auto input_ready = [&](std::size_t i) {
    for (std::size_t in : g.tasks[i].inputs) {
      auto it = state.find(in);
      if (it != state.end() && it->second != Run::kDone) return false;
    }
    return true;
  };
  auto input_failed = [&](std::size_t i) {
    for (std::size_t in : g.tasks[i].inputs) {
      auto it = state.find(in);
      if (it != state.end() && (it->second == Run::kFailed || it->second == Run::kSkipped))
        return true;
    }
    return false;
  };
  const std::string exe = o.granflow.empty() ? self_executable() : o.granflow;
  std::size_t finished = 0;
  for (;;) {
    for (auto& [i, s] : state) {
      if (s == Run::kWaiting && input_failed(i)) s = Run::kSkipped;
      if (stop || s != Run::kWaiting || static_cast<int>(running.size()) >= o.jobs ||
          !input_ready(i))
        continue;
      const Task& t = g.tasks[i];
      if (status[i].state == TaskState::kCorrupt) fs.remove_all(w.done_dir(t));
      const std::string dir = w.partial_dir(t);
      fs.make_dirs(dir);
      fs.write_atomic(dir + "/task.json", task_json(g, i, w).dump(2) + "\n");
      const int h = runner.start({exe, "task", dir}, dir + "/log.txt");
      running[h] = i;
      started[i] = Clock::now();
      s = Run::kRunning;
      if (!o.terminal)
        out << "started  " << t.kind << " " << t.label << " (" << status[i].reason << ")\n"
            << std::flush;
    }
    if (running.empty()) break;
    const auto ended = runner.poll(500);
    if (o.terminal) {  // one line per running task with progress and ETA
      std::string lines;
      for (const auto& [h, i] : running) {
        double f = 0.0;
        try {
          f = std::stod(fs.read(w.partial_dir(g.tasks[i]) + "/progress"));
        } catch (const std::exception&) {
        }
        const double el = std::chrono::duration<double>(Clock::now() - started[i]).count();
        char buf[200];
        std::snprintf(buf, sizeof buf, "\033[K  %-9s %-32s %5.1f%%  ETA %6.0f s\n",
                      g.tasks[i].kind.c_str(), g.tasks[i].label.c_str(), 100.0 * f,
                      f > 0.01 ? el * (1.0 - f) / f : 0.0);
        lines += buf;
      }
      out << lines << "\033[" << running.size() << "A" << std::flush;
    }
    if (!ended) continue;
    const auto [h, code] = *ended;
    auto it = running.find(h);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    const Task& t = g.tasks[i];
    const double el = std::chrono::duration<double>(Clock::now() - started[i]).count();
    ++finished;
    if (o.terminal) out << "\033[J";
    if (code == 0 && fs.exists(w.done_dir(t) + "/record.json")) {
      state[i] = Run::kDone;
      char buf[64];
      std::snprintf(buf, sizeof buf, " (%.1f s)", el);
      out << "finished " << t.kind << " " << t.label << buf << "  [" << finished << "/"
          << todo.size() << "]\n";
    } else {
      state[i] = Run::kFailed;
      ++failures;
      out << "FAILED   " << t.kind << " " << t.label << " (exit " << code
          << "); log: " << w.partial_dir(t) << "/log.txt\n"
          << tail_of(fs, w.partial_dir(t) + "/log.txt", 6);
      if (!o.keep_going) stop = true;
    }
    out << std::flush;
  }
  std::size_t done = 0, skipped = 0, not_started = 0;
  for (const auto& [i, s] : state) {
    done += s == Run::kDone;
    skipped += s == Run::kSkipped;
    not_started += s == Run::kWaiting;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f s",
                std::chrono::duration<double>(Clock::now() - t0).count());
  out << "granflow make: " << done << " run, " << selected.size() - todo.size() << " up to date, "
      << failures << " failed";
  if (skipped) out << ", " << skipped << " skipped (their inputs failed)";
  if (not_started)
    out << ", " << not_started << " not started (stopped at the first failure; --keep-going)";
  out << "; wall time " << buf << "\n";
  return failures == 0 && not_started == 0 && skipped == 0 ? 0 : 1;
}

}  // namespace granflow::workflow
