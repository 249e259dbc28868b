#pragma once
/// \file workspace.hpp
/// The work directory of a study and what it records:
///   work/<study>/tasks/<dir>/     a finished task: its outputs and record.json, renamed
///                                 into place in one step when the task completes;
///   work/<study>/partial/<dir>/   a task being run or interrupted: task.json, log.txt,
///                                 progress, checkpoints; a rerun resumes from them;
///   work/<study>/lock             the running `granflow make` (pid, host, start).
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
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
  kCodeChanged,    ///< ... with another engine version, kind revision or code identity
  kIncomplete,     ///< started and interrupted (resumes from its checkpoint)
  kCorrupt,        ///< its directory is damaged (record missing, an output changed)
  kPruned,         ///< finished, its outputs pruned, and a task that needs them will run
};
const char* to_string(TaskState s);

struct TaskStatus {
  TaskState state = TaskState::kNew;
  std::string reason;  ///< one line, e.g. "parameters changed: material.restitution 0.5 -> 0.6"
  bool up_to_date() const { return state == TaskState::kDone; }
  /// Its finished directory stays in the way of the run that redoes it (damaged or pruned).
  bool replaces_done_dir() const {
    return state == TaskState::kCorrupt || state == TaskState::kPruned;
  }
};

/// `pruned.json` in a finished task's directory: the outputs `clean --intermediates` removed.
/// The record keeps their sizes and SHA-256, so a rerun can be checked against it.
constexpr const char* kPrunedFile = "pruned.json";

/// The status of every task of the graph, from the files alone. A finished task whose
/// outputs were pruned is up to date while every task that reads them is; when one of those
/// has to run, the pruned task is kPruned (it runs again first, to the same bytes), and so,
/// in turn, are the pruned tasks it reads.
std::vector<TaskStatus> scan(const TaskGraph& g, const Workspace& w, const FileSystem& fs);

/// What `granflow clean --intermediates` removed.
struct PruneResult {
  std::size_t tasks = 0;    ///< finished tasks whose intermediate outputs went
  std::uint64_t bytes = 0;  ///< bytes removed
};

/// `granflow clean MANIFEST --intermediates` (Snakemake's temp() outputs, GNU make's
/// intermediate files): in every finished task all of whose readers are finished and up to
/// date, removes the outputs its kind declares intermediate (TaskKind::intermediates: the
/// preparations' configurations, the reversal chunks' samples and configurations), writing
/// kPrunedFile first. What the fits and the report read (aggregates, fits, the steady runs'
/// configurations and summaries) stays; so does every record. The work
/// directory then holds a study's results in a fraction of the space, to be carried to
/// another machine or kept in a repository, and `make` goes on from it. Call with the work
/// directory's lock held.
PruneResult prune_intermediates(const TaskGraph& g, const Workspace& w, FileSystem& fs);

/// `--accept-code KINDS` (Snakemake's rerun triggers without "code", for some kinds): keeps
/// the finished results of older code. In dependency order, each task of those kinds (or of
/// every kind for "all") that has no finished result of its own takes the id of a finished
/// task of the same label whose identity differs from its own only in the code identity;
/// the tasks downstream then see the ids they were made from, and nothing that differs in
/// parameters, inputs, engine version or revision is ever taken. scan() says "up to date
/// (result of older <kind> code accepted)" for them. Throws InputError naming an unknown
/// kind. Returns how many tasks took an older result.
/// A task of those kinds with no finished result either way and no checkpoint of its own
/// may still resume from older code's work: if an unfinished task of the same label whose
/// identity differs from its own only in the code identity left a checkpoint in partial/
/// (the one holding the most CPU time if several did), it goes into
/// TaskGraph::accepted_checkpoint; scan() says "incomplete: resumes from the checkpoint of
/// older <kind> code", and make takes it over (adopt_accepted_checkpoints).
std::size_t accept_older_code(TaskGraph& g, const Workspace& w, const FileSystem& fs,
                              const std::vector<std::string>& kinds);

/// `accepted_checkpoint.json` in a partial directory taken over by adopt_accepted_checkpoints
/// (and in the finished directory it becomes): the older tasks whose checkpoint it holds,
/// oldest first; the record repeats them under "accepted_checkpoint".
constexpr const char* kAcceptedCheckpointFile = "accepted_checkpoint.json";

/// What adopt_accepted_checkpoints did: how many it took over, and a line for each it left.
struct TakeOver {
  std::size_t taken = 0;
  std::vector<std::string> left;
};

/// What `make --accept-code` does with TaskGraph::accepted_checkpoint (under the work
/// directory's lock, after a fresh accept_older_code, before anything runs; limited to the
/// tasks it is to run): each older task's partial directory is renamed to its accepting
/// task's (whose own, if there, holds no checkpoint and goes), with both task locks held and
/// kAcceptedCheckpointFile naming the older task written first (and the older task's Slurm
/// job record removed: the task is submitted as itself). One whose older directory is gone,
/// or whose task has a checkpoint, process or job of its own by now, is left, with a line
/// saying why. If any older directory is still in use (\a in_use says by what: its task
/// process, a live Slurm job), nothing is moved and InputError lists them: the task would
/// run twice at once. The take-over is for good: the task resumes from there with or
/// without --accept-code afterwards. Clears the map.
TakeOver adopt_accepted_checkpoints(TaskGraph& g, const Workspace& w, FileSystem& fs,
                                    const std::function<std::string(const std::string&)>& in_use);

/// The Slurm job a partial directory's slurm.json records (the executor's last submission of
/// its task); nullopt if none or unreadable.
std::optional<std::string> recorded_slurm_job(const FileSystem& fs, const std::string& dir);

/// in_use for the local executor: the holder of a partial directory's lock, or its Slurm
/// job record (which only --executor slurm can ask Slurm about); "" if neither.
std::string local_in_use(const FileSystem& fs, const std::string& dir);

/// The partial directory whose checkpoint task \a i resumes from: an accepted one of older
/// code, else its own.
std::string checkpoint_dir(const TaskGraph& g, const Workspace& w, std::size_t i);

/// The builds whose work a task in partial directory \a dir rests on: those its checkpoint
/// carries (each checkpoint carries its predecessor's forward; null for one written before
/// checkpoints named their builds), then build_info(), the build that goes on (moved last
/// if it was among them).
nlohmann::json builds_so_far(const std::string& dir, const FileSystem& fs);

/// The task description a task process reads from its partial directory.
nlohmann::json task_json(const TaskGraph& g, std::size_t index, const Workspace& w);

/// The record of a finished task (written last, into the partial directory, before the
/// rename). \a seconds: the wall time of the attempt that finished it; \a cpu_seconds (if not
/// negative): the CPU time of the work it rests on, over every attempt, up to each one's last
/// checkpoint (what the cost model prices a task by).
nlohmann::json make_record(const nlohmann::json& task, const std::vector<std::string>& outputs,
                           const std::string& dir, const FileSystem& fs, const std::string& start,
                           double seconds, double cpu_seconds = -1.0);

/// An exclusive lock on a work directory. A lock left by a killed run on this host is taken
/// over; a live one is refused with InputError naming its pid, host and start.
/// The lock of a work directory (or of one task's partial directory): an exclusive
/// flock(2) on the lock file, held for the life of the object, so it is released by the
/// kernel when its process dies however it dies (no stale locks, no take-over race). The
/// file names its holder ("pid host start"), written once the lock is held; it is never
/// unlinked (a process waiting on an unlinked file's lock would hold a lock nobody sees).
class WorkLock {
 public:
  /// Throws InputError naming the holder if another process holds the lock (after trying
  /// for \a patience_ms: a `status` probing the lock holds it for an instant); \a what says
  /// what is locked, for the message.
  explicit WorkLock(const std::string& path, const std::string& what = "work directory",
                    int patience_ms = 0);
  WorkLock(const WorkLock&) = delete;
  WorkLock& operator=(const WorkLock&) = delete;
  ~WorkLock();
  /// True if the file named a process of this host that is gone (a killed run).
  bool took_over() const { return took_over_; }
  /// Unlinks the lock file while the lock is still held (`clean`, removing the directory):
  /// a process that opened it before waits in vain and is refused; one that opens it after
  /// makes a new one.
  void remove_file();

 private:
  std::string path_;
  int fd_ = -1;
  bool took_over_ = false;
};

/// Stops the `granflow task` processes of this host that still hold the lock of a partial
/// directory of \a w (left by a make that was killed before its tasks saw it die): SIGTERM,
/// then SIGKILL after 20 s; returns how many. Call with the work directory's lock held.
std::size_t stop_leftover_tasks(const Workspace& w, const FileSystem& fs);

/// The holder of a lock file if a live process holds it: "pid host start"; "" if free (or
/// missing). Probes without keeping the lock.
std::string lock_holder(const std::string& path);

}  // namespace granflow::workflow
