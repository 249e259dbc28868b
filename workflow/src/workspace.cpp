#include "granflow/workflow/workspace.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/build_info.hpp"
#include "granflow/workflow/sha256.hpp"
#include "granflow/workflow/task_kinds.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

/// The pid and host a task's lock file names while a process holds it; empty if free.
std::pair<std::string, std::string> lock_pid_host(const std::string& lock) {
  std::istringstream holder(lock_holder(lock));
  std::string pid, host;
  holder >> pid >> host;
  return {pid, host};
}

/// Differences between two parameter objects, as "a.b: x -> y" (first few).
std::string differences(const json& before, const json& now, const std::string& prefix = "") {
  std::string out;
  auto add = [&](const std::string& s) {
    if (out.size() < 200) out += (out.empty() ? "" : ", ") + s;
  };
  if (before.is_object() && now.is_object()) {
    for (const auto& [k, v] : now.items()) {
      if (!before.contains(k))
        add(prefix + k + " added");
      else if (before[k] != v) {
        const std::string sub = differences(before[k], v, prefix + k + ".");
        add(sub.empty() ? prefix + k : sub);
      }
    }
    for (const auto& [k, v] : before.items())
      if (!now.contains(k)) add(prefix + k + " removed");
    return out;
  }
  if (before != now) {
    std::string a = before.dump(), b = now.dump();
    if (a.size() > 24) a = a.substr(0, 21) + "...";
    if (b.size() > 24) b = b.substr(0, 21) + "...";
    add(prefix.substr(0, prefix.size() - 1) + " " + a + " -> " + b);
  }
  return out;
}

/// The outputs a `clean --intermediates` removed from a finished task's directory (empty if
/// none). Throws json::exception if its pruned.json is malformed (damage: the task is redone).
std::set<std::string> pruned_outputs(const std::string& dir, const FileSystem& fs) {
  std::set<std::string> out;
  if (!fs.exists(dir + "/" + kPrunedFile)) return out;
  const json p = json::parse(fs.read(dir + "/" + kPrunedFile));
  for (const json& name : p.at("outputs")) out.insert(name.get<std::string>());
  return out;
}

/// True if every output the record names is as it was written, or was pruned (then it may
/// be gone; one a prune listed but did not get to remove yet is still checked), or is one of
/// its kind's \a intermediates and gone without a prune's list: left behind when the work
/// directory was carried to another machine without them (\a left_behind is then set; such a
/// task is handled as a pruned one, since its intermediates are reproduced to the same bytes).
bool outputs_intact(const json& record, const std::string& dir, const FileSystem& fs,
                    const std::vector<std::string>& intermediates, bool& left_behind,
                    std::string& why) {
  const std::set<std::string> pruned = pruned_outputs(dir, fs);
  left_behind = false;
  if (!record.contains("outputs") || !record["outputs"].is_object()) {
    why = "record has no outputs";
    return false;
  }
  for (const auto& [name, meta] : record.at("outputs").items()) {
    if (!meta.is_object() || !meta.contains("size") || !meta.contains("mtime_ns") ||
        !meta.contains("sha256") || name.empty() || name[0] == '/' ||
        name.find("..") != std::string::npos) {
      why = "record of output " + name + " is malformed";
      return false;
    }
    const auto st = fs.stat(dir + "/" + name);
    if (!st && pruned.count(name)) continue;
    if (!st && std::find(intermediates.begin(), intermediates.end(), name) != intermediates.end()) {
      left_behind = true;
      continue;
    }
    if (!st) {
      why = "output " + name + " is missing";
      return false;
    }
    if (st->size != meta.at("size").get<std::uint64_t>()) {
      why = "output " + name + " changed size";
      return false;
    }
    if (st->mtime_ns != meta.at("mtime_ns").get<std::int64_t>() &&
        fs.hash(dir + "/" + name) != meta.at("sha256")) {
      why = "output " + name + " changed";
      return false;
    }
  }
  return true;
}

}  // namespace

const char* to_string(TaskState s) {
  switch (s) {
    case TaskState::kDone:
      return "up to date";
    case TaskState::kNew:
      return "new";
    case TaskState::kParamsChanged:
      return "parameters changed";
    case TaskState::kInputChanged:
      return "input changed";
    case TaskState::kCodeChanged:
      return "code version changed";
    case TaskState::kIncomplete:
      return "incomplete";
    case TaskState::kCorrupt:
      return "corrupt";
    case TaskState::kPruned:
      return "pruned";
  }
  return "?";
}

std::vector<TaskStatus> scan(const TaskGraph& g, const Workspace& w, const FileSystem& fs) {
  std::vector<TaskStatus> out(g.tasks.size());
  std::vector<bool> pruned(g.tasks.size(), false);
  const std::vector<std::string> done = fs.list(w.tasks());
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {
    const Task& t = g.tasks[i];
    TaskStatus& s = out[i];
    const std::string dir = w.done_dir(t);
    if (fs.exists(dir)) {
      json record;
      try {
        record = json::parse(fs.read(dir + "/record.json"));
      } catch (const std::exception&) {
        s = {TaskState::kCorrupt, "corrupt: record.json missing or unreadable"};
        continue;
      }
      std::string why;
      bool left_behind = false;
      try {  // a record of the wrong shape is damage like any other: the task is redone
        if (!record.is_object() || record.value("id", "") != t.id)
          s = {TaskState::kCorrupt, "corrupt: record is of another task"};
        else if (!outputs_intact(record, dir, fs, task_kind(t.kind).intermediates, left_behind,
                                 why))
          s = {TaskState::kCorrupt, "corrupt: " + why};
        else {
          pruned[i] = left_behind || fs.exists(dir + "/" + kPrunedFile);
          s = {TaskState::kDone,
               std::string("up to date") +
                   (left_behind ? " (intermediate outputs not here: left behind)"
                    : pruned[i] ? " (intermediate outputs pruned)"
                                : "") +
                   (!g.accepted_code.count(i) ? ""
                                              : " (result of older " + t.kind + " code accepted: " +
                                                    g.accepted_code.at(i).substr(0, 12) + ")")};
        }
      } catch (const json::exception&) {
        s = {TaskState::kCorrupt, "corrupt: record.json or pruned.json is malformed"};
      }
      continue;
    }
    if (const auto older = g.accepted_checkpoint.find(i); older != g.accepted_checkpoint.end()) {
      const std::string from = w.partial() + "/" + older->second.dir;
      const auto [pid, host] = lock_pid_host(from + ".lock");
      const std::string where = older->second.code.substr(0, 12) + ", in " + from + ")";
      s = {TaskState::kIncomplete,
           pid.empty() ? "incomplete: resumes from the checkpoint of older " + t.kind +
                             " code (accepted: " + where
                       : "running (pid " + pid + " on " + host + ") as a task of older " + t.kind +
                             " code, whose checkpoint is accepted (" + where};
      continue;
    }
    if (fs.exists(w.partial_dir(t) + "/task.json")) {
      const bool checkpoint = fs.exists(w.partial_dir(t) + "/checkpoint.json");
      const auto [pid, host] = lock_pid_host(w.partial_dir(t) + ".lock");
      // A task that failed says so (make writes failed.json when its process exits non-zero);
      // only a task that was stopped from outside was "interrupted".
      std::string failed;
      if (fs.exists(w.partial_dir(t) + "/failed.json")) try {
          const json f = json::parse(fs.read(w.partial_dir(t) + "/failed.json"));
          failed = "failed (exit " + std::to_string(f.value("exit", -1)) + " at " +
                   f.value("at", std::string("?")) + "; log: " + w.partial_dir(t) + "/log.txt)";
        } catch (const std::exception&) {
          failed = "failed (log: " + w.partial_dir(t) + "/log.txt)";
        }
      s = {TaskState::kIncomplete,
           !pid.empty()      ? "running (pid " + pid + " on " + host + ")"
           : !failed.empty() ? failed + (checkpoint ? ", resumes from its checkpoint"
                                                    : ", runs again from its start")
           : checkpoint      ? "incomplete: interrupted, resumes from its checkpoint"
                             : "incomplete: interrupted before its first checkpoint"};
      if (checkpoint && fs.exists(w.partial_dir(t) + "/" + kAcceptedCheckpointFile))
        s.reason += " (one of older code, taken over by --accept-code)";
      continue;
    }
    // Not run in this form: find an earlier run of the same label to say what changed.
    const std::string prefix = t.dir().substr(0, t.dir().size() - 12);
    s = {TaskState::kNew, "new"};
    for (const std::string& name : done) {
      if (name.compare(0, prefix.size(), prefix) != 0 || name.size() != t.dir().size()) continue;
      json record;
      try {
        record = json::parse(fs.read(w.tasks() + "/" + name + "/record.json"));
      } catch (const std::exception&) {
        continue;
      }
      if (!record.is_object() || !record.contains("identity") || !record["identity"].is_object() ||
          record.value("label", "") != t.label)
        continue;
      const json before = record["identity"], now = t.identity(g.tasks);
      if (before.value("engine", json()) != now["engine"])
        s = {TaskState::kCodeChanged,
             "code version changed: " + before.value("engine", json()).dump() + " -> " +
                 now["engine"].get<std::string>()};
      else if (before.value("revision", json()) != now["revision"])
        s = {TaskState::kCodeChanged, "code of the " + t.kind + " task changed: revision " +
                                          before.value("revision", json()).dump() + " -> " +
                                          now["revision"].dump()};
      else if (before.value("params", json()) != now["params"])
        s = {TaskState::kParamsChanged,
             "parameters changed: " + differences(before.value("params", json()), now["params"])};
      else if (before.value("code", json()) != now["code"])
        s = {TaskState::kCodeChanged,
             "code of the " + t.kind + " task changed (its sources differ from those of the " +
                 "build that ran it; --accept-code " + t.kind + " keeps that result)"};
      else
        s = {TaskState::kInputChanged, "input changed (an upstream task changed)"};
      break;
    }
  }
  // A task that runs needs its inputs' outputs: pruned ones run again first (users come
  // after their inputs, so one pass from the end reaches a whole pruned chain).
  for (std::size_t i = g.tasks.size(); i-- > 0;) {
    if (out[i].up_to_date()) continue;
    for (std::size_t in : g.tasks[i].inputs)
      if (pruned[in] && out[in].up_to_date())
        out[in] = {TaskState::kPruned, "pruned: its intermediate outputs are gone and " +
                                           g.tasks[i].kind + " " + g.tasks[i].label +
                                           " needs them; runs again (to the same bytes)"};
  }
  return out;
}

PruneResult prune_intermediates(const TaskGraph& g, const Workspace& w, FileSystem& fs) {
  const std::vector<TaskStatus> status = scan(g, w, fs);
  std::vector<std::vector<std::size_t>> readers(g.tasks.size());
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    for (std::size_t in : g.tasks[i].inputs) readers[in].push_back(i);
  PruneResult r;
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {
    const Task& t = g.tasks[i];
    const std::vector<std::string>& intermediates = task_kind(t.kind).intermediates;
    if (intermediates.empty() || !status[i].up_to_date() || readers[i].empty()) continue;
    if (!std::all_of(readers[i].begin(), readers[i].end(),
                     [&](std::size_t k) { return status[k].up_to_date(); }))
      continue;
    const std::string dir = w.done_dir(t);
    const json record = json::parse(fs.read(dir + "/record.json"));
    std::set<std::string> names = pruned_outputs(dir, fs);
    std::vector<std::string> remove;
    for (const std::string& name : intermediates)
      if (record.at("outputs").contains(name) && fs.exists(dir + "/" + name)) {
        names.insert(name);
        remove.push_back(name);
      }
    if (remove.empty()) continue;
    // The list first: a prune stopped half way leaves outputs listed and still there (they
    // are checked as before), never one gone and not listed (which scan() would take for
    // left behind, as it does any missing intermediate).
    fs.write_atomic(
        dir + "/" + kPrunedFile,
        json({{"format", 1}, {"outputs", names}, {"at", now_iso8601()}}).dump(2) + "\n");
    for (const std::string& name : remove) {
      if (const auto st = fs.stat(dir + "/" + name)) r.bytes += st->size;
      fs.remove_all(dir + "/" + name);
    }
    ++r.tasks;
  }
  return r;
}

std::size_t accept_older_code(TaskGraph& g, const Workspace& w, const FileSystem& fs,
                              const std::vector<std::string>& kinds) {
  bool all = false;
  std::set<std::string> wanted;
  for (const std::string& k : kinds) {
    if (k == "all") {
      all = true;
      continue;
    }
    try {
      task_kind(k);
    } catch (const InputError& e) {
      throw InputError(std::string("--accept-code: ") + e.what() + ", or all");
    }
    wanted.insert(k);
  }
  // The finished results by label: their directories and records.
  std::map<std::string, std::vector<std::pair<std::string, json>>> by_label;
  if (fs.exists(w.tasks()))
    for (const std::string& name : fs.list(w.tasks())) {
      json r;
      try {
        r = json::parse(fs.read(w.tasks() + "/" + name + "/record.json"));
      } catch (const std::exception&) {
        continue;
      }
      if (!r.is_object() || !r.contains("id") || !r["id"].is_string() || !r.contains("label") ||
          !r["label"].is_string() || !r.contains("identity") || !r["identity"].is_object())
        continue;
      by_label[r["label"].get<std::string>()].emplace_back(name, r);
    }
  // The unfinished tasks that left a checkpoint, by label: their partial directories, task
  // descriptions and the CPU time their checkpoints hold.
  struct Unfinished {
    std::string name;
    json task;
    double cpu;
  };
  std::map<std::string, std::vector<Unfinished>> unfinished;
  if (fs.exists(w.partial()))
    for (const std::string& name : fs.list(w.partial())) {
      const std::string d = w.partial() + "/" + name;
      if (!fs.exists(d + "/task.json") || !fs.exists(d + "/checkpoint.json")) continue;
      json t, c;
      try {
        t = json::parse(fs.read(d + "/task.json"));
        c = json::parse(fs.read(d + "/checkpoint.json"));
      } catch (const std::exception&) {
        continue;
      }
      if (!t.is_object() || !t.contains("label") || !t["label"].is_string() ||
          !t.contains("identity") || !t["identity"].is_object())
        continue;
      const double cpu = c.is_object() && c.contains("cpu_seconds") && c["cpu_seconds"].is_number()
                             ? c["cpu_seconds"].get<double>()
                             : 0.0;
      unfinished[t["label"].get<std::string>()].push_back({name, t, cpu});
    }
  g.accepted_code.clear();
  g.accepted_checkpoint.clear();
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {  // inputs come before their users
    Task& t = g.tasks[i];
    const json now = t.identity(g.tasks);
    t.id = sha256_hex(now.dump());  // an input may have taken an older result
    if (fs.exists(w.done_dir(t)) || !(all || wanted.count(t.kind))) continue;
    json key = now;
    key.erase("code");
    for (const auto& [name, record] : by_label[t.label]) {
      json before = record["identity"];
      const json code = before.value("code", json("none"));
      before.erase("code");
      std::string why;
      bool left_behind = false;  // such a result is taken too; scan() redoes them if needed
      if (before != key) continue;
      const std::string old_id = t.id;
      t.id = record["id"].get<std::string>();
      // Only an intact result in the directory its id names is taken.
      try {
        if (w.done_dir(t) != w.tasks() + "/" + name ||
            !outputs_intact(record, w.done_dir(t), fs, task_kind(t.kind).intermediates, left_behind,
                            why)) {
          t.id = old_id;
          continue;
        }
      } catch (const json::exception&) {
        t.id = old_id;
        continue;
      }
      g.accepted_code[i] = code.is_string() ? code.get<std::string>() : "none";
      break;
    }
    if (g.accepted_code.count(i) || fs.exists(w.partial_dir(t) + "/checkpoint.json")) continue;
    const Unfinished* most = nullptr;
    for (const Unfinished& u : unfinished[t.label]) {
      json before = u.task["identity"];
      before.erase("code");
      if (u.name != t.dir() && before == key && (most == nullptr || u.cpu > most->cpu)) most = &u;
    }
    if (most != nullptr) {
      const json code = most->task["identity"].value("code", json("none"));
      g.accepted_checkpoint[i] = {most->name, code.is_string() ? code.get<std::string>() : "none"};
    }
  }
  return g.accepted_code.size();
}

json task_json(const TaskGraph& g, std::size_t index, const Workspace& w) {
  const Task& t = g.tasks[index];
  json inputs = json::array();
  for (std::size_t i : t.inputs)
    inputs.push_back({{"id", g.tasks[i].id}, {"kind", g.tasks[i].kind}, {"dir", g.tasks[i].dir()}});
  return {{"format", 1},
          {"id", t.id},
          {"kind", t.kind},
          {"label", t.label},
          {"dir", t.dir()},
          {"params", t.params},
          {"inputs", inputs},
          {"identity", t.identity(g.tasks)},
          {"work", w.root},
          {"reports", w.reports},
          {"particle_steps", t.particle_steps}};
}

json make_record(const json& task, const std::vector<std::string>& outputs, const std::string& dir,
                 const FileSystem& fs, const std::string& start, double seconds,
                 double cpu_seconds) {
  json out = json::object();
  for (const std::string& name : outputs) {
    const auto st = fs.stat(dir + "/" + name);
    if (!st) throw RunError("task output " + name + " was not written");
    out[name] = {
        {"size", st->size}, {"mtime_ns", st->mtime_ns}, {"sha256", fs.hash(dir + "/" + name)}};
  }
  json record = {{"format", 1},
                 {"id", task["id"]},
                 {"kind", task["kind"]},
                 {"label", task["label"]},
                 {"identity", task["identity"]},
                 {"inputs", task["inputs"]},
                 {"outputs", out},
                 {"code_version", task["identity"]["engine"]},
                 {"build", build_info()},
                 {"host", host_name()},
                 {"pid", static_cast<long>(::getpid())},
                 {"start", start},
                 {"end", now_iso8601()},
                 {"seconds", seconds},
                 {"exit_status", 0}};
  record["builds"] = builds_so_far(dir, fs);
  if (fs.exists(dir + "/" + kAcceptedCheckpointFile)) try {
      const json a = json::parse(fs.read(dir + "/" + kAcceptedCheckpointFile));
      record["accepted_checkpoint"] = a.at("from");
    } catch (const json::exception&) {
      record["accepted_checkpoint"] = "unreadable " + std::string(kAcceptedCheckpointFile);
    }
  if (cpu_seconds >= 0.0) record["cpu_seconds"] = cpu_seconds;
  return record;
}

json builds_so_far(const std::string& dir, const FileSystem& fs) {
  json builds = json::array();
  if (fs.exists(dir + "/checkpoint.json")) {
    json c;
    try {
      c = json::parse(fs.read(dir + "/checkpoint.json"));
    } catch (const json::exception&) {  // (a damaged checkpoint is not resumed from)
    }
    if (c.is_object() && c.contains("builds") && c["builds"].is_array())
      builds = c["builds"];
    else if (c.is_object())
      builds.push_back(nullptr);  // of a granflow whose checkpoints did not name their build
  }
  const json self = build_info();  // last: the build that goes on (or ends it)
  json out = json::array();
  for (const json& b : builds)
    if (b != self) out.push_back(b);
  out.push_back(self);
  return out;
}

std::string checkpoint_dir(const TaskGraph& g, const Workspace& w, std::size_t i) {
  const auto older = g.accepted_checkpoint.find(i);
  return older != g.accepted_checkpoint.end() ? w.partial() + "/" + older->second.dir
                                              : w.partial_dir(g.tasks[i]);
}

TakeOver adopt_accepted_checkpoints(TaskGraph& g, const Workspace& w, FileSystem& fs,
                                    const std::function<std::string(const std::string&)>& in_use) {
  TakeOver r;
  // First every check, then every move: a refusal leaves everything as it was.
  std::vector<std::size_t> go;
  std::string busy;
  for (const auto& [i, older] : g.accepted_checkpoint) {
    const Task& t = g.tasks[i];
    const std::string from = w.partial() + "/" + older.dir, to = w.partial_dir(t);
    const std::string what = t.kind + " " + t.label + ": the checkpoint of older code in " + from;
    // What held when the graph was read may not hold now: the older task may have ended,
    // the task itself may have a checkpoint or a process or job of its own by now.
    if (!fs.exists(from + "/checkpoint.json") || !fs.exists(from + "/task.json")) {
      r.left.push_back(what + " is gone");
      continue;
    }
    if (const std::string own = in_use(to); !own.empty() || fs.exists(to + "/checkpoint.json")) {
      r.left.push_back(what + " is not needed: the task has " +
                       (own.empty() ? "a checkpoint of its own" : "one of its own (" + own + ")"));
      continue;
    }
    if (const std::string by = in_use(from); !by.empty())
      busy += "\n  " + t.kind + " " + t.label + ": " + from + " (" + by + ")";
    else
      go.push_back(i);
  }
  if (!busy.empty())
    throw InputError(
        "--accept-code: these checkpoints of older code are in use, and their tasks would run "
        "twice at once; make again once they have ended (or cancel them), or leave these "
        "tasks out of the targets:" +
        busy);
  for (const std::size_t i : go) {
    const TaskGraph::OlderCheckpoint& older = g.accepted_checkpoint.at(i);
    const std::string from = w.partial() + "/" + older.dir, to = w.partial_dir(g.tasks[i]);
    // Both task locks held across the move: no process can start on either meanwhile.
    const WorkLock hold_from(from + ".lock", "task " + from), hold_to(to + ".lock", "task " + to);
    // The older tasks it holds work of, this one last (one named already was a take-over
    // stopped before its rename: named once).
    json entries = json::array();
    try {
      if (fs.exists(from + "/" + kAcceptedCheckpointFile))
        for (const json& e : json::parse(fs.read(from + "/" + kAcceptedCheckpointFile)).at("from"))
          if (e.value("dir", std::string()) != older.dir) entries.push_back(e);
    } catch (const json::exception&) {
    }
    const json task = json::parse(fs.read(from + "/task.json"), nullptr, false);
    entries.push_back({{"id", task.is_object() ? task.value("id", json()) : json()},
                       {"dir", older.dir},
                       {"code", older.code},
                       {"at", now_iso8601()}});
    fs.write_atomic(from + "/" + kAcceptedCheckpointFile,
                    json({{"format", 1}, {"from", entries}}).dump(2) + "\n");
    // The older task's Slurm job (not live: in_use said so) ran the older directory, not
    // this task; the task is submitted as itself.
    if (fs.exists(from + "/slurm.json")) fs.remove_all(from + "/slurm.json");
    if (fs.exists(to)) fs.remove_all(to);  // (no checkpoint there, nothing running)
    fs.rename(from, to);
    fs.remove_all(from + ".lock");
    ++r.taken;
  }
  g.accepted_checkpoint.clear();
  return r;
}

std::optional<std::string> recorded_slurm_job(const FileSystem& fs, const std::string& dir) {
  if (!fs.exists(dir + "/slurm.json")) return std::nullopt;
  json r;
  try {
    r = json::parse(fs.read(dir + "/slurm.json"));
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (!r.is_object() || !r.contains("job") || !r["job"].is_string()) return std::nullopt;
  return r["job"].get<std::string>();
}

std::string local_in_use(const FileSystem& fs, const std::string& dir) {
  const std::string holder = lock_holder(dir + ".lock");
  if (!holder.empty()) return "its task process: " + holder;
  if (!fs.exists(dir + "/slurm.json")) return "";
  return "it has Slurm job " + recorded_slurm_job(fs, dir).value_or("?") +
         ", which this executor cannot ask about: use --executor slurm";
}

namespace {

/// Opens (creating) a lock file and tries the exclusive lock; -1 with errno on failure.
int try_lock(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

std::string read_holder(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

WorkLock::WorkLock(const std::string& path, const std::string& what, int patience_ms)
    : path_(path) {
  fd_ = try_lock(path);
  for (int waited = 0; fd_ < 0 && errno == EWOULDBLOCK && waited < patience_ms; waited += 10) {
    ::usleep(10000);
    fd_ = try_lock(path);
  }
  if (fd_ < 0) {
    if (errno != EWOULDBLOCK)
      throw InputError("cannot take the lock " + path + ": " + std::strerror(errno));
    const std::string holder = read_holder(path);
    std::istringstream in(holder);
    std::string pid, host, start;
    in >> pid >> host >> start;
    throw InputError("the " + what + " is in use by another granflow " +
                     (what == "work directory" ? "make" : "process") +
                     (pid.empty() ? "" : " (pid " + pid + " on " + host + " since " + start + ")") +
                     "; wait for it to finish");
  }
  // Who held it last: a process of this host that is gone was killed.
  std::istringstream in(read_holder(path));
  long pid = 0;
  std::string host;
  in >> pid >> host;
  took_over_ = pid > 0 && host == host_name() &&
               !(::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
  const std::string text =
      std::to_string(::getpid()) + " " + host_name() + " " + now_iso8601() + "\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    ::close(fd_);
    throw InputError("cannot write the lock " + path + ": " + std::strerror(errno));
  }
}

WorkLock::~WorkLock() {
  if (fd_ >= 0) {
    if (::ftruncate(fd_, 0) != 0) {
      // nothing to do: the lock goes with the descriptor; the stale name is harmless
    }
    ::close(fd_);
  }
}

void WorkLock::remove_file() { ::unlink(path_.c_str()); }

std::size_t stop_leftover_tasks(const Workspace& w, const FileSystem& fs) {
  std::size_t stopped = 0;
  for (const std::string& name : fs.list(w.partial())) {
    if (name.size() < 6 || name.compare(name.size() - 5, 5, ".lock") != 0) continue;
    const std::string path = w.partial() + "/" + name;
    std::istringstream in(lock_holder(path));
    long pid = 0;
    std::string host;
    in >> pid >> host;
    if (pid <= 0 || host != host_name()) continue;  // free, or a task of another host
    ::kill(static_cast<pid_t>(pid), SIGTERM);
    for (int k = 0; k < 400 && !lock_holder(path).empty(); ++k) {
      if (k == 200) ::kill(static_cast<pid_t>(pid), SIGKILL);
      ::usleep(100000);
    }
    ++stopped;
  }
  return stopped;
}

std::string lock_holder(const std::string& path) {
  if (::access(path.c_str(), F_OK) != 0) return "";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // (releases the probe's lock if it got one)
  return held ? read_holder(path) : "";
}

}  // namespace granflow::workflow
