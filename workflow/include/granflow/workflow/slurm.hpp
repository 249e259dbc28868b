#pragma once
/// \file slurm.hpp
/// The Slurm executor of `granflow make` (submit and exit). Every task to run gets its
/// partial directory and task.json exactly as with the local executor, plus a batch script
/// slurm.sh that runs `granflow task <partial dir>` with stdout and stderr appended to
/// log.txt; it is submitted with `sbatch --parsable --dependency=afterok:<the jobs of its
/// inputs>` and its job id recorded in <partial dir>/slurm.json. The chunk-0 reversal tasks
/// of the replicas of one state point (same input, same dependency) are one job array, the
/// array index being the replica number. All jobs of one make are submitted held and
/// released together once every id is recorded, so that no job can finish (and rename its
/// partial directory) before its slurm.json is written, and a failed submission cancels
/// what it had submitted. A later make does not resubmit a task whose recorded job is still
/// queued or running; it depends on that job instead. `granflow status` shows the jobs.
/// Slurm is reached through the Scheduler interface (faked in tests/test_slurm.cpp); the
/// real one shells out to sbatch, squeue, scontrol and scancel (no sacct: it needs slurmdbd).
#include <cstddef>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/runner.hpp"
#include "granflow/workflow/system.hpp"
#include "granflow/workflow/workspace.hpp"

namespace granflow::workflow {

/// A job's state, as granflow reports it.
enum class JobState {
  kQueued,   ///< pending (waiting for its dependencies, resources or a release)
  kRunning,  ///< running, or completing
  kDone,     ///< Slurm says COMPLETED
  kFailed,   ///< failed, cancelled, timed out, out of memory, node failure, ...
  kGone,     ///< the scheduler no longer knows the job (purged after MinJobAge)
};
const char* to_string(JobState s);

struct JobInfo {
  std::string id;                    ///< "123", or "123_4" for an array element
  JobState state = JobState::kGone;  ///< granflow's view
  std::string slurm_state;           ///< Slurm's word: PENDING, RUNNING, FAILED, TIMEOUT, ...
  std::string reason;                ///< squeue's reason: Dependency, NonZeroExitCode, ...
  int exit_code = 0;                 ///< the batch script's exit code (when it ended)
  bool live() const { return state == JobState::kQueued || state == JobState::kRunning; }
};

/// One sbatch call.
struct Submission {
  std::string script;  ///< path of the batch script (its #SBATCH lines hold the rest)
  std::vector<std::string> after_ok;  ///< --dependency=afterok:<these> (empty: none)
  std::vector<std::size_t> array;     ///< --array=<these> (empty: a single job)
  bool hold = true;                   ///< --hold: starts only after release()
};

/// The batch system, behind an interface so that the executor can be tested with a fake.
class Scheduler {
 public:
  virtual ~Scheduler() = default;
  /// Submits; returns the job id (of the array for an array). Throws RunError.
  virtual std::string submit(const Submission& s) = 0;
  /// Releases held jobs. Throws RunError.
  virtual void release(const std::vector<std::string>& ids) = 0;
  /// What the scheduler knows about these jobs; jobs it does not know are absent.
  /// Throws RunError when it cannot be asked.
  virtual std::map<std::string, JobInfo> query(const std::vector<std::string>& ids) = 0;
  /// Cancels jobs (those already ended are ignored).
  virtual void cancel(const std::vector<std::string>& ids) = 0;
};

/// The real Slurm: sbatch --parsable, squeue --states=all (finished jobs stay listed for
/// MinJobAge), scontrol release, scancel; the commands are looked up on PATH and find the
/// cluster as they would from the shell (SLURM_CONF).
class SlurmScheduler : public Scheduler {
 public:
  std::string submit(const Submission& s) override;
  void release(const std::vector<std::string>& ids) override;
  std::map<std::string, JobInfo> query(const std::vector<std::string>& ids) override;
  void cancel(const std::vector<std::string>& ids) override;
};

/// Maps a Slurm job state word (squeue's %T) to granflow's view.
JobState job_state_from_slurm(const std::string& word);

/// Cluster settings from a profile file (JSON, comments allowed; docs/slurm.md).
struct SlurmProfile {
  std::string partition;  ///< --partition (empty: the cluster's default)
  std::string account;    ///< --account
  /// --time per task kind (Slurm syntax, e.g. 1:30:00); "default" for the kinds not listed
  std::map<std::string, std::string> time;
  std::string mem;                       ///< --mem per job, e.g. 2G (empty: the default)
  std::vector<std::string> sbatch_args;  ///< further #SBATCH options, e.g. --qos=short
  std::string granflow;                  ///< granflow on the compute nodes (empty: this executable)
};

/// Parses and validates a profile; InputError names the key as a JSON pointer.
SlurmProfile parse_profile(const std::string& text, const std::string& source);
/// Reads and parses a profile file.
SlurmProfile load_profile(const FileSystem& fs, const std::string& path);

/// The Slurm job recorded for a task that is not done: <partial dir>/slurm.json and what
/// the scheduler says about it.
struct TaskJob {
  std::string id;   ///< job id as recorded
  JobInfo info;     ///< state from the scheduler (kGone if it no longer knows the job)
  std::string log;  ///< the task's log file
};

/// For every task of \a g that is not up to date in \a status (empty: every task) and has a
/// slurm.json in its partial directory: its job, with one scheduler query for all of them.
/// Tasks without: nullopt. Ask before scanning: a job that is not live at the query cannot
/// change the task's directory any more, so a later scan is final for it.
std::vector<std::optional<TaskJob>> task_jobs(const TaskGraph& g, const Workspace& w,
                                              const FileSystem& fs,
                                              const std::vector<TaskStatus>& status,
                                              Scheduler& scheduler);

/// `granflow make --executor slurm`: submits every selected task that is not up to date
/// and has no live job, then returns (0: submitted, or nothing to do). Honours dry_run,
/// explain and targets of \a o; jobs and keep_going do not apply (Slurm schedules, and a
/// failed job's dependants are cancelled by --kill-on-invalid-dep). InputError for paths
/// sbatch cannot take (whitespace, '%'), RunError if Slurm refuses a submission (the jobs
/// already submitted by this make are then cancelled).
int make_slurm(const TaskGraph& g, const Workspace& w, FileSystem& fs, Scheduler& scheduler,
               const SlurmProfile& profile, const MakeOptions& o, std::ostream& out);

}  // namespace granflow::workflow
