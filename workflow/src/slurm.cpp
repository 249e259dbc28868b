#include "granflow/workflow/slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/manifest.hpp"
#include "granflow/workflow/runner.hpp"
#include "granflow/workflow/task_kinds.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

// ---------------------------------------------------------------------------------------
// Running a command and capturing its output

struct Captured {
  int status = 0;   ///< exit code, 128 + signal if killed, 127 if it could not be started
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs argv (looked up on PATH) with stdin from /dev/null; waits for it.
Captured run_command(const std::vector<std::string>& argv) {
  int out_pipe[2], err_pipe[2];
  if (::pipe(out_pipe) != 0) throw RunError(std::string("pipe: ") + std::strerror(errno));
  if (::pipe(err_pipe) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    throw RunError(std::string("pipe: ") + std::strerror(errno));
  }
  const pid_t pid = ::fork();
  if (pid < 0) throw RunError("cannot start " + argv[0] + ": " + std::strerror(errno));
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    ::close(out_pipe[1]);
    ::close(err_pipe[1]);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    const std::string msg = argv[0] + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t n = ::write(2, msg.data(), msg.size());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  Captured c;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&c.out, &c.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[k]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return c;
}

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t a = 0;
  while (a < s.size() && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  return s.substr(a);
}

std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

/// Fails with the command's stderr (or a hint when Slurm is not installed).
[[noreturn]] void command_failed(const std::string& what, const Captured& c) {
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

// ---------------------------------------------------------------------------------------
// The profile

[[noreturn]] void profile_error(const std::string& source, const std::string& pointer,
                                const std::string& what) {
  throw InputError(source + ": " + pointer + ": " + what);
}

std::string profile_string(const json& v, const std::string& source, const std::string& pointer,
                           const std::regex& pattern, const std::string& allowed) {
  if (!v.is_string())
    profile_error(source, pointer, v.dump() + " has the wrong type; allowed: a string");
  const std::string s = v.get<std::string>();
  if (!std::regex_match(s, pattern))
    profile_error(source, pointer, "'" + s + "' is not " + allowed);
  return s;
}

const std::regex kTime(R"(\d+-\d+(:\d{1,2}){0,2}|\d+(:\d{1,2}){0,2})");
const char* kTimeAllowed =
    "a Slurm time limit; allowed: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (e.g. "
    "2:00:00)";

/// Options the executor sets itself (or that have their own key), with their short forms.
struct Reserved {
  const char* long_name;
  const char* short_name;
  const char* instead;
};
// clang-format off
const Reserved kReserved[] = {
  {"--dependency", "-d", "set by make from the task graph"},
  {"--array", "-a", "set by make for replicas"},
  {"--output", "-o", "the log is <partial dir>/log.txt"},
  {"--error", "-e", "the log is <partial dir>/log.txt"},
  {"--open-mode", nullptr, "the log is appended to"},
  {"--chdir", "-D", "jobs run in the directory of make"},
  {"--job-name", "-J", "set by make from the task"},
  {"--hold", "-H", "make holds and releases its jobs itself"},
  {"--parsable", nullptr, "set by make"},
  {"--wrap", nullptr, "make writes the script"},
  {"--wait", "-W", "make submits and exits"},
  {"--kill-on-invalid-dep", nullptr, "set by make"},
  {"--partition", "-p", "use the key /partition"},
  {"--account", "-A", "use the key /account"},
  {"--time", "-t", "use the key /time"},
  {"--mem", nullptr, "use the key /mem"},
};
// clang-format on

// ---------------------------------------------------------------------------------------
// Batch scripts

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

std::optional<json> read_json(const FileSystem& fs, const std::string& path) {
  if (!fs.exists(path)) return std::nullopt;
  try {
    return json::parse(fs.read(path));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string describe(const JobInfo& j) {
  std::string s = "job " + j.id + " " + (j.slurm_state.empty() ? "?" : j.slurm_state);
  if (!j.reason.empty() && j.reason != "None") s += " (" + j.reason + ")";
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------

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
  const Captured c = run_command(argv);
  if (c.status != 0) command_failed("sbatch " + s.script, c);
  // --parsable prints "<id>" or "<id>;<cluster>"
  const std::string id = trimmed(c.out.substr(0, c.out.find_first_of(";\n")));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw RunError("sbatch " + s.script + ": unexpected output '" + trimmed(c.out) + "'");
  return id;
}

void SlurmScheduler::release(const std::vector<std::string>& ids) {
  in_slices(ids, 200, [](const std::vector<std::string>& slice) {
    const Captured c = run_command({"scontrol", "release", joined(slice, ",")});
    if (c.status != 0) command_failed("scontrol release", c);
  });
}

std::map<std::string, JobInfo> SlurmScheduler::query(const std::vector<std::string>& ids) {
  std::map<std::string, JobInfo> out;
  in_slices(ids, 200, [&](const std::vector<std::string>& slice) {
    // -r: one line per array element; --states=all: also jobs that ended (kept MinJobAge).
    const Captured c = run_command({"squeue", "--noheader", "--array", "--states=all",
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
    const Captured c = run_command(argv);
    if (c.status != 0 && c.err.find("Invalid job id") == std::string::npos)
      command_failed("scancel", c);
  });
}

SlurmProfile parse_profile(const std::string& text, const std::string& source) {
  const json doc = parse_user_json(text, source);
  if (!doc.is_object()) profile_error(source, "", "a profile is a JSON object");
  static const std::vector<std::string> keys = {"partition", "account",     "time",
                                                "mem",       "sbatch_args", "granflow"};
  static const std::vector<std::string> kinds = slurm_time_keys();
  std::string allowed_kinds;
  for (const std::string& k : kinds) allowed_kinds += (allowed_kinds.empty() ? "" : ", ") + k;
  SlurmProfile p;
  for (const auto& [key, v] : doc.items()) {
    const std::string ptr = "/" + key;
    if (key == "partition") {
      p.partition = profile_string(v, source, ptr, std::regex(R"([A-Za-z0-9_.,-]+)"),
                                   "a partition name (or a comma-separated list)");
    } else if (key == "account") {
      p.account =
          profile_string(v, source, ptr, std::regex(R"([A-Za-z0-9_.-]+)"), "an account name");
    } else if (key == "mem") {
      p.mem = profile_string(v, source, ptr, std::regex(R"(\d+[KMGT]?)"),
                             "a Slurm memory size; allowed: an integer with an optional unit K, M, "
                             "G or T (default M), e.g. 500M or 4G");
    } else if (key == "time") {
      if (v.is_string()) {
        const std::string t = profile_string(v, source, ptr, kTime, kTimeAllowed);
        p.time["default"] = t;
      } else if (v.is_object()) {
        for (const auto& [kind, t] : v.items()) {
          if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
            profile_error(
                source, ptr + "/" + kind,
                "unknown task kind; allowed in /time: " + allowed_kinds + " (every other kind)");
          p.time[kind] = profile_string(t, source, ptr + "/" + kind, kTime, kTimeAllowed);
        }
      } else {
        profile_error(source, ptr,
                      v.dump() +
                          " has the wrong type; allowed: a time limit for every kind, or an "
                          "object of them by kind (prepare, steady, reversal, default)");
      }
    } else if (key == "sbatch_args") {
      if (!v.is_array())
        profile_error(source, ptr, v.dump() + " has the wrong type; allowed: an array of strings");
      for (std::size_t i = 0; i < v.size(); ++i) {
        const std::string ip = ptr + "/" + std::to_string(i);
        const std::string a = profile_string(v[i], source, ip, std::regex(R"(-\S+)"),
                                             "one sbatch option without whitespace, e.g. "
                                             "--qos=short or --constraint=skylake");
        // sbatch takes any unambiguous prefix of a long option (getopt_long): --out= is
        // --output. A name that starts a reserved one is refused (an ambiguous one would
        // be refused by sbatch anyway).
        const std::string name = a.substr(0, a.find('='));
        for (const Reserved& r : kReserved) {
          const std::string l = r.long_name;
          const bool hit = (name.size() > 2 && name[1] == '-' && l.rfind(name, 0) == 0) ||
                           (r.short_name && a.rfind(r.short_name, 0) == 0 && a[1] != '-');
          if (hit) profile_error(source, ip, "'" + a + "' is not allowed here: " + r.instead);
        }
        p.sbatch_args.push_back(a);
      }
    } else if (key == "granflow") {
      p.granflow = profile_string(v, source, ptr, std::regex(R"(/[^\s'"%\\]+)"),
                                  "an absolute path without whitespace, quotes, '\\' or '%'");
    } else {
      profile_error(source, ptr, "unknown key; allowed: " + joined(keys, ", "));
    }
  }
  return p;
}

SlurmProfile load_profile(const FileSystem& fs, const std::string& path) {
  std::string text;
  try {
    text = fs.read(path);
  } catch (const std::exception& e) {
    throw InputError(std::string("--profile: ") + e.what());
  }
  return parse_profile(text, path);
}

std::vector<std::optional<TaskJob>> task_jobs(const TaskGraph& g, const Workspace& w,
                                              const FileSystem& fs,
                                              const std::vector<TaskStatus>& status,
                                              Scheduler& scheduler) {
  std::vector<std::optional<TaskJob>> out(g.tasks.size());
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {
    if (i < status.size() && status[i].up_to_date()) continue;
    const std::string dir = w.partial_dir(g.tasks[i]);
    const auto record = read_json(fs, dir + "/slurm.json");
    if (!record || !record->contains("job") || !(*record)["job"].is_string()) continue;
    TaskJob j;
    j.id = (*record)["job"].get<std::string>();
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
  std::vector<std::size_t> todo;
  for (std::size_t i : selected)
    if (!status[i].up_to_date()) todo.push_back(i);
  if (o.explain)
    for (std::size_t i : selected)
      out << g.tasks[i].label << " [" << g.tasks[i].kind << "]: " << status[i].reason << "\n";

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
    if (status[i].state == TaskState::kCorrupt) fs.remove_all(w.done_dir(t));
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
