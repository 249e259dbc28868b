// The Slurm executor with the file system and the scheduler faked: every task becomes one
// job whose dependencies are exactly its inputs' jobs, replicas' first chunks form an array,
// nothing queued or running is resubmitted, failed and vanished jobs are, a refused
// submission cancels the make's jobs; cluster profiles and their errors.
#include <catch2/catch.hpp>
#include <map>
#include <set>
#include <sstream>

#include "fake_file_system.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/manifest.hpp"
#include "granflow/workflow/runner.hpp"
#include "granflow/workflow/sha256.hpp"
#include "granflow/workflow/slurm.hpp"
#include "granflow/workflow/workspace.hpp"

using namespace granflow;
using namespace granflow::workflow;
using json = nlohmann::json;

namespace {

const char* kStudy = R"({
  "schema": 1, "study": "t",
  "cells": [{ "name": "S", "N": 150, "L": 15 }],
  "state_points": { "P_e": [20, 60, 180] },
  "material": { "stiffness_number": 10000 },
  "protocol": { "prepare_strain": 10, "steady_strain": 4, "half_period": 4, "cycles": 4, "cycles_per_chunk": 2 },
  "sampling": { "first": 0.02, "count": 16, "bins": 8 }
})";

TaskGraph graph(std::size_t replicas = 1) {
  json j = json::parse(kStudy);
  j["protocol"]["replicas"] = replicas;
  return build_graph(parse_manifest(j.dump(), "test.json"));
}

/// Records submissions; jobs stay as the test sets them.
class FakeScheduler : public Scheduler {
 public:
  explicit FakeScheduler(granflow::test::FakeFileSystem& fs) : fs_(fs) {}
  std::map<std::string, Submission> submissions;  ///< by job id
  std::map<std::string, std::string> scripts;     ///< by job id: the script as submitted
  std::map<std::string, JobInfo> known;           ///< what query() answers (array elements)
  std::vector<std::string> order, released, cancelled;
  int queries = 0;
  int fail_at = -1;  ///< the submission (0-based) that sbatch refuses

  std::string submit(const Submission& s) override {
    if (static_cast<int>(order.size()) == fail_at)
      throw RunError("sbatch failed (exit 1): sbatch: error: Invalid account or account/partition");
    const std::string id = std::to_string(next_++);
    submissions[id] = s;
    scripts[id] = fs_.read(s.script);
    order.push_back(id);
    if (s.array.empty())
      set(id, JobState::kQueued, "PENDING", "JobHeldUser");
    else
      for (std::size_t k : s.array)
        set(id + "_" + std::to_string(k), JobState::kQueued, "PENDING", "JobHeldUser");
    return id;
  }
  void release(const std::vector<std::string>& ids) override {
    released.insert(released.end(), ids.begin(), ids.end());
  }
  std::map<std::string, JobInfo> query(const std::vector<std::string>& ids) override {
    ++queries;
    std::map<std::string, JobInfo> out;
    for (const std::string& id : ids)
      if (known.count(id)) out[id] = known.at(id);
    return out;
  }
  void cancel(const std::vector<std::string>& ids) override {
    cancelled.insert(cancelled.end(), ids.begin(), ids.end());
  }
  void set(const std::string& id, JobState s, const std::string& word,
           const std::string& reason = "None", int exit_code = 0) {
    known[id] = {id, s, word, reason, exit_code};
  }

 private:
  granflow::test::FakeFileSystem& fs_;
  int next_ = 100;
};

/// A process runner for calls that must not start anything.
class NoProcesses : public ProcessRunner {
 public:
  int start(const std::vector<std::string>&, const std::string&) override {
    throw RunError("no processes here");
  }
  std::pair<int, int> wait_any() override { throw RunError("no processes here"); }
  std::optional<std::pair<int, int>> poll(int) override { return std::nullopt; }
};

const Workspace kWork{"work/t"};

json slurm_json(const granflow::test::FakeFileSystem& fs, const Task& t) {
  return json::parse(fs.read(kWork.partial_dir(t) + "/slurm.json"));
}
std::string job_of(const granflow::test::FakeFileSystem& fs, const Task& t) {
  return slurm_json(fs, t)["job"].get<std::string>();
}

/// What `granflow task` does at the end: outputs, record, rename.
void finish(granflow::test::FakeFileSystem& fs, const Task& t) {
  const std::string dir = kWork.partial_dir(t);
  const json task = json::parse(fs.read(dir + "/task.json"));
  fs.write_atomic(dir + "/out.txt", t.id);
  json record = task;
  record["outputs"] = {{"out.txt",
                        {{"size", 64},
                         {"mtime_ns", fs.mtimes[dir + "/out.txt"]},
                         {"sha256", fs.hash(dir + "/out.txt")}}}};
  fs.write_atomic(dir + "/record.json", record.dump());
  fs.make_dirs(kWork.tasks());
  fs.rename(dir, kWork.done_dir(t));
}

std::set<std::string> submitted_since(const FakeScheduler& s, std::size_t from) {
  return {s.order.begin() + static_cast<std::ptrdiff_t>(from), s.order.end()};
}

int run(const TaskGraph& g, granflow::test::FakeFileSystem& fs, FakeScheduler& s, std::ostream& out,
        const SlurmProfile& p = {}) {
  MakeOptions o;
  o.executor = "slurm";
  o.granflow = "/opt/granflow/bin/granflow";
  return make_slurm(g, kWork, fs, s, p, o, out);
}

}  // namespace

TEST_CASE("slurm: one held job per task, after exactly its inputs' jobs, then released",
          "[workflow][slurm]") {
  const TaskGraph g = graph();
  granflow::test::FakeFileSystem fs;
  FakeScheduler s(fs);
  std::ostringstream out;
  REQUIRE(run(g, fs, s, out) == 0);
  REQUIRE(s.order.size() == g.tasks.size());  // no replicas: no arrays
  std::set<std::string> ids;
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {
    const Task& t = g.tasks[i];
    const std::string dir = kWork.partial_dir(t);
    // The partial directory exactly as the local executor writes it, plus the script.
    CHECK(fs.read(dir + "/task.json") == task_json(g, i, kWork).dump(2) + "\n");
    const std::string id = job_of(fs, t);
    ids.insert(id);
    const Submission& sub = s.submissions.at(id);
    CHECK(sub.script == dir + "/slurm.sh");
    CHECK(sub.hold);
    CHECK(sub.array.empty());
    std::set<std::string> want;
    for (std::size_t in : t.inputs) want.insert(job_of(fs, g.tasks[in]));
    CHECK(std::set<std::string>(sub.after_ok.begin(), sub.after_ok.end()) == want);
    CHECK(sub.after_ok.size() == want.size());
    const std::string& script = s.scripts.at(id);
    CHECK_THAT(script, Catch::Contains("#SBATCH --output=" + dir + "/log.txt\n"));
    CHECK_THAT(script, Catch::Contains("#SBATCH --open-mode=append\n"));
    CHECK_THAT(script, Catch::Contains("exec '/opt/granflow/bin/granflow' task '" + dir + "'\n"));
    CHECK_THAT(script, !Catch::Contains("--partition"));  // no profile: the cluster's defaults
  }
  CHECK(ids.size() == g.tasks.size());
  CHECK(std::set<std::string>(s.released.begin(), s.released.end()) == ids);
  CHECK(s.cancelled.empty());
  // Nothing is done yet: status still says incomplete, and make says what it submitted.
  for (const TaskStatus& st : scan(g, kWork, fs)) CHECK(st.state == TaskState::kIncomplete);
  CHECK_THAT(out.str(), Catch::Contains("submitted steady S/P_e=60 as job "));
}

TEST_CASE("slurm: nothing queued or running is resubmitted, failed and vanished jobs are",
          "[workflow][slurm]") {
  const TaskGraph g = graph();
  granflow::test::FakeFileSystem fs;
  FakeScheduler s(fs);
  std::ostringstream out;
  REQUIRE(run(g, fs, s, out) == 0);
  const std::size_t first = s.order.size();
  // A second make while everything is queued submits nothing.
  std::ostringstream again;
  CHECK(run(g, fs, s, again) == 0);
  CHECK(s.order.size() == first);
  CHECK_THAT(again.str(), Catch::Contains("nothing to submit; " + std::to_string(first) +
                                          " tasks queued or running"));
  CHECK_THAT(again.str(), Catch::Contains("queued   prepare S/P_e=20: job "));
  // The preparations finish, the steady tasks run: still nothing to submit.
  for (const Task& t : g.tasks) {
    const std::string id = job_of(fs, t);
    if (t.kind == "prepare") {
      finish(fs, t);
      s.set(id, JobState::kDone, "COMPLETED");
    } else if (t.kind == "steady") {
      s.set(id, JobState::kRunning, "RUNNING");
    } else {
      s.set(id, JobState::kQueued, "PENDING", "Dependency");
    }
  }
  std::ostringstream running;
  CHECK(run(g, fs, s, running) == 0);
  CHECK(s.order.size() == first);
  CHECK_THAT(running.str(), Catch::Contains("running  steady S/P_e=20: job "));
  // steady S/P_e=20 fails; Slurm has cancelled its first chunk and not yet the second.
  const Task& c0 = g.tasks[g.find("S/P_e=20/r0/c0")];
  const Task& c1 = g.tasks[g.find("S/P_e=20/r0/c1")];
  const Task& steady = g.tasks[c0.inputs[0]];
  REQUIRE(steady.kind == "steady");
  s.set(job_of(fs, steady), JobState::kFailed, "FAILED", "NonZeroExitCode", 3);
  s.set(job_of(fs, c0), JobState::kFailed, "CANCELLED", "DependencyNeverSatisfied");
  const std::string old_steady = job_of(fs, steady), old_c1 = job_of(fs, c1);
  // To resubmit: the failed task and everything downstream of it, nothing else; to cancel
  // first: the downstream jobs Slurm has not cancelled yet (they wait for the failed job).
  std::set<std::size_t> downstream = {c0.inputs[0]};
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    for (std::size_t in : g.tasks[i].inputs)
      if (downstream.count(in)) downstream.insert(i);
  CHECK(downstream.size() >= 3);
  std::set<std::string> stale;
  for (std::size_t i : downstream)
    if (s.known.at(job_of(fs, g.tasks[i])).live()) stale.insert(job_of(fs, g.tasks[i]));
  CHECK(stale.count(old_c1));
  std::ostringstream redo;
  CHECK(run(g, fs, s, redo) == 0);
  std::set<std::string> want;
  for (std::size_t i : downstream) want.insert(job_of(fs, g.tasks[i]));
  CHECK(submitted_since(s, first) == want);
  CHECK(std::set<std::string>(s.cancelled.begin(), s.cancelled.end()) == stale);
  // The new steady job waits for nothing (its input is done); the chunks for the new jobs.
  CHECK(s.submissions.at(job_of(fs, steady)).after_ok.empty());
  CHECK(s.submissions.at(job_of(fs, c0)).after_ok == std::vector<std::string>{job_of(fs, steady)});
  CHECK(s.submissions.at(job_of(fs, c1)).after_ok == std::vector<std::string>{job_of(fs, c0)});
  CHECK(slurm_json(fs, steady)["previous_job"] == old_steady);
  CHECK_THAT(redo.str(), Catch::Contains("FAILED (NonZeroExitCode)"));
  CHECK_THAT(redo.str(), Catch::Contains("cancelling job " + old_c1 + " PENDING (Dependency)"));
  // A chunk whose job vanished while its input still runs waits for that running job.
  const Task& c0_60 = g.tasks[g.find("S/P_e=60/r0/c0")];
  s.known.erase(job_of(fs, c0_60));
  const std::size_t before = s.order.size();
  std::ostringstream later;
  CHECK(run(g, fs, s, later) == 0);
  std::set<std::string> again_want;  // it and everything downstream (which waited for the lost job)
  std::set<std::size_t> lost = {g.find("S/P_e=60/r0/c0")};
  for (std::size_t i = 0; i < g.tasks.size(); ++i)  // graph order: inputs come first
    for (std::size_t in : g.tasks[i].inputs)
      if (lost.count(in)) lost.insert(i);
  for (std::size_t i : lost) again_want.insert(job_of(fs, g.tasks[i]));
  CHECK(submitted_since(s, before) == again_want);
  const Task& steady_60 = g.tasks[c0_60.inputs[0]];
  CHECK(s.submissions.at(job_of(fs, c0_60)).after_ok ==
        std::vector<std::string>{job_of(fs, steady_60)});
}

TEST_CASE("slurm: the replicas' first chunks of a state point are one job array",
          "[workflow][slurm]") {
  const TaskGraph g = graph(3);
  granflow::test::FakeFileSystem fs;
  FakeScheduler s(fs);
  std::ostringstream out;
  REQUIRE(run(g, fs, s, out) == 0);
  std::size_t first_chunks = 0;
  for (const Task& t : g.tasks) first_chunks += t.label.size() > 3 && t.label.ends_with("/c0");
  REQUIRE(first_chunks == 9);
  CHECK(s.order.size() == g.tasks.size() - first_chunks + 3);  // one array per state point
  for (const char* point : {"S/P_e=20", "S/P_e=60", "S/P_e=180"}) {
    const std::string p = point;
    const Task& steady = g.tasks[g.tasks[g.find(p + "/r0/c0")].inputs[0]];
    REQUIRE(steady.kind == "steady");
    const std::string array = slurm_json(fs, g.tasks[g.find(p + "/r0/c0")])["array_job"];
    const Submission& sub = s.submissions.at(array);
    CHECK(sub.array == std::vector<std::size_t>{0, 1, 2});
    CHECK(sub.after_ok == std::vector<std::string>{job_of(fs, steady)});
    for (int r = 0; r < 3; ++r) {
      const std::string rr = "/r" + std::to_string(r);
      const Task& c0 = g.tasks[g.find(p + rr + "/c0")];
      const Task& c1 = g.tasks[g.find(p + rr + "/c1")];
      CHECK(job_of(fs, c0) == array + "_" + std::to_string(r));
      CHECK(s.submissions.at(job_of(fs, c1)).after_ok ==
            std::vector<std::string>{array + "_" + std::to_string(r)});
      CHECK_THAT(s.scripts.at(array), Catch::Contains("  " + std::to_string(r) + ") dir='" +
                                                      kWork.partial_dir(c0) + "' ;;"));
    }
  }
  // Replica 1's first chunk failed alone: resubmitted as a single job, not an array, with
  // its second chunk (cancelled by Slurm); the other replicas' jobs stay.
  const std::size_t r1 = g.find("S/P_e=60/r1/c0");
  s.set(job_of(fs, g.tasks[r1]), JobState::kFailed, "FAILED", "NonZeroExitCode", 3);
  s.set(job_of(fs, g.tasks[r1 + 1]), JobState::kFailed, "CANCELLED", "DependencyNeverSatisfied");
  std::set<std::size_t> downstream = {r1};
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    for (std::size_t in : g.tasks[i].inputs)
      if (downstream.count(in)) downstream.insert(i);
  const std::size_t before = s.order.size();
  CHECK(run(g, fs, s, out) == 0);
  CHECK(s.order.size() == before + downstream.size());
  CHECK(s.submissions.at(job_of(fs, g.tasks[r1])).array.empty());
  CHECK(job_of(fs, g.tasks[g.find("S/P_e=60/r0/c0")]).ends_with("_0"));
}

TEST_CASE("slurm: a refused submission cancels every job of that make", "[workflow][slurm]") {
  const TaskGraph g = graph();
  granflow::test::FakeFileSystem fs;
  FakeScheduler s(fs);
  s.fail_at = 5;
  std::ostringstream out;
  CHECK_THROWS_AS(run(g, fs, s, out), RunError);
  try {
    run(g, fs, s, out);
  } catch (const RunError& e) {
    CHECK_THAT(e.what(), Catch::Contains("Invalid account"));
    CHECK_THAT(e.what(), Catch::Contains("were cancelled"));
  }
  CHECK(s.released.empty());
  CHECK(std::set<std::string>(s.cancelled.begin(), s.cancelled.end()) ==
        std::set<std::string>(s.order.begin(), s.order.end()));
  for (const auto& [path, text] : fs.files) CHECK(!path.ends_with("/slurm.json"));
  CHECK(fs.list(kWork.partial()).empty());  // the directories it had created are gone too
}

TEST_CASE("slurm: dry run and status touch nothing, local make refuses slurm options",
          "[workflow][slurm]") {
  const TaskGraph g = graph();
  granflow::test::FakeFileSystem fs;
  FakeScheduler s(fs);
  MakeOptions o;
  o.executor = "slurm";
  o.dry_run = true;
  std::ostringstream out;
  CHECK(make_slurm(g, kWork, fs, s, {}, o, out) == 0);
  CHECK(fs.files.empty());
  CHECK(s.order.empty());
  const std::string n = std::to_string(g.tasks.size());
  CHECK_THAT(out.str(), Catch::Contains(n + " of " + n + " tasks would be submitted"));
  // Without slurm.json files the scheduler is not even asked (local users need no Slurm).
  const auto jobs = task_jobs(g, kWork, fs, {}, s);
  CHECK(s.queries == 0);
  for (const auto& j : jobs) CHECK(!j);
  NoProcesses none;
  CHECK_THROWS_AS(make(g, kWork, fs, none, o, out), InputError);
  CHECK(job_state_from_slurm("PENDING") == JobState::kQueued);
  CHECK(job_state_from_slurm("COMPLETING") == JobState::kRunning);
  CHECK(job_state_from_slurm("COMPLETED") == JobState::kDone);
  CHECK(job_state_from_slurm("TIMEOUT") == JobState::kFailed);
  CHECK(job_state_from_slurm("OUT_OF_MEMORY") == JobState::kFailed);
}

TEST_CASE("slurm profiles: keys into #SBATCH lines, errors that name the key",
          "[workflow][slurm][profile]") {
  const SlurmProfile p = parse_profile(R"({
    // comments are allowed
    "partition": "debug", "account": "granular",
    "time": { "reversal": "1-00:00:00", "default": "30:00" },
    "mem": "2G", "sbatch_args": ["--qos=short", "--constraint=skylake"],
    "granflow": "/opt/granflow/bin/granflow"
  })",
                                       "cluster.json");
  CHECK(p.partition == "debug");
  CHECK(p.time.at("reversal") == "1-00:00:00");
  const TaskGraph g = graph();
  granflow::test::FakeFileSystem fs;
  FakeScheduler s(fs);
  std::ostringstream out;
  REQUIRE(run(g, fs, s, out, p) == 0);
  const std::string prep = s.scripts.at(job_of(fs, g.tasks[g.find("S/P_e=20")]));
  const std::string chunk = s.scripts.at(job_of(fs, g.tasks[g.find("S/P_e=20/r0/c1")]));
  for (const std::string& script : {prep, chunk}) {
    CHECK_THAT(script, Catch::Contains("#SBATCH --partition=debug\n#SBATCH --account=granular\n"));
    CHECK_THAT(script, Catch::Contains("#SBATCH --mem=2G\n#SBATCH --qos=short\n#SBATCH "
                                       "--constraint=skylake\n"));
  }
  CHECK_THAT(prep, Catch::Contains("#SBATCH --time=30:00\n"));
  CHECK_THAT(chunk, Catch::Contains("#SBATCH --time=1-00:00:00\n"));
  CHECK(parse_profile(R"({ "time": "2:00:00" })", "p").time.at("default") == "2:00:00");
  CHECK(parse_profile("{}", "p").partition.empty());
  // Longer options that merely start like a reserved one stay allowed.
  CHECK(parse_profile(R"({ "sbatch_args": ["--mem-per-cpu=2G", "--time-min=10"] })", "p")
            .sbatch_args.size() == 2);

  auto fails = [](const std::string& text, const std::string& what) {
    CHECK_THROWS_AS(parse_profile(text, "cluster.json"), InputError);
    CHECK_THROWS_WITH(parse_profile(text, "cluster.json"), Catch::Contains(what));
  };
  fails(R"({ "partiton": "debug" })",
        "cluster.json: /partiton: unknown key; allowed: partition, account, time, mem, "
        "sbatch_args, granflow");
  fails(R"({ "partition": 3 })",
        "cluster.json: /partition: 3 has the wrong type; allowed: a string");
  fails(R"({ "partition": "de bug" })", "/partition: 'de bug' is not a partition name");
  fails(R"({ "time": { "reversal": "2h" } })",
        "/time/reversal: '2h' is not a Slurm time limit; allowed: MM, MM:SS, HH:MM:SS");
  fails(R"({ "time": { "aggregat": "10" } })", "/time/aggregat: unknown task kind");
  fails(R"({ "time": 60 })", "/time: 60 has the wrong type");
  fails(R"({ "mem": "2GB" })", "/mem: '2GB' is not a Slurm memory size");
  fails(R"({ "sbatch_args": "--qos=short" })", "/sbatch_args: \"--qos=short\" has the wrong type");
  fails(R"({ "sbatch_args": ["--qos=short", "--dependency=afterok:1"] })",
        "/sbatch_args/1: '--dependency=afterok:1' is not allowed here: set by make");
  fails(R"({ "sbatch_args": ["-pdebug"] })",
        "/sbatch_args/0: '-pdebug' is not allowed here: use the key /partition");
  // Abbreviations sbatch would take for a reserved option (getopt_long prefixes).
  fails(R"({ "sbatch_args": ["--out=x.log"] })",
        "/sbatch_args/0: '--out=x.log' is not allowed here: the log is <partial dir>/log.txt");
  fails(R"({ "sbatch_args": ["--dep=afterok:1"] })",
        "/sbatch_args/0: '--dep=afterok:1' is not allowed here: set by make");
  fails(R"({ "sbatch_args": ["--part", "debug"] })",
        "/sbatch_args/0: '--part' is not allowed here: use the key /partition");
  fails(R"({ "sbatch_args": ["--comment=a b"] })",
        "/sbatch_args/0: '--comment=a b' is not one sbatch option");
  fails(R"({ "granflow": "granflow" })", "/granflow: 'granflow' is not an absolute path");
  fails(R"({ "partition": )", "cluster.json: not valid JSON");
  fails(R"([1])", "a profile is a JSON object");
  granflow::test::FakeFileSystem none;
  CHECK_THROWS_WITH(load_profile(none, "missing.json"),
                    Catch::Contains("--profile: ") && Catch::Contains("missing.json"));
}
