#include "granflow/workflow/runner.hpp"

#include <algorithm>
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
#include "granflow/workflow/progress.hpp"
#include "granflow/workflow/report.hpp"
#include "granflow/workflow/task_kinds.hpp"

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

std::string format_duration(double seconds) {
  char buf[64];
  if (seconds < 60.0)
    std::snprintf(buf, sizeof buf, "%.0f s", seconds);
  else if (seconds < 3600.0)
    std::snprintf(buf, sizeof buf, "%.1f min", seconds / 60.0);
  else
    std::snprintf(buf, sizeof buf, "%.2f h", seconds / 3600.0);
  return buf;
}

namespace {

/// The last \a lines lines of the log written since byte \a from (the log is appended to by
/// every attempt of a task; a failure shows its own attempt's lines only).
std::string tail_of(const FileSystem& fs, const std::string& path, std::size_t lines,
                    std::uint64_t from) {
  std::string text;
  try {
    text = fs.read(path);
  } catch (const std::exception&) {
    return "  (no log)\n";
  }
  text.erase(0, std::min<std::size_t>(from, text.size()));
  if (text.empty()) return "  (nothing in the log from this attempt)\n";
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
      throw InputError("target '" + target + "' matches no task; targets are kinds (" +
                       task_kind_names() +
                       "), labels or label prefixes such as H1/P_e=100 (granflow status lists "
                       "them)");
  }
  for (std::size_t i = g.tasks.size(); i-- > 0;)  // inputs come before their users
    if (want[i])
      for (std::size_t in : g.tasks[i].inputs) want[in] = true;
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (want[i]) out.push_back(i);
  return out;
}

std::vector<std::size_t> tasks_to_run(const TaskGraph& g, const std::vector<std::size_t>& selected,
                                      const std::vector<TaskStatus>& status, bool explain,
                                      std::ostream& out) {
  std::vector<std::size_t> todo;
  for (std::size_t i : selected)
    if (!status[i].up_to_date()) todo.push_back(i);
  if (explain)
    for (std::size_t i : selected)
      out << g.tasks[i].label << " [" << g.tasks[i].kind << "]: " << status[i].reason << "\n";
  return todo;
}

double CostModel::task_seconds(const Task& t) const {
  if (task_kind(t.kind).steps) {
    const auto it = speed.find(t.kind);
    return t.particle_steps / (it != speed.end() ? it->second : default_speed);
  }
  const auto it = seconds.find(t.kind);
  return it != seconds.end() ? it->second : 0.0;
}

CostModel cost_model(const std::vector<std::string>& dirs, const FileSystem& fs, double speed,
                     const std::function<double()>& benchmark) {
  std::map<std::string, std::pair<double, double>> stepping;  // kind -> steps, seconds
  std::map<std::string, std::pair<double, int>> other;        // kind -> seconds, tasks
  std::map<std::string, int> count;
  int cpu_based = 0;  // records priced by their CPU time
  for (const std::string& dir : dirs) {
    const std::string tasks = dir + "/tasks";
    if (!fs.exists(tasks)) continue;
    for (const std::string& name : fs.list(tasks)) {
      const std::string d = tasks + "/" + name;
      if (!fs.exists(d + "/record.json") || !fs.exists(d + "/task.json")) continue;
      const json t = json::parse(fs.read(d + "/task.json"), nullptr, false);
      const json r = json::parse(fs.read(d + "/record.json"), nullptr, false);
      if (!t.is_object() || !r.is_object() || !t.contains("kind") || !t["kind"].is_string() ||
          !r.contains("seconds") || !r["seconds"].is_number() ||
          (t.contains("particle_steps") && !t["particle_steps"].is_number()))
        continue;  // damaged: make redoes it; it says nothing about speed
      const std::string kind = t["kind"].get<std::string>();
      const TaskKind* known = find_task_kind(kind);
      if (known == nullptr) continue;  // a kind of another granflow
      // The CPU time of the work the task rests on (over its attempts: a task resumed from a
      // checkpoint took more wall time than its last attempt's, and on a loaded machine
      // more than it cost); records of an older granflow have only the last attempt's wall.
      const bool cpu = r.contains("cpu_seconds") && r["cpu_seconds"].is_number() &&
                       r["cpu_seconds"].get<double>() > 0.0;
      cpu_based += cpu;
      const double steps = t.value("particle_steps", 0.0),
                   sec = cpu ? r["cpu_seconds"].get<double>() : r["seconds"].get<double>();
      if (known->steps) {
        stepping[kind].first += steps;
        stepping[kind].second += sec;
      } else {
        other[kind].first += sec;
        ++other[kind].second;
      }
      ++count[kind];
    }
  }
  CostModel c;
  for (const auto& [kind, v] : other) c.seconds[kind] = v.first / v.second;
  double all_steps = 0.0, all_seconds = 0.0;
  std::string recorded;
  for (const auto& [kind, v] : stepping) {
    if (!(v.second > 0.0)) continue;
    c.speed[kind] = v.first / v.second;
    all_steps += v.first;
    all_seconds += v.second;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s%s %.3g (%d tasks)", recorded.empty() ? "" : ", ",
                  kind.c_str(), c.speed[kind], count[kind]);
    recorded += buf;
  }
  char buf[160];
  if (speed > 0.0) {
    c.speed.clear();
    c.default_speed = speed;
    std::snprintf(buf, sizeof buf, "--speed %.3g particle-steps/s per core", speed);
    c.source = buf;
  } else if (all_seconds > 0.0) {
    // A stepping kind with nothing recorded yet goes at the pooled speed of the others.
    c.default_speed = all_steps / all_seconds;
    int tasks = 0;
    for (const auto& [kind, n] : count) tasks += n;
    c.source = "the recorded speed of finished tasks, particle-steps/s per core (" +
               std::string(cpu_based == tasks ? "CPU time"
                           : cpu_based == 0   ? "wall time: records without CPU time"
                                              : "CPU time, wall time where a record has none") +
               "): " + recorded;
  } else {
    c.default_speed = benchmark();
    std::snprintf(
        buf, sizeof buf,
        "a 2-s micro-benchmark of the H1 cell on this machine now, by its CPU time (no finished "
        "task that steps; --speed sets it): %.3g particle-steps/s per core",
        c.default_speed);
    c.source = buf;
  }
  return c;
}

std::vector<double> remaining_path(const TaskGraph& g, const std::vector<std::size_t>& todo,
                                   const CostModel& cost) {
  std::vector<double> path(g.tasks.size(), 0.0);
  std::vector<bool> in(g.tasks.size(), false);
  for (std::size_t i : todo) in[i] = true;
  // Users come after their inputs: one pass backwards.
  std::vector<double> longest_user(g.tasks.size(), 0.0);
  for (std::size_t i = g.tasks.size(); i-- > 0;) {
    if (!in[i]) continue;
    path[i] = cost.task_seconds(g.tasks[i]) + longest_user[i];
    for (std::size_t input : g.tasks[i].inputs)
      longest_user[input] = std::max(longest_user[input], path[i]);
  }
  return path;
}

namespace {

/// The tasks of \a todo in the order make prefers them when several are ready: the tasks
/// that step no simulation first (aggregates, fits, a report: seconds each; run as soon as
/// they can, a finished state point is folded at once, so its chunks' samples can be pruned
/// and a study stopped early has what it measured), then the longest remaining path first,
/// graph order among equals.
std::vector<std::size_t> by_priority(const TaskGraph& g, const std::vector<std::size_t>& todo,
                                     const std::vector<double>& path) {
  std::vector<std::size_t> order = todo;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool sa = task_kind(g.tasks[a].kind).steps, sb = task_kind(g.tasks[b].kind).steps;
    if (sa != sb) return !sa;
    return path[a] > path[b];
  });
  return order;
}

/// True if \a i continues a chain already started (make --order depth-first): it steps no
/// simulation (aggregates, fits, a report: they go first anyway), or it reads the output of
/// one that does (a steady run, a reversal chunk).
bool continues_chain(const TaskGraph& g, std::size_t i) {
  const Task& t = g.tasks[i];
  if (!task_kind(t.kind).steps) return true;
  return std::any_of(t.inputs.begin(), t.inputs.end(),
                     [&](std::size_t in) { return task_kind(g.tasks[in].kind).steps; });
}

/// The passes over the priority list in which make starts ready tasks: depth-first first
/// offers the free cores to the tasks that continue a chain, then to all.
std::vector<bool> passes(Order order) {
  return order == Order::kDepthFirst ? std::vector<bool>{true, false} : std::vector<bool>{false};
}

}  // namespace

const char* to_string(Order o) { return o == Order::kDepthFirst ? "depth-first" : "critical-path"; }

Order parse_order(const std::string& text) {
  if (text == "depth-first") return Order::kDepthFirst;
  if (text == "critical-path") return Order::kCriticalPath;
  throw InputError("--order: '" + text + "' is not an order; allowed: critical-path, depth-first");
}

Plan plan(const TaskGraph& g, const std::vector<std::size_t>& todo, const CostModel& cost, int jobs,
          Order order) {
  Plan p;
  const std::vector<double> path = remaining_path(g, todo, cost);
  std::vector<bool> in(g.tasks.size(), false);
  for (std::size_t i : todo) {
    in[i] = true;
    p.total += cost.task_seconds(g.tasks[i]);
    p.critical_path = std::max(p.critical_path, path[i]);
  }
  // The local executor's list schedule, simulated: at each moment the ready tasks take the
  // free cores in make's order.
  std::vector<double> end(g.tasks.size(), -1.0);  // finish time; -1: not yet
  std::vector<std::pair<double, std::size_t>> running;
  std::vector<std::size_t> waiting = by_priority(g, todo, path);
  double now = 0.0;
  while (!waiting.empty() || !running.empty()) {
    for (const bool chains_only : passes(order))
      for (auto it = waiting.begin();
           it != waiting.end() && static_cast<int>(running.size()) < jobs;) {
        bool ready = !chains_only || continues_chain(g, *it);
        for (std::size_t input : g.tasks[*it].inputs)
          ready = ready && (!in[input] || end[input] >= 0.0);
        if (ready) {
          running.push_back({now + cost.task_seconds(g.tasks[*it]), *it});
          it = waiting.erase(it);
        } else {
          ++it;
        }
      }
    if (running.empty()) break;  // cannot happen in a graph without cycles
    const auto first = std::min_element(running.begin(), running.end());
    now = first->first;
    end[first->second] = now;
    running.erase(first);
  }
  p.wall = now;
  return p;
}

double benchmark_engine_speed() {
  // No history: what the tasks simulate, the paper's H1 cell (N = 800, L = 45 d; a smaller
  // cell runs faster per particle-step: N = 300, L = 15 d priced the quick study at 34.8
  // core-min against the 45.2 its tasks took), compressed under P_e = 100 at k_n / P =
  // 1e4, then timed in steady shear for 0.3 s of CPU time (about 2 s in all).
  WallCellSpec spec;
  spec.flowing = 800;
  spec.length = 45.0;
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
  // Timed by the thread's CPU time: on a loaded machine the wall clock would price the
  // whole study by the share of a core the benchmark got.
  const double t0 = thread_cpu_seconds();
  std::uint64_t n = 0;
  while (thread_cpu_seconds() - t0 < 0.3) {
    sim.run(500);
    n += 500;
  }
  return static_cast<double>(sim.flowing_count()) * static_cast<double>(n) /
         (thread_cpu_seconds() - t0);
}

int make(const TaskGraph& g, const Workspace& w, FileSystem& fs, ProcessRunner& runner,
         const MakeOptions& o, std::ostream& out) {
  if (o.executor != "local")
    throw InputError("make() is the local executor; --executor " + o.executor +
                     " has its own entry point (slurm: make_slurm)");
  const std::vector<std::size_t> selected = select_tasks(g, o.targets);
  const std::vector<TaskStatus> status = scan(g, w, fs);
  const std::vector<std::size_t> todo = tasks_to_run(g, selected, status, o.explain, out);
  if (o.dry_run) {
    for (std::size_t i : todo)
      out << "would run " << g.tasks[i].kind << " " << g.tasks[i].label << ": " << status[i].reason
          << " (~" << format_core_hours(o.cost.task_seconds(g.tasks[i]) / 3600.0) << ")\n";
    const Plan p = plan(g, todo, o.cost, o.jobs, o.order);
    const Order other = o.order == Order::kDepthFirst ? Order::kCriticalPath : Order::kDepthFirst;
    out << todo.size() << " of " << selected.size() << " tasks would run, estimated "
        << format_core_hours(p.total / 3600.0) << "; critical path "
        << format_duration(p.critical_path) << ", expected wall time " << format_duration(p.wall)
        << " at -j " << o.jobs << " (--order " << to_string(o.order) << "; " << to_string(other)
        << ": " << format_duration(plan(g, todo, o.cost, o.jobs, other).wall) << ")\ncosts from "
        << o.cost.source << "\n";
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
  std::map<std::size_t, Eta> eta;  // the time left of each running task, from its progress
  std::map<std::size_t, std::uint64_t> log_start;  // the log's size when the attempt started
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
  // Ready tasks start longest remaining path first, so that a long chain (the densest state
  // point's reversal chunks) does not start last and run alone at the end; depth-first, a
  // started chain goes on before a new one starts.
  const std::vector<std::size_t> order = by_priority(g, todo, remaining_path(g, todo, o.cost));
  for (;;) {
    // Every task downstream of a failure is skipped, to the end of its chain (the list puts
    // the analyses before the simulations they wait on, so one sweep is not enough).
    for (bool more = true; more;) {
      more = false;
      for (std::size_t i : order)
        if (state[i] == Run::kWaiting && input_failed(i)) {
          state[i] = Run::kSkipped;
          more = true;
        }
    }
    for (const bool chains_only : passes(o.order))
      for (std::size_t i : order) {
        Run& s = state[i];
        if (stop || s != Run::kWaiting || static_cast<int>(running.size()) >= o.jobs ||
            !input_ready(i) || (chains_only && !continues_chain(g, i)))
          continue;
        const Task& t = g.tasks[i];
        if (status[i].replaces_done_dir()) fs.remove_all(w.done_dir(t));
        const std::string dir = w.partial_dir(t);
        fs.make_dirs(dir);
        fs.write_atomic(dir + "/task.json", task_json(g, i, w).dump(2) + "\n");
        if (fs.exists(dir + "/failed.json")) fs.remove_all(dir + "/failed.json");
        const std::optional<FileStat> log = fs.stat(dir + "/log.txt");
        log_start[i] = log ? log->size : 0;
        const int h = runner.start({exe, "task", dir}, dir + "/log.txt");
        running[h] = i;
        started[i] = Clock::now();
        eta[i] = Eta{};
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
        const std::optional<double> read = read_progress(w.partial_dir(g.tasks[i]), fs);
        const double f = read.value_or(0.0);
        const double el = std::chrono::duration<double>(Clock::now() - started[i]).count();
        // No file yet or none readable: no observation (a 0 would start the estimate over).
        const std::optional<double> left = read ? eta[i].update(el, f) : std::nullopt;
        char eta_text[32] = "     ?";
        if (left) std::snprintf(eta_text, sizeof eta_text, "%6.0f", *left);
        char buf[200];
        std::snprintf(buf, sizeof buf, "\033[K  %-9s %-32s %5.1f%%  ETA %s s\n",
                      g.tasks[i].kind.c_str(), g.tasks[i].label.c_str(), 100.0 * f, eta_text);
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
      if (fs.exists(w.partial_dir(t)))  // for status and the next make: failed, not interrupted
        fs.write_atomic(w.partial_dir(t) + "/failed.json",
                        json{{"exit", code}, {"at", now_iso8601()}, {"seconds", el}}.dump() + "\n");
      out << "FAILED   " << t.kind << " " << t.label << " (exit " << code
          << "); log: " << w.partial_dir(t) << "/log.txt\n"
          << tail_of(fs, w.partial_dir(t) + "/log.txt", 6, log_start[i]);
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
