// The Slurm adapter: SlurmScheduler over sbatch, scontrol, squeue and scancel (run_command of
// system.hpp), and Slurm's job states in granflow's words.
#include <algorithm>
#include <set>
#include <sstream>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/slurm.hpp"
#include "granflow/workflow/system.hpp"
#include "strings.hpp"

namespace granflow::workflow {
namespace {

/// Fails with the command's stderr (or a hint when Slurm is not installed).
[[noreturn]] void command_failed(const std::string& what, const CommandResult& c) {
  if (c.status == 127)
    throw RunError(what +
                   ": not found on PATH; is Slurm installed and SLURM_CONF set? (a local "
                   "test cluster: scripts/slurm-local/start.sh)");
  throw RunError(what + " failed (exit " + std::to_string(c.status) + "): " + trimmed(c.err));
}

/// Calls \a f on slices of at most \a n ids (keeps command lines short).
template <class F>
void in_slices(const std::vector<std::string>& ids, std::size_t n, F f) {
  for (std::size_t a = 0; a < ids.size(); a += n)
    f(std::vector<std::string>(
        ids.begin() + static_cast<std::ptrdiff_t>(a),
        ids.begin() + static_cast<std::ptrdiff_t>(std::min(ids.size(), a + n))));
}

}  // namespace

const char* to_string(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kDone:
      return "done";
    case JobState::kFailed:
      return "failed";
    case JobState::kGone:
      return "gone";
  }
  return "?";
}

JobState job_state_from_slurm(const std::string& word) {
  static const std::set<std::string> queued = {"PENDING", "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED",
                                               "RESV_DEL_HOLD"};
  static const std::set<std::string> running = {"RUNNING",   "CONFIGURING", "COMPLETING",
                                                "SUSPENDED", "STAGE_OUT",   "SIGNALING",
                                                "RESIZING",  "STOPPED"};
  if (queued.count(word)) return JobState::kQueued;
  if (running.count(word)) return JobState::kRunning;
  if (word == "COMPLETED") return JobState::kDone;
  return JobState::kFailed;  // FAILED, CANCELLED, TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, ...
}

std::string SlurmScheduler::submit(const Submission& s) {
  std::vector<std::string> argv = {"sbatch", "--parsable", "--kill-on-invalid-dep=yes"};
  if (s.hold) argv.push_back("--hold");
  if (!s.after_ok.empty()) argv.push_back("--dependency=afterok:" + joined(s.after_ok, ":"));
  if (!s.array.empty()) {
    std::vector<std::string> idx;
    for (std::size_t i : s.array) idx.push_back(std::to_string(i));
    argv.push_back("--array=" + joined(idx, ","));
  }
  argv.push_back(s.script);
  const CommandResult c = run_command(argv);
  if (c.status != 0) command_failed("sbatch " + s.script, c);
  // --parsable prints "<id>" or "<id>;<cluster>"
  const std::string id = trimmed(c.out.substr(0, c.out.find_first_of(";\n")));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw RunError("sbatch " + s.script + ": unexpected output '" + trimmed(c.out) + "'");
  return id;
}

void SlurmScheduler::release(const std::vector<std::string>& ids) {
  in_slices(ids, 200, [](const std::vector<std::string>& slice) {
    const CommandResult c = run_command({"scontrol", "release", joined(slice, ",")});
    if (c.status != 0) command_failed("scontrol release", c);
  });
}

std::map<std::string, JobInfo> SlurmScheduler::query(const std::vector<std::string>& ids) {
  std::map<std::string, JobInfo> out;
  in_slices(ids, 200, [&](const std::vector<std::string>& slice) {
    // -r: one line per array element; --states=all: also jobs that ended (kept MinJobAge).
    const CommandResult c = run_command({"squeue", "--noheader", "--array", "--states=all",
                                         "--jobs=" + joined(slice, ","),
                                         "--Format=JobArrayID:|,State:|,Reason:|,exit_code:|"});
    if (c.status != 0) {
      // squeue fails when none of the ids is known (all purged): then none is.
      if (c.err.find("Invalid job id") != std::string::npos) return;
      command_failed("squeue", c);
    }
    std::istringstream lines(c.out);
    std::string line;
    while (std::getline(lines, line)) {
      std::vector<std::string> f;
      std::string field;
      std::istringstream cols(line);
      while (std::getline(cols, field, '|')) f.push_back(trimmed(field));
      if (f.size() < 3 || f[0].empty()) continue;
      JobInfo j;
      j.id = f[0];
      j.slurm_state = f[1];
      j.state = job_state_from_slurm(f[1]);
      j.reason = f[2];
      if (f.size() > 3 && !f[3].empty() &&
          f[3].find_first_not_of("0123456789") == std::string::npos) {
        const int raw = std::stoi(f[3]);  // a wait status
        j.exit_code = (raw & 0x7f) ? 128 + (raw & 0x7f) : (raw >> 8) & 0xff;
      }
      out[j.id] = j;
    }
  });
  return out;
}

void SlurmScheduler::cancel(const std::vector<std::string>& ids) {
  in_slices(ids, 200, [](const std::vector<std::string>& slice) {
    std::vector<std::string> argv = {"scancel"};
    argv.insert(argv.end(), slice.begin(), slice.end());
    const CommandResult c = run_command(argv);
    if (c.status != 0 && c.err.find("Invalid job id") == std::string::npos)
      command_failed("scancel", c);
  });
}

}  // namespace granflow::workflow
