// The Slurm executor's planning: which tasks get a job, their batch scripts (one job array
// for the replicas of a state point), the submission held and released as a whole, and the
// jobs recorded for `granflow status` (slurm_scheduler.cpp talks to Slurm, slurm_profile.cpp
// reads the cluster profile).
#include "granflow/workflow/slurm.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/runner.hpp"
#include "granflow/workflow/task_kinds.hpp"
#include "strings.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

/// Quotes for the shell.
std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// The #SBATCH lines common to every job of a task kind.
std::string sbatch_header(const SlurmProfile& p, const std::string& kind, const std::string& name,
                          const std::string& chdir, const std::string& output) {
  std::string h = "#!/bin/bash\n";
  h += "#SBATCH --job-name=" + name + "\n";
  h += "#SBATCH --chdir=" + chdir + "\n";
  h += "#SBATCH --output=" + output + "\n";
  h += "#SBATCH --open-mode=append\n";
  h += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  if (!p.partition.empty()) h += "#SBATCH --partition=" + p.partition + "\n";
  if (!p.account.empty()) h += "#SBATCH --account=" + p.account + "\n";
  const std::string key(task_kind(kind).slurm_time_key);
  const auto t = p.time.count(key) ? p.time.find(key) : p.time.find("default");
  if (t != p.time.end()) h += "#SBATCH --time=" + t->second + "\n";
  if (!p.mem.empty()) h += "#SBATCH --mem=" + p.mem + "\n";
  for (const std::string& a : p.sbatch_args) h += "#SBATCH " + a + "\n";
  return h;
}

/// Paths that go into #SBATCH lines: sbatch splits at whitespace and expands '%'.
void check_sbatch_path(const std::string& path, const std::string& what) {
  for (char c : path)
    if (std::isspace(static_cast<unsigned char>(c)) || c == '%' || c == '\\' || c == '"' ||
        c == '\'')
      throw InputError(what + " '" + path +
                       "' cannot go into an sbatch script (whitespace, quotes, '\\' or '%'); "
                       "choose a path without them");
}

/// Replica number of a chunk-0 reversal label ".../r<k>/c0"; -1 if it is none.
long replica_of(const Task& t) {
  static const std::regex re(R"(.*/r(\d+)/c0)");
  std::smatch m;
  if (t.kind != "reversal" || !std::regex_match(t.label, m, re)) return -1;
  return std::stol(m[1].str());
}

std::string describe(const JobInfo& j) {
  std::string s = "job " + j.id + " " + (j.slurm_state.empty() ? "?" : j.slurm_state);
  if (!j.reason.empty() && j.reason != "None") s += " (" + j.reason + ")";
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------

std::vector<std::optional<TaskJob>> task_jobs(const TaskGraph& g, const Workspace& w,
                                              const FileSystem& fs,
                                              const std::vector<TaskStatus>& status,
                                              Scheduler& scheduler) {
  std::vector<std::optional<TaskJob>> out(g.tasks.size());
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {
    if (i < status.size() && status[i].up_to_date()) continue;
    const std::string dir = w.partial_dir(g.tasks[i]);
    const std::optional<std::string> job = recorded_slurm_job(fs, dir);
    if (!job) continue;
    TaskJob j;
    j.id = *job;
    j.info.id = j.id;
    j.log = dir + "/log.txt";
    ids.push_back(j.id);
    out[i] = j;
  }
  if (ids.empty()) return out;
  const auto known = scheduler.query(ids);
  for (auto& j : out)
    if (j && known.count(j->id)) j->info = known.at(j->id);
  return out;
}

int make_slurm(const TaskGraph& g, const Workspace& w, FileSystem& fs, Scheduler& scheduler,
               const SlurmProfile& profile, const MakeOptions& o, std::ostream& out) {
  const std::vector<std::size_t> selected = select_tasks(g, o.targets);
  // Ask Slurm before scanning: a job that is not live now cannot finish a task later, so a
  // task not done at the scan and without a live job really needs a new job.
  const std::vector<std::optional<TaskJob>> jobs = task_jobs(g, w, fs, {}, scheduler);
  const std::vector<TaskStatus> status = scan(g, w, fs);
  const std::vector<std::size_t> todo = tasks_to_run(g, selected, status, o.explain, out);

  // A live job is kept unless one of its inputs gets a new job: then it waits for a job
  // that failed (Slurm cancels it soon) or its input changes under it; it is cancelled.
  std::map<std::size_t, std::string> job_of;  // task -> live or new job id
  std::vector<std::size_t> submit;
  std::set<std::size_t> fresh;
  std::vector<std::string> stale;
  std::size_t live = 0;
  for (std::size_t i : todo) {
    const Task& t = g.tasks[i];
    bool input_fresh = false;
    for (std::size_t in : t.inputs) input_fresh = input_fresh || fresh.count(in);
    if (jobs[i] && jobs[i]->info.live() && !input_fresh) {
      job_of[i] = jobs[i]->id;
      ++live;
      out << (jobs[i]->info.state == JobState::kQueued ? "queued   " : "running  ") << t.kind << " "
          << t.label << ": " << describe(jobs[i]->info) << ", not resubmitted\n";
      continue;
    }
    if (jobs[i] && jobs[i]->info.live()) {
      stale.push_back(jobs[i]->id);
      out << (o.dry_run ? "would cancel " : "cancelling ") << describe(jobs[i]->info) << " of "
          << t.kind << " " << t.label << ": an input gets a new job\n";
    }
    submit.push_back(i);
    fresh.insert(i);
  }
  if (o.dry_run) {
    double total = 0.0;
    for (std::size_t i : submit) {
      const double hours = o.cost.task_seconds(g.tasks[i]) / 3600.0;
      total += hours;
      out << "would submit " << g.tasks[i].kind << " " << g.tasks[i].label << ": "
          << status[i].reason << " (~" << format_core_hours(hours) << ")\n";
    }
    out << submit.size() << " of " << selected.size() << " tasks would be submitted to Slurm ("
        << live << " queued or running already), estimated " << format_core_hours(total)
        << "; critical path " << format_duration(plan(g, submit, o.cost, 1).critical_path)
        << "\ncosts from " << o.cost.source << "\n";
    return 0;
  }
  if (submit.empty()) {
    if (live == 0)
      out << "granflow make: nothing to do (" << selected.size() << " tasks up to date)\n";
    else
      out << "granflow make: nothing to submit; " << live
          << " tasks queued or running (granflow status follows them)\n";
    return 0;
  }

  const std::string chdir = std::filesystem::current_path().string();
  check_sbatch_path(chdir, "the working directory");
  check_sbatch_path(w.root, "--work");
  const std::string exe = !profile.granflow.empty() ? profile.granflow
                          : !o.granflow.empty()     ? o.granflow
                                                    : self_executable();
  check_sbatch_path(exe, "the granflow executable");

  // Job arrays: the chunk-0 reversal tasks that share their input (the replicas of one
  // state point), when more than one of them is to be submitted.
  std::map<std::size_t, std::vector<std::size_t>> replicas;  // input task -> members
  for (std::size_t i : submit)
    if (replica_of(g.tasks[i]) >= 0 && g.tasks[i].inputs.size() == 1)
      replicas[g.tasks[i].inputs[0]].push_back(i);
  std::map<std::size_t, const std::vector<std::size_t>*> array_of;  // member -> its array
  for (const auto& [input, members] : replicas)
    if (members.size() > 1)
      for (std::size_t m : members) array_of[m] = &members;

  std::vector<std::string> submitted;  // job ids of this make (arrays once)
  std::vector<std::string> records;    // slurm.json files written by this make
  std::vector<std::string> created;    // partial directories created by this make
  auto prepare_dir = [&](std::size_t i) {
    const Task& t = g.tasks[i];
    if (status[i].replaces_done_dir()) fs.remove_all(w.done_dir(t));
    const std::string dir = w.partial_dir(t);
    if (!fs.exists(dir)) created.push_back(dir);
    fs.make_dirs(dir);
    fs.write_atomic(dir + "/task.json", task_json(g, i, w).dump(2) + "\n");
    return dir;
  };
  auto dependencies = [&](const std::vector<std::size_t>& members) {
    std::set<std::string> after;
    for (std::size_t m : members)
      for (std::size_t in : g.tasks[m].inputs)
        if (job_of.count(in)) after.insert(job_of.at(in));
    return std::vector<std::string>(after.begin(), after.end());
  };
  auto record = [&](std::size_t i, const std::string& id, const std::string& array_id,
                    const std::vector<std::string>& after) {
    const std::string dir = w.partial_dir(g.tasks[i]);
    json r = {{"job", id},         {"script", "slurm.sh"},       {"log", dir + "/log.txt"},
              {"after_ok", after}, {"submitted", now_iso8601()}, {"host", host_name()}};
    if (!array_id.empty()) r["array_job"] = array_id;
    if (jobs[i]) r["previous_job"] = jobs[i]->id;
    fs.write_atomic(dir + "/slurm.json", r.dump(2) + "\n");
    records.push_back(dir + "/slurm.json");
    job_of[i] = id;
    const Task& t = g.tasks[i];
    out << "submitted " << t.kind << " " << t.label << " as job " << id;
    if (!after.empty()) out << " after " << joined(after, ",");
    out << " (" << status[i].reason;
    if (jobs[i]) out << "; " << describe(jobs[i]->info);
    out << ")\n";
  };
  if (!stale.empty()) scheduler.cancel(stale);
  try {
    for (std::size_t i : submit) {
      if (job_of.count(i)) continue;  // submitted with its array
      const Task& t = g.tasks[i];
      const std::string name = t.kind + ":" + t.label;
      if (!array_of.count(i)) {
        const std::string dir = prepare_dir(i);
        std::string script = sbatch_header(profile, t.kind, name, chdir, dir + "/log.txt") +
                             "# granflow task " + t.label + " (" + t.id + ")\nexec " +
                             sh_quote(exe) + " task " + sh_quote(dir) + "\n";
        fs.write_atomic(dir + "/slurm.sh", script);
        const std::vector<std::string> after = dependencies({i});
        const std::string id = scheduler.submit({dir + "/slurm.sh", after, {}, true});
        submitted.push_back(id);
        record(i, id, "", after);
        continue;
      }
      // One array for the replicas: index = replica number; each element appends to its own
      // task's log (Slurm's own messages go to partial/slurm-<array>_<index>.out, a path that
      // does not move when a task finishes and renames its directory).
      const std::vector<std::size_t>& members = *array_of.at(i);
      std::string cases;
      std::vector<std::size_t> indices;
      std::string labels;
      for (std::size_t m : members) {
        const std::string dir = prepare_dir(m);
        indices.push_back(static_cast<std::size_t>(replica_of(g.tasks[m])));
        cases += "  " + std::to_string(indices.back()) + ") dir=" + sh_quote(dir) + " ;;\n";
        labels += " " + g.tasks[m].label;
      }
      const std::string script =
          sbatch_header(profile, t.kind, t.kind + ":" + t.label + "+replicas", chdir,
                        w.partial() + "/slurm-%A_%a.out") +
          "# granflow tasks (array index = replica):" + labels +
          "\ncase \"$SLURM_ARRAY_TASK_ID\" in\n" + cases +
          "  *) echo \"granflow: no task for array index $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\n"
          "esac\nexec " +
          sh_quote(exe) + " task \"$dir\" >>\"$dir/log.txt\" 2>&1\n";
      for (std::size_t m : members)
        fs.write_atomic(w.partial_dir(g.tasks[m]) + "/slurm.sh", script);
      const std::vector<std::string> after = dependencies(members);
      const std::string id = scheduler.submit(
          {w.partial_dir(g.tasks[members[0]]) + "/slurm.sh", after, indices, true});
      submitted.push_back(id);
      for (std::size_t k = 0; k < members.size(); ++k)
        record(members[k], id + "_" + std::to_string(indices[k]), id, after);
    }
    scheduler.release(submitted);
  } catch (const std::exception& e) {
    // All or nothing: cancel the held jobs of this make and forget them.
    try {
      scheduler.cancel(submitted);
    } catch (const std::exception&) {
    }
    for (const std::string& r : records) fs.remove_all(r);
    for (const std::string& d : created) fs.remove_all(d);
    throw RunError(std::string(e.what()) + " (the " + std::to_string(submitted.size()) +
                   " jobs submitted by this make were cancelled)");
  }
  out << "granflow make: " << submit.size() << " tasks submitted to Slurm in " << submitted.size()
      << " jobs, " << live << " queued or running already, " << selected.size() - todo.size()
      << " up to date; granflow status follows them\n";
  return 0;
}

}  // namespace granflow::workflow
