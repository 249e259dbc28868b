#pragma once
/// \file runner.hpp
/// `granflow make`: select the tasks (targets and their inputs), scan them, and run the
/// ones that are not up to date, independent ones in parallel, each as its own process
/// (`granflow task DIR`), so a failing task never takes the runner down.
#include <iosfwd>
#include <string>
#include <vector>

#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/system.hpp"
#include "granflow/workflow/workspace.hpp"

namespace granflow::workflow {

struct MakeOptions {
  int jobs = 1;                       ///< tasks at once (local executor)
  bool dry_run = false;               ///< list what would run, with reasons and cost
  bool explain = false;               ///< say for every task why it is or is not up to date
  bool keep_going = false;            ///< on a failure, run what does not depend on it
  std::vector<std::string> targets;   ///< labels, label prefixes or kinds; empty: all
  double particle_steps_per_s = 3e7;  ///< engine speed for cost estimates (one core)
  bool terminal = false;              ///< redraw progress lines (stderr is a terminal)
  std::string granflow;               ///< executable that runs `task` (default: this one)
  std::string executor = "local";     ///< local (make) | slurm (make_slurm in slurm.hpp)
};

/// The tasks selected by the targets, with their inputs, in graph order. InputError names
/// a target that matches nothing.
std::vector<std::size_t> select_tasks(const TaskGraph& g, const std::vector<std::string>& targets);

/// A cost in core-hours as text, in core-s, core-min or core-h as fits.
std::string format_core_hours(double core_hours);

/// Runs make; returns 0 when every selected task is up to date at the end, 1 otherwise.
int make(const TaskGraph& g, const Workspace& w, FileSystem& fs, ProcessRunner& runner,
         const MakeOptions& options, std::ostream& out);

/// Speed of the engine in mobile particle-steps per second: from finished tasks' records if
/// there are any, else measured on a small sheared wall cell (about half a second).
double engine_speed(const TaskGraph& g, const Workspace& w, const FileSystem& fs);

}  // namespace granflow::workflow
