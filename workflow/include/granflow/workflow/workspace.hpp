#pragma once
/// \file workspace.hpp
/// The work directory of a study and what it records:
///   work/<study>/tasks/<dir>/     a finished task: its outputs and record.json, renamed
///                                 into place in one step when the task completes;
///   work/<study>/partial/<dir>/   a task being run or interrupted: task.json, log.txt,
///                                 progress, checkpoints; a rerun resumes from them;
///   work/<study>/lock             the running `granflow make` (pid, host, start).
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

struct Workspace {
  explicit Workspace(std::string root_dir = "", std::string report_dir = "")
      : root(std::move(root_dir)), reports(std::move(report_dir)) {}
  std::string root;     ///< work/<study>
  std::string reports;  ///< reports/<study>: where the report task publishes
  std::string tasks() const { return root + "/tasks"; }
  std::string partial() const { return root + "/partial"; }
  std::string done_dir(const Task& t) const { return tasks() + "/" + t.dir(); }
  std::string partial_dir(const Task& t) const { return partial() + "/" + t.dir(); }
  std::string lock() const { return root + "/lock"; }
  /// Written by `make` into every work directory it uses: `clean` deletes only directories
  /// that hold it.
  std::string marker() const { return root + "/.granflow-work"; }
};

/// Why a task is or is not up to date.
enum class TaskState {
  kDone,           ///< finished, record and outputs intact
  kNew,            ///< never run with this label
  kParamsChanged,  ///< a task of this label ran with other parameters
  kInputChanged,   ///< ... with other inputs
  kCodeChanged,    ///< ... with another engine version
  kIncomplete,     ///< started and interrupted (resumes from its checkpoint)
  kCorrupt,        ///< its directory is damaged (record missing, an output changed)
};
const char* to_string(TaskState s);

struct TaskStatus {
  TaskState state = TaskState::kNew;
  std::string reason;  ///< one line, e.g. "parameters changed: material.restitution 0.5 -> 0.6"
  bool up_to_date() const { return state == TaskState::kDone; }
};

/// The status of every task of the graph, from the files alone.
std::vector<TaskStatus> scan(const TaskGraph& g, const Workspace& w, const FileSystem& fs);

/// The task description a task process reads from its partial directory.
nlohmann::json task_json(const TaskGraph& g, std::size_t index, const Workspace& w);

/// The record of a finished task (written last, into the partial directory, before the rename).
nlohmann::json make_record(const nlohmann::json& task, const std::vector<std::string>& outputs,
                           const std::string& dir, const FileSystem& fs, const std::string& start,
                           double seconds);

/// An exclusive lock on a work directory. A lock left by a killed run on this host is taken
/// over; a live one is refused with InputError naming its pid, host and start.
class WorkLock {
 public:
  explicit WorkLock(const std::string& path);
  WorkLock(const WorkLock&) = delete;
  WorkLock& operator=(const WorkLock&) = delete;
  ~WorkLock();
  bool took_over() const { return took_over_; }  ///< true if a stale lock was replaced

 private:
  std::string path_;
  bool took_over_ = false;
};

}  // namespace granflow::workflow
