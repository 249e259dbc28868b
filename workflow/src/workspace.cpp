#include "granflow/workflow/workspace.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "granflow/geometry/error.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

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

bool outputs_intact(const json& record, const std::string& dir, const FileSystem& fs,
                    std::string& why) {
  if (!record.contains("outputs")) {
    why = "record has no outputs";
    return false;
  }
  for (const auto& [name, meta] : record["outputs"].items()) {
    const auto st = fs.stat(dir + "/" + name);
    if (!st) {
      why = "output " + name + " is missing";
      return false;
    }
    if (st->size != meta["size"].get<std::uint64_t>()) {
      why = "output " + name + " changed size";
      return false;
    }
    if (st->mtime_ns != meta["mtime_ns"].get<std::int64_t>() &&
        fs.hash(dir + "/" + name) != meta["sha256"]) {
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
  }
  return "?";
}

std::vector<TaskStatus> scan(const TaskGraph& g, const Workspace& w, const FileSystem& fs) {
  std::vector<TaskStatus> out(g.tasks.size());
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
      if (record.value("id", "") != t.id)
        s = {TaskState::kCorrupt, "corrupt: record is of another task"};
      else if (!outputs_intact(record, dir, fs, why))
        s = {TaskState::kCorrupt, "corrupt: " + why};
      else
        s = {TaskState::kDone, "up to date"};
      continue;
    }
    if (fs.exists(w.partial_dir(t) + "/task.json")) {
      const bool checkpoint = fs.exists(w.partial_dir(t) + "/checkpoint.json");
      s = {TaskState::kIncomplete, checkpoint
                                       ? "incomplete: interrupted, resumes from its checkpoint"
                                       : "incomplete: interrupted before its first checkpoint"};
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
      if (record.value("label", "") != t.label) continue;
      const json before = record["identity"], now = t.identity(g.tasks);
      if (before["engine"] != now["engine"])
        s = {TaskState::kCodeChanged,
             "code version changed: " + before["engine"].get<std::string>() + " -> " +
                 now["engine"].get<std::string>()};
      else if (before["params"] != now["params"])
        s = {TaskState::kParamsChanged,
             "parameters changed: " + differences(before["params"], now["params"])};
      else
        s = {TaskState::kInputChanged, "input changed (an upstream task changed)"};
      break;
    }
  }
  return out;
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
                 const FileSystem& fs, const std::string& start, double seconds) {
  json out = json::object();
  for (const std::string& name : outputs) {
    const auto st = fs.stat(dir + "/" + name);
    if (!st) throw RunError("task output " + name + " was not written");
    out[name] = {
        {"size", st->size}, {"mtime_ns", st->mtime_ns}, {"sha256", fs.hash(dir + "/" + name)}};
  }
  return {{"format", 1},
          {"id", task["id"]},
          {"kind", task["kind"]},
          {"label", task["label"]},
          {"identity", task["identity"]},
          {"inputs", task["inputs"]},
          {"outputs", out},
          {"code_version", task["identity"]["engine"]},
          {"host", host_name()},
          {"pid", static_cast<long>(::getpid())},
          {"start", start},
          {"end", now_iso8601()},
          {"seconds", seconds},
          {"exit_status", 0}};
}

WorkLock::WorkLock(const std::string& path) : path_(path) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const std::string text =
          std::to_string(::getpid()) + " " + host_name() + " " + now_iso8601() + "\n";
      const ssize_t n = ::write(fd, text.data(), text.size());
      ::close(fd);
      if (n != static_cast<ssize_t>(text.size())) throw InputError("cannot write the lock " + path);
      return;
    }
    if (errno != EEXIST)
      throw InputError("cannot create the lock " + path + ": " + std::strerror(errno));
    std::ifstream in(path);
    long pid = 0;
    std::string host, start;
    in >> pid >> host >> start;
    const bool here = host == host_name();
    const bool alive = pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
    if (here && !alive) {  // a killed run's lock: take it over
      ::unlink(path.c_str());
      took_over_ = true;
      continue;
    }
    throw InputError("the work directory is in use by another granflow make (pid " +
                     std::to_string(pid) + " on " + host + " since " + start +
                     "); wait for it to finish" +
                     (here ? "" : ", or remove " + path + " if that run is dead"));
  }
  throw InputError("cannot take the lock " + path);
}

WorkLock::~WorkLock() { ::unlink(path_.c_str()); }

}  // namespace granflow::workflow
