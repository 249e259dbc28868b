#pragma once
/// \file runner.hpp
/// `granflow make`: select the tasks (targets and their inputs), scan them, and run the
/// ones that are not up to date, independent ones in parallel, each as its own process
/// (`granflow task DIR`), so a failing task never takes the runner down.
#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/system.hpp"
#include "granflow/workflow/workspace.hpp"

namespace granflow::workflow {

/// Expected seconds of each task on one core, from what finished tasks took: a kind that
/// steps the engine costs its particle-steps (the task's estimate, flowing disks x steps)
/// over that kind's recorded speed; a kind that does not (aggregate, fit, report) its
/// recorded mean. `--speed` overrides the speed of every stepping kind; the
/// micro-benchmark is the fallback when nothing that steps is recorded.
struct CostModel {
  std::map<std::string, double> speed;    ///< kind -> particle-steps/s on one core
  std::map<std::string, double> seconds;  ///< kind -> mean seconds of a task that does not step
  double default_speed = 3e7;             ///< stepping kinds with no recorded speed
  std::string source;                     ///< where the figures came from, for people
  double task_seconds(const Task& t) const;
};

/// Reads every finished task of the work directories \a dirs (task.json: kind and
/// particle_steps; record.json: seconds). \a speed > 0 is `--speed`. With no recorded task
/// that steps and no `--speed`, \a benchmark() gives the default speed.
CostModel cost_model(const std::vector<std::string>& dirs, const FileSystem& fs, double speed,
                     const std::function<double()>& benchmark);

/// For each task of \a todo (graph indices), its cost plus the longest chain of costs of
/// the tasks in \a todo that wait on it: the critical-path priority (ninja, Snakemake).
/// Indexed like g.tasks; 0 for tasks not in \a todo.
std::vector<double> remaining_path(const TaskGraph& g, const std::vector<std::size_t>& todo,
                                   const CostModel& cost);

/// Which ready task make starts when several could (`make --order`).
enum class Order {
  /// Longest remaining path first (ninja, Snakemake): the wall time approaches
  /// max(critical path, total / jobs), but chains of similar length advance side by side
  /// and finish together, at the end.
  kCriticalPath,
  /// A chain already started goes on first (a task that reads a simulation's output: the
  /// steady run after its preparation, the next chunk after the last), longest remaining
  /// path first among those, then among the new ones: state points finish one after
  /// another, in the order their chains started (longest first), so a study stopped or
  /// moved early has whole state points, and their chunks can be pruned. Costs wall time
  /// only when more chains of similar length than cores wait: the plan says how much.
  kDepthFirst,
};
const char* to_string(Order o);
/// "critical-path" | "depth-first"; InputError naming the value and the allowed ones.
Order parse_order(const std::string& text);

/// What a run of \a todo costs: the total in core-seconds, the critical path, and the wall
/// time of a list schedule on \a jobs cores that starts the ready tasks in \a order (what
/// `make` does).
struct Plan {
  double total = 0.0, critical_path = 0.0, wall = 0.0;
};
Plan plan(const TaskGraph& g, const std::vector<std::size_t>& todo, const CostModel& cost, int jobs,
          Order order = Order::kCriticalPath);

struct MakeOptions {
  int jobs = 1;                        ///< tasks at once (local executor)
  bool dry_run = false;                ///< list what would run, with reasons and cost
  bool explain = false;                ///< say for every task why it is or is not up to date
  bool keep_going = false;             ///< on a failure, run what does not depend on it
  std::vector<std::string> targets;    ///< labels, label prefixes or kinds; empty: all
  CostModel cost;                      ///< task costs: the dry run's estimate, the run's order
  bool terminal = false;               ///< redraw progress lines (stderr is a terminal)
  std::string granflow;                ///< executable that runs `task` (default: this one)
  std::string executor = "local";      ///< local (make) | slurm (make_slurm in slurm.hpp)
  Order order = Order::kCriticalPath;  ///< which ready task starts first (local executor)
};

/// The tasks selected by the targets, with their inputs, in graph order. InputError names
/// a target that matches nothing.
std::vector<std::size_t> select_tasks(const TaskGraph& g, const std::vector<std::string>& targets);

/// The tasks of \a selected that are not up to date in \a status, in order; with \a explain
/// (make --explain) every selected task's state and reason to \a out first. Both executors.
std::vector<std::size_t> tasks_to_run(const TaskGraph& g, const std::vector<std::size_t>& selected,
                                      const std::vector<TaskStatus>& status, bool explain,
                                      std::ostream& out);

/// A cost in core-hours as text, in core-s, core-min or core-h as fits.
std::string format_core_hours(double core_hours);

/// A wall time in seconds as text, in s, min or h as fits.
std::string format_duration(double seconds);

/// Runs make; returns 0 when every selected task is up to date at the end, 1 otherwise.
int make(const TaskGraph& g, const Workspace& w, FileSystem& fs, ProcessRunner& runner,
         const MakeOptions& options, std::ostream& out);

/// Speed of the engine in mobile particle-steps per second, measured on a small sheared
/// wall cell (about a second): the cost model's fallback.
double benchmark_engine_speed();

}  // namespace granflow::workflow
