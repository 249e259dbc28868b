// The workflow: manifest validation, task identities (which changes rerun what), the scan
// and the runner, with the file system and the process runner faked behind their interfaces.
#include <gsl/gsl_version.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "fake_file_system.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/build_info.hpp"
#include "granflow/workflow/execute.hpp"
#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/manifest.hpp"
#include "granflow/workflow/progress.hpp"
#include "granflow/workflow/runner.hpp"
#include "granflow/workflow/sha256.hpp"
#include "granflow/workflow/slurm.hpp"
#include "granflow/workflow/system.hpp"
#include "granflow/workflow/task_kinds.hpp"
#include "granflow/workflow/workspace.hpp"

using namespace granflow;
using namespace granflow::workflow;
using json = nlohmann::json;

namespace {

const char* kSmoke = R"({
  // comments are allowed
  "schema": 1, "study": "t", "title": "a title",
  "cells": [{ "name": "S", "N": 150, "L": 15 }],
  "state_points": { "P_e": [20, 60, 180] },
  "material": { "stiffness_number": 10000 },
  "protocol": { "prepare_strain": 10, "steady_strain": 4, "half_period": 4, "cycles": 4, "cycles_per_chunk": 2 },
  "sampling": { "first": 0.02, "count": 16, "bins": 8 }
})";

json smoke() { return json::parse(kSmoke, nullptr, true, true); }
Study study_of(const json& j) { return parse_manifest(j.dump(), "test.json"); }

std::map<std::string, std::string> ids(const json& j) {
  std::map<std::string, std::string> out;
  for (const Task& t : build_graph(study_of(j)).tasks) out[t.kind + " " + t.label] = t.id;
  return out;
}

/// Labels whose identity differs between two manifests (or that exist in only one).
std::set<std::string> changed(const json& a, const json& b) {
  const auto x = ids(a), y = ids(b);
  std::set<std::string> out;
  for (const auto& [label, id] : y)
    if (!x.count(label) || x.at(label) != id) out.insert(label);
  return out;
}

}  // namespace

TEST_CASE("SHA-256 matches the FIPS 180-4 test vectors", "[workflow]") {
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("manifests: defaults, and errors that name the key", "[workflow][manifest]") {
  const Study s = study_of(smoke());
  CHECK(s.cells[0].length == 15.0);
  CHECK(s.cells[0].wall_thickness == 1.5);  // default
  CHECK(s.material.restitution == 0.5);
  CHECK(s.stiffness_for(60.0) == 10000.0 * 60.0);
  CHECK(s.sampling.times(4.0).back() == Approx(4.0));
  auto fails = [](json j, const std::string& what) {
    CHECK_THROWS_WITH(study_of(j), Catch::Contains(what));
  };
  json j = smoke();
  j["material"]["restitutoin"] = 0.5;
  fails(j, "/material/restitutoin: unknown key; allowed in /material: kn, stiffness_number");
  j = smoke();
  j["material"]["restitution"] = 1.5;
  fails(j, "/material/restitution: 1.5 is out of range; allowed: a number > 0 and <= 1");
  j = smoke();
  j["cells"][0]["N"] = "many";
  fails(j, "/cells/0/N: \"many\" has the wrong type; allowed: an integer");
  j = smoke();
  j.erase("state_points");
  fails(j, "/state_points: required key missing");
  j = smoke();
  j["schema"] = 2;
  fails(j, "/schema: version 2 is not supported");
  j = smoke();
  j["study"] = "..";
  fails(j, "/study: '..' is not a name");
  j = smoke();
  j["material"]["kn"] = 1e6;
  fails(j, "/material/kn: excludes /material/stiffness_number");
  j = smoke();
  j["protocol"]["half_period"] = 1.0;
  j["sampling"]["last"] = 2.0;
  fails(j, "/protocol/half_period: 1 is shorter than the sampling");
  j = smoke();
  j["material"]["dt_fraction"] = 0.19;
  j["cells"][0]["diameters"] = "uniform:0.2:1.8";
  fails(j, "/material/dt_fraction: 0.19 is too large for the lightest grains");
  j = smoke();
  j["cells"][0]["N"] = 10;
  fails(j, "/cells/0/N: the cell cannot hold a flowing region");
  j = smoke();
  j["state_points"]["P_e"] = {20, 20};
  fails(j, "/state_points/P_e/1: repeats a state point");
  CHECK_THROWS_WITH(parse_manifest("{ \"schema\": 1, ", "bad.json"),
                    Catch::Contains("bad.json: not valid JSON"));
}

TEST_CASE("a cross-check study: one task per part, no cells needed", "[workflow][manifest]") {
  const json hard = {{"schema", 1}, {"study", "h"}, {"crosscheck", {{"parts", {2, 1}}}}};
  const Study s = study_of(hard);
  CHECK(s.cells.empty());
  CHECK(s.crosscheck["gas"]["phi"] == json({0.5, 0.65}));  // defaults filled in
  CHECK(s.crosscheck["cell"]["stiffness"].size() == 5);
  const TaskGraph g = build_graph(s);
  REQUIRE(g.tasks.size() == 3);
  CHECK(g.tasks[0].label == "crosscheck/part2");
  CHECK(g.tasks[0].params["cell"].contains("phi_binary"));
  CHECK_FALSE(g.tasks[0].params["cell"].contains("phi_dense"));  // part 3's cases only
  // Part 2 runs with its own material: e_n = 0.9, TC off, its own strain (docs/crosscheck.md).
  CHECK(g.tasks[0].params["cell"]["restitution"] == 0.9);
  CHECK(g.tasks[0].params["cell"]["tc"] == false);
  CHECK(g.tasks[0].params["cell"]["strain"] == 300);
  CHECK_FALSE(g.tasks[0].params["cell"].contains("restitution_binary"));
  CHECK(g.tasks[0].params.contains("gas") == false);
  CHECK(g.tasks[1].params.contains("gas"));
  CHECK(g.tasks[0].particle_steps > 0.0);
  CHECK(g.tasks[2].kind == "report");
  CHECK(g.tasks[2].inputs == std::vector<std::size_t>{0, 1});
  // A part's parameters change only that part (and the report).
  json other = hard;
  other["crosscheck"]["cell"] = {{"phi_dense", {0.77}}};
  CHECK(changed(hard, other) == std::set<std::string>{"report h"});
  other["crosscheck"]["cell"]["phi_binary"] = {0.7};
  CHECK(changed(hard, other) == std::set<std::string>{"crosscheck crosscheck/part2", "report h"});
  // Neither cells nor a cross-check; cells without state points; a bad part; a short ladder.
  auto fails = [](json j, const std::string& what) {
    CHECK_THROWS_WITH(study_of(j), Catch::Contains(what));
  };
  fails({{"schema", 1}, {"study", "x"}}, "/cells: required key missing");
  json j = smoke();
  j.erase("state_points");
  fails(j, "/state_points: required key missing");
  j = hard;
  j["crosscheck"]["parts"] = {4};
  fails(j, "/crosscheck/parts/0: 4 is out of range");
  j = hard;
  j["crosscheck"]["gas"] = {{"stiffness", {1e3, 1e4}}};
  fails(j, "/crosscheck/gas/stiffness: 2 elements");
  // The cross-check's ranges are its library's (one table): values the library refuses no
  // longer validate and then fail in the middle of `make`.
  j = hard;
  j["crosscheck"]["cell"] = {{"phi_binary", {0.45}}};
  fails(j, "/crosscheck/cell/phi_binary/0: 0.45 is out of range");
  j = hard;
  j["crosscheck"]["cell"] = {{"L", 5.5}};
  fails(j, "/crosscheck/cell/L: 5.5 is out of range");
}

TEST_CASE("a manifest's discussion file travels with the report options", "[workflow][manifest]") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("granflow-discussion-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  nlohmann::json j = smoke();
  j["report"] = {{"discussion", "notes.md"}};
  std::ofstream(dir / "study.json") << j.dump();
  // Absent file: an input error naming the key, before any task exists.
  CHECK_THROWS_WITH(load_manifest((dir / "study.json").string()),
                    Catch::Contains("/report/discussion") && Catch::Contains("notes.md"));
  std::ofstream(dir / "notes.md") << "The fits agree.\n";
  const Study a = load_manifest((dir / "study.json").string());
  CHECK(a.report["discussion_text"] == "The fits agree.\n");
  // Editing the discussion reruns the report task only.
  const TaskGraph ga = build_graph(a);
  std::ofstream(dir / "notes.md") << "The fits disagree.\n";
  const TaskGraph gb = build_graph(load_manifest((dir / "study.json").string()));
  REQUIRE(ga.tasks.size() == gb.tasks.size());
  for (std::size_t i = 0; i < ga.tasks.size(); ++i)
    CHECK((ga.tasks[i].id == gb.tasks[i].id) == (ga.tasks[i].kind != "report"));
  // Only files of the manifest's folder: no absolute path, no way out, not through a link.
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / "more.md") << "More.\n";
  fs::create_symlink("/etc/passwd", dir / "link.md");
  for (const char* name : {"/etc/passwd", "../passwd", "sub/../../x.md", "link.md"}) {
    j["report"] = {{"discussion", name}};
    std::ofstream(dir / "study.json") << j.dump();
    INFO(name);
    CHECK_THROWS_WITH(load_manifest((dir / "study.json").string()),
                      Catch::Contains("outside the manifest's folder"));
  }
  j["report"] = {{"discussion", "sub/more.md"}};
  std::ofstream(dir / "study.json") << j.dump();
  CHECK(load_manifest((dir / "study.json").string()).report["discussion_text"] == "More.\n");
  fs::remove_all(dir);
}

TEST_CASE("docs/manifest.md holds the schema table", "[workflow][docs]") {
  std::ifstream in(GRANFLOW_SOURCE_DIR "/docs/manifest.md");
  REQUIRE(in);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string doc = buf.str();
  const std::string begin = "-->\n", end_marker = "<!-- end of schema table -->";
  const auto a = doc.find(begin, doc.find("<!-- schema table")) + begin.size();
  const auto b = doc.find(end_marker);
  REQUIRE(b != std::string::npos);
  CHECK(doc.substr(a, b - a) ==
        schema_markdown());  // regenerate: granflow validate --schema-markdown
}

TEST_CASE("task identities: what a change reruns", "[workflow][graph]") {
  const json base = smoke();
  const TaskGraph g = build_graph(study_of(base));
  CHECK(g.tasks.size() ==
        3 * (1 + 1 + 2 + 1) + 2);  // prepare, steady, two chunks, aggregate; fit, report
  CHECK(changed(base, base).empty());
  json j = base;
  j["title"] = "another title";  // affects no simulation and no fit: only the report
  j["report"] = {{"figures", false}};
  CHECK(changed(base, j) == std::set<std::string>{"report t"});
  j = base;
  j["material"]["restitution"] = 0.6;  // everything downstream of preparation
  CHECK(changed(base, j).size() == g.tasks.size());
  j = base;
  j["protocol"]["half_period"] = 5.0;  // only the reversal chunks and what reads them
  const auto hp = changed(base, j);
  CHECK(hp.size() == 6 + 3 + 2);
  for (const auto& label : hp)
    CHECK((label.rfind("reversal ", 0) == 0 || label.rfind("aggregate ", 0) == 0 ||
           label == "fit S" || label == "report t"));
  j = base;
  j["protocol"]["cycles"] = 6;  // one more chunk per state point, the others reused
  const auto more = changed(base, j);
  CHECK(more == std::set<std::string>{"reversal S/P_e=20/r0/c2", "reversal S/P_e=60/r0/c2",
                                      "reversal S/P_e=180/r0/c2", "aggregate S/P_e=20",
                                      "aggregate S/P_e=60", "aggregate S/P_e=180", "fit S",
                                      "report t"});
  j = base;
  j["state_points"]["P_e"] = {20, 60, 180, 500};  // a new state point adds its own tasks only
  CHECK(changed(base, j).size() == 5 + 2);
  j = base;
  j["protocol"]["replicas"] = 2;  // a second replica: its chunks, and the aggregates
  CHECK(changed(base, j).size() == 6 + 3 + 2);
  j = base;
  j["cells"].push_back(
      {{"name", "T"}, {"N", 200}, {"L", 15}});  // adding a cell keeps the seeds of S
  CHECK(changed(base, j).size() == 17);
  j = base;
  j["state_points"]["P_e"] = {20, 20.000001, 180};  // labels exact enough to differ
  CHECK(changed(base, j).count("prepare S/P_e=20.000001") == 1);
  j = base;
  j["cells"][0]["walls"] = "bulk";  // the default, spelt out: nothing
  CHECK(changed(base, j).empty());
  j["cells"][0]["walls"] = "deposit";  // another wall: everything
  CHECK(changed(base, j).size() == g.tasks.size());
  j["cells"][0]["walls"] = "rough";
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/cells/0/walls") &&
                                     Catch::Contains("'rough' is not allowed") &&
                                     Catch::Contains("deposit|bulk"));
}

TEST_CASE("a cell may have state points of its own", "[workflow][manifest]") {
  // Two heights at their own phi_G ranges (the paper's H1 and H2): cell S by target phi_G,
  // cell T by the study's P_e. T's tasks are those of the study without S's own points.
  json j = smoke();
  j["cells"] =
      json::array({{{"name", "S"}, {"N", 150}, {"L", 15}}, {{"name", "T"}, {"N", 200}, {"L", 15}}});
  const auto before = ids(j);
  j["cells"][0]["state_points"] = {{"phi_G", {0.7, 0.72}},
                                   {"P_e", {20, 60}},
                                   {"steady_only", {{"phi_G", {0.74}}, {"P_e", {180}}}}};
  const TaskGraph g = build_graph(study_of(j));
  std::set<std::string> prepared;
  for (const Task& t : g.tasks)
    if (t.kind == "prepare") prepared.insert(t.label);
  CHECK(prepared == std::set<std::string>{"S/phi_G=0.7", "S/phi_G=0.72", "S/phi_G=0.74", "T/P_e=20",
                                          "T/P_e=60", "T/P_e=180"});
  const auto after = ids(j);
  for (const auto& [name, id] : after)
    if (name.find(" T/") != std::string::npos) {
      INFO(name);
      CHECK(before.at(name) == id);
    }
  // The steady-only point of S enters its steady laws only: no reversal chunk of its own.
  for (const Task& t : g.tasks) CHECK(t.label.rfind("S/phi_G=0.74/", 0) != 0);
  CHECK(task_count(study_of(j)) >= g.tasks.size());
  // Without /state_points every cell needs its own.
  j.erase("state_points");
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/state_points: required key missing: cell 1 "
                                                 "has no /cells/1/state_points"));
  j["cells"][1]["state_points"] = {{"P_e", {30}}};
  CHECK(build_graph(study_of(j)).find("T/P_e=30") < build_graph(study_of(j)).tasks.size());
  // A cell's own points are validated like the study's, by their own pointer.
  j["cells"][0]["state_points"]["phi_G"] = {0.7, 0.95};
  CHECK_THROWS_WITH(study_of(j),
                    Catch::Contains("/cells/0/state_points/phi_G/1: 0.95 is out of range"));
  j["cells"][0]["state_points"]["phi_G"] = {0.7, 0.7};
  CHECK_THROWS_WITH(study_of(j),
                    Catch::Contains("/cells/0/state_points/phi_G/1: repeats a state point"));
  j["cells"][0]["state_points"] = {{"phi_G", {0.7, 0.72}}, {"P_e", {20}}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/cells/0/state_points/P_e: 1 values for 2 "
                                                 "targets"));
}

TEST_CASE("a cell may have a reversal protocol of its own", "[workflow][manifest]") {
  // The taller cell's tau_2 is longer, so its half period (and here its cycles) differ; the
  // other cell keeps every task identity, and the keys /protocol does not override are its.
  json j = smoke();
  j["cells"] =
      json::array({{{"name", "S"}, {"N", 150}, {"L", 15}}, {{"name", "T"}, {"N", 200}, {"L", 15}}});
  const auto before = ids(j);
  const Study base = study_of(j);
  j["cells"][1]["protocol"] = {{"half_period", 2 * base.protocol.half_period},
                               {"cycles", base.protocol.cycles + 1}};
  const Study s = study_of(j);
  CHECK(s.cells[0].half_period == base.protocol.half_period);
  CHECK(s.cells[1].half_period == 2 * base.protocol.half_period);
  CHECK(s.cells[1].cycles == base.protocol.cycles + 1);
  CHECK(s.cells[1].cycles_per_chunk == base.protocol.cycles_per_chunk);
  const auto after = ids(j);
  for (const auto& [name, id] : after)
    if (name.find(" S/") != std::string::npos || name == "fit S") {
      INFO(name);
      CHECK(before.at(name) == id);
    }
  const TaskGraph g = build_graph(s);
  std::size_t t_chunks = 0, s_chunks = 0;
  for (const Task& t : g.tasks) {
    if (t.kind == "reversal") {
      const bool tall = t.label.rfind("T/", 0) == 0;
      (tall ? t_chunks : s_chunks) += t.params["cycles"].get<std::size_t>();
      CHECK(t.params["half_period"].get<double>() == (tall ? 2 : 1) * base.protocol.half_period);
      // The sample times run to the cell's own half period.
      CHECK(t.params["times"].back().get<double>() == (tall ? 2 : 1) * base.protocol.half_period);
    }
    if (t.kind == "fit")  // the tau laws' rule (half period > 10 tau_2) takes the cell's
      CHECK(t.params["half_period"].get<double>() ==
            (t.label == "T" ? 2 : 1) * base.protocol.half_period);
  }
  const std::size_t points = s.cells[1].points.pressures.size();
  CHECK(t_chunks == points * (base.protocol.cycles + 1));
  CHECK(s_chunks == points * base.protocol.cycles);
  CHECK(task_count(s) >= g.tasks.size());
  // Validated by the cell's own pointer.
  j["cells"][1]["protocol"]["half_period"] = -1;
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/cells/1/protocol/half_period"));
  j["cells"][1]["protocol"]["half_period"] = 2;  // shorter than the sampling
  j["sampling"]["last"] = 3;
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/cells/1/protocol/half_period: 2 is shorter "
                                                 "than the sampling"));
  j["cells"][1]["protocol"] = {{"replicas", 2}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/cells/1/protocol/replicas"));
}

TEST_CASE("the wall model reaches the preparation task", "[workflow][walls]") {
  // The prepare task of a tiny cell, run for real in a fake file system: with bulk walls
  // its summary carries the bulk run, and the state differs from the deposit walls'.
  json j = smoke();
  j["cells"][0] = {{"name", "S"}, {"N", 60}, {"L", 10}};
  j["state_points"]["P_e"] = {50};
  j["protocol"]["prepare_strain"] = 20;
  std::map<std::string, json> summaries;
  std::map<std::string, std::string> states;
  for (const char* walls : {"deposit", "bulk"}) {
    j["cells"][0]["walls"] = walls;
    const TaskGraph g = build_graph(study_of(j));
    const std::size_t i = g.find("S/P_e=50");
    REQUIRE(g.tasks[i].kind == "prepare");
    granflow::test::FakeFileSystem fs;
    const Workspace w("/w", "/r");
    const std::string dir = w.partial_dir(g.tasks[i]);
    fs.make_dirs(dir);
    fs.write_atomic(dir + "/task.json", task_json(g, i, w).dump());
    run_task(dir, fs);
    const std::string done = w.done_dir(g.tasks[i]);
    summaries[walls] = json::parse(fs.read(done + "/summary.json"));
    states[walls] = fs.read(done + "/state.gfc");
  }
  CHECK_FALSE(summaries["deposit"].contains("bulk_walls"));
  REQUIRE(summaries["bulk"].contains("bulk_walls"));
  CHECK(summaries["bulk"]["bulk_walls"]["N"].get<int>() > 60);
  CHECK(summaries["bulk"]["cell"]["N"] == 60);
  CHECK(states["bulk"] != states["deposit"]);
}

namespace {

/// "Runs" a task by writing its outputs and record and renaming its directory, as
/// `granflow task` does; fails the labels in `failing`.
class FakeRunner : public ProcessRunner {
 public:
  explicit FakeRunner(granflow::test::FakeFileSystem& fs) : fs_(fs) {}
  std::set<std::string> failing;
  std::map<std::string, int> attempts;
  std::vector<std::string> order;
  int most_at_once = 0;

  int start(const std::vector<std::string>& argv, const std::string&) override {
    const std::string dir = argv.at(2);
    pending_.push_back({++handle_, dir});
    most_at_once = std::max(most_at_once, static_cast<int>(pending_.size()));
    return handle_;
  }
  std::pair<int, int> wait_any() override { return *poll(0); }
  std::optional<std::pair<int, int>> poll(int) override {
    if (pending_.empty()) return std::nullopt;
    const auto [h, dir] = pending_.front();
    pending_.erase(pending_.begin());
    const json task = json::parse(fs_.read(dir + "/task.json"));
    const std::string name =
        task["kind"].get<std::string>() + " " + task["label"].get<std::string>();
    order.push_back(name);
    if (failing.count(name)) {  // a failing task logs a line per attempt, as granflow task does
      const std::string log = dir + "/log.txt";
      const std::string before = fs_.exists(log) ? fs_.read(log) : "";
      fs_.write_atomic(log, before + "error in attempt " + std::to_string(++attempts[name]) + "\n");
      return std::make_pair(h, 3);
    }
    // out.txt, and the files its kind declares intermediate (what clean --intermediates
    // removes), each holding the task's id.
    json record = task;
    record["outputs"] = json::object();
    std::vector<std::string> names = task_kind(task["kind"].get<std::string>()).intermediates;
    names.push_back("out.txt");
    for (const std::string& name : names) {
      fs_.write_atomic(dir + "/" + name, task["id"].get<std::string>());
      record["outputs"][name] = {{"size", 64},
                                 {"mtime_ns", fs_.mtimes[dir + "/" + name]},
                                 {"sha256", fs_.hash(dir + "/" + name)}};
    }
    fs_.write_atomic(dir + "/record.json", record.dump());
    fs_.make_dirs(task["work"].get<std::string>() + "/tasks");
    fs_.rename(dir, task["work"].get<std::string>() + "/tasks/" + task["dir"].get<std::string>());
    return std::make_pair(h, 0);
  }

 private:
  granflow::test::FakeFileSystem& fs_;
  std::vector<std::pair<int, std::string>> pending_;
  int handle_ = 0;
};

/// The index in \a g of the task of \a kind labelled \a label; g.tasks.size() if none.
std::size_t task_index(const TaskGraph& g, const std::string& kind, const std::string& label) {
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (g.tasks[i].kind == kind && g.tasks[i].label == label) return i;
  return g.tasks.size();
}

/// The smoke study made to its end by the fake runner in work/t: where the tests of pruning
/// and of carrying a work directory start.
struct MadeSmoke {
  granflow::test::FakeFileSystem fs;
  FakeRunner runner{fs};
  const TaskGraph g = build_graph(study_of(smoke()));
  const Workspace w{"work/t"};
  MakeOptions o;
  std::ostringstream out;
  MadeSmoke() {
    o.granflow = "granflow";
    REQUIRE(make(g, w, fs, runner, o, out) == 0);
  }
};

}  // namespace

TEST_CASE("make runs what is out of date, in dependency order, and says why",
          "[workflow][runner]") {
  granflow::test::FakeFileSystem fs;
  FakeRunner runner(fs);
  const TaskGraph g = build_graph(study_of(smoke()));
  const Workspace w{"work/t"};
  MakeOptions o;
  o.jobs = 2;
  o.granflow = "granflow";
  std::ostringstream out;
  CHECK(make(g, w, fs, runner, o, out) == 0);
  CHECK(runner.order.size() == g.tasks.size());
  CHECK(runner.most_at_once <= 2);
  std::map<std::string, std::size_t> position;
  for (std::size_t k = 0; k < runner.order.size(); ++k) position[runner.order[k]] = k;
  auto name = [](const Task& t) { return t.kind + " " + t.label; };
  for (const Task& t : g.tasks)
    for (std::size_t in : t.inputs) CHECK(position[name(g.tasks[in])] < position[name(t)]);
  for (const TaskStatus& s : scan(g, w, fs)) CHECK(s.up_to_date());
  // A second make runs nothing.
  runner.order.clear();
  CHECK(make(g, w, fs, runner, o, out) == 0);
  CHECK(runner.order.empty());
  // A changed parameter: the reason names it.
  json j = smoke();
  j["protocol"]["half_period"] = 5.0;
  const TaskGraph g2 = build_graph(study_of(j));
  const auto status = scan(g2, w, fs);
  const std::size_t chunk = g2.find("S/P_e=20/r0/c0");
  CHECK(status[chunk].state == TaskState::kParamsChanged);
  CHECK_THAT(status[chunk].reason, Catch::Contains("half_period 4.0 -> 5.0"));
  CHECK(status[g2.find("S/P_e=20")].up_to_date());
  // A damaged output is detected and the task redone.
  const Task& prep = g.tasks[g.find("S/P_e=60")];
  fs.write_atomic(w.done_dir(prep) + "/out.txt", "damaged");
  CHECK(scan(g, w, fs)[g.find("S/P_e=60")].state == TaskState::kCorrupt);
  runner.order.clear();
  CHECK(make(g, w, fs, runner, o, out) == 0);
  CHECK(runner.order == std::vector<std::string>{"prepare S/P_e=60"});
}

TEST_CASE_METHOD(MadeSmoke,
                 "clean --intermediates: results stay, a pruned task reruns only when it is needed",
                 "[workflow][reliability]") {
  std::map<std::string, std::string> before;  // every output as it was written
  for (const Task& t : g.tasks) before[t.dir()] = fs.read(w.done_dir(t) + "/out.txt");
  // Only the outputs the kinds declare intermediate go (the preparations' configurations,
  // the reversal chunks' samples and configurations), of tasks all of whose readers are
  // done; every other output and every record stays.
  const PruneResult r = prune_intermediates(g, w, fs);
  std::size_t pruned = 0, files = 0;
  for (const Task& t : g.tasks) {
    const auto& intermediates = task_kind(t.kind).intermediates;
    pruned += !intermediates.empty();
    files += intermediates.size();
    INFO(t.kind << " " << t.label);
    for (const std::string& name : intermediates) CHECK(!fs.exists(w.done_dir(t) + "/" + name));
    CHECK(fs.exists(w.done_dir(t) + "/out.txt"));
    CHECK(fs.exists(w.done_dir(t) + "/record.json"));
    CHECK(fs.exists(w.done_dir(t) + "/" + kPrunedFile) == !intermediates.empty());
  }
  const std::size_t points = 3;
  CHECK(pruned == points * (1 + 2));  // a preparation and two reversal chunks per state point
  CHECK(files == points * (1 + 2 * 2));
  CHECK(r.tasks == pruned);
  CHECK(r.bytes == files * 64);  // the fake's outputs: a 64-character id each
  const auto status = scan(g, w, fs);
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {
    CHECK(status[i].up_to_date());
    CHECK((status[i].reason.find("pruned") != std::string::npos) ==
          !task_kind(g.tasks[i].kind).intermediates.empty());
  }
  runner.order.clear();
  CHECK(make(g, w, fs, runner, o, out) == 0);
  CHECK(runner.order.empty());
  CHECK(prune_intermediates(g, w, fs).tasks == 0);  // nothing left to prune
  // A damaged aggregate needs its state point's samples: its chain reruns from the
  // preparation (each link needs the one before), to the same outputs; nothing else runs.
  const std::size_t agg = task_index(g, "aggregate", "S/P_e=60");
  REQUIRE(agg < g.tasks.size());
  fs.write_atomic(w.done_dir(g.tasks[agg]) + "/out.txt", "damaged");
  const auto damaged = scan(g, w, fs);
  CHECK(damaged[agg].state == TaskState::kCorrupt);
  std::set<std::string> pruned_needed;
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (damaged[i].state == TaskState::kPruned) {
      pruned_needed.insert(g.tasks[i].kind + " " + g.tasks[i].label);
      CHECK_THAT(damaged[i].reason, Catch::Contains("needs them"));
    }
  // (The steady run keeps its configuration, so the chain starts there.)
  CHECK(pruned_needed ==
        std::set<std::string>{"reversal S/P_e=60/r0/c0", "reversal S/P_e=60/r0/c1"});
  runner.order.clear();
  CHECK(make(g, w, fs, runner, o, out) == 0);
  CHECK(runner.order == std::vector<std::string>{"reversal S/P_e=60/r0/c0",
                                                 "reversal S/P_e=60/r0/c1", "aggregate S/P_e=60"});
  // A damaged steady run needs its preparation's configuration, pruned: it runs first.
  const Task& st = g.tasks[g.find("S/P_e=180")];
  REQUIRE(st.kind == "prepare");
  const std::size_t steady180 = task_index(g, "steady", "S/P_e=180");
  REQUIRE(steady180 < g.tasks.size());
  fs.write_atomic(w.done_dir(g.tasks[steady180]) + "/out.txt", "damaged");
  CHECK(scan(g, w, fs)[g.find("S/P_e=180")].state == TaskState::kPruned);
  runner.order.clear();
  CHECK(make(g, w, fs, runner, o, out) == 0);
  CHECK(runner.order == std::vector<std::string>{"prepare S/P_e=180", "steady S/P_e=180"});
  for (const Task& t : g.tasks) {
    const std::string dir = w.done_dir(t);
    if (fs.exists(dir + "/out.txt")) CHECK(fs.read(dir + "/out.txt") == before[t.dir()]);
  }
  for (const TaskStatus& s : scan(g, w, fs)) CHECK(s.up_to_date());
  // A prune stopped between its list and the removal: the listed output still there is
  // checked as before (up to date while intact, damage when changed).
  const Task& prep = g.tasks[g.find("S/P_e=20")];
  REQUIRE(prep.kind == "prepare");
  fs.write_atomic(w.done_dir(prep) + "/state.gfc", before[prep.dir()]);
  fs.mtimes[w.done_dir(prep) + "/state.gfc"] = 0;  // a restored file: checked by its hash
  CHECK(scan(g, w, fs)[g.find("S/P_e=20")].up_to_date());
  fs.write_atomic(w.done_dir(prep) + "/state.gfc", "changed");
  CHECK(scan(g, w, fs)[g.find("S/P_e=20")].state == TaskState::kCorrupt);
  // A malformed list is damage: the task is redone, never trusted.
  for (const char* list : {"{", "[]", "{\"outputs\": 3}", "{\"outputs\": [1]}"}) {
    INFO(list);
    fs.write_atomic(w.done_dir(prep) + "/" + kPrunedFile, list);
    CHECK(scan(g, w, fs)[g.find("S/P_e=20")].state == TaskState::kCorrupt);
  }
}

TEST_CASE_METHOD(MadeSmoke,
                 "a work directory carried without its intermediates goes on where it stopped",
                 "[workflow][reliability]") {
  // A study carried to another machine (docs/cli.md, "Carrying a study"): its records and
  // results come along, the intermediates of chunks not yet folded (their samples and
  // configurations: too large) do not, and no prune listed them. Such a task is handled
  // as a pruned one: up to date while its readers are, run again (to the same outputs) when
  // one of them runs; a missing output that is not an intermediate is still damage.
  const std::size_t prep = task_index(g, "prepare", "S/P_e=60"),
                    c0 = task_index(g, "reversal", "S/P_e=60/r0/c0"),
                    c1 = task_index(g, "reversal", "S/P_e=60/r0/c1"),
                    agg = task_index(g, "aggregate", "S/P_e=60");
  for (const std::size_t i : {prep, c0, c1, agg}) REQUIRE(i < g.tasks.size());
  std::map<std::string, std::string> before;
  for (const Task& t : g.tasks) before[t.dir()] = fs.read(w.done_dir(t) + "/out.txt");
  // The state point stopped after its first chunk: c1 and the aggregate had not run, and
  // c0's intermediates stayed behind, as did the preparation's (its reader, the steady
  // run, is done).
  fs.remove_all(w.done_dir(g.tasks[c1]));
  fs.remove_all(w.done_dir(g.tasks[agg]));
  for (const std::size_t i : {prep, c0})
    for (const std::string& name : task_kind(g.tasks[i].kind).intermediates)
      fs.remove_all(w.done_dir(g.tasks[i]) + "/" + name);
  const auto status = scan(g, w, fs);
  CHECK(status[prep].up_to_date());
  CHECK_THAT(status[prep].reason, Catch::Contains("left behind"));
  CHECK(status[c0].state == TaskState::kPruned);
  CHECK_THAT(status[c0].reason, Catch::Contains("needs them"));
  CHECK(status[c1].state == TaskState::kNew);
  CHECK(!fs.exists(w.done_dir(g.tasks[prep]) + "/" + kPrunedFile));  // scan writes nothing
  // make redoes the chunk whose configuration c1 needs, then goes on; the preparation's
  // reader is done, so it stays as it is.
  runner.order.clear();
  CHECK(make(g, w, fs, runner, o, out) == 0);
  CHECK(runner.order == std::vector<std::string>{"reversal S/P_e=60/r0/c0",
                                                 "reversal S/P_e=60/r0/c1", "aggregate S/P_e=60"});
  for (const Task& t : g.tasks) CHECK(fs.read(w.done_dir(t) + "/out.txt") == before[t.dir()]);
  for (const TaskStatus& s : scan(g, w, fs)) CHECK(s.up_to_date());
  // A result that is not an intermediate, gone, is damage: the task is redone at once.
  fs.remove_all(w.done_dir(g.tasks[c0]) + "/out.txt");
  CHECK(scan(g, w, fs)[c0].state == TaskState::kCorrupt);
  CHECK_THAT(scan(g, w, fs)[c0].reason, Catch::Contains("output out.txt is missing"));
}

TEST_CASE("a failing task stops make, or with --keep-going only its dependents",
          "[workflow][runner]") {
  const TaskGraph g = build_graph(study_of(smoke()));
  const Workspace w{"work/t"};
  MakeOptions o;
  o.granflow = "granflow";
  std::ostringstream out;
  {
    granflow::test::FakeFileSystem fs;
    FakeRunner runner(fs);
    // The densest state point's chain is the longest (the smallest time step): it starts first.
    runner.failing = {"prepare S/P_e=180"};
    CHECK(make(g, w, fs, runner, o, out) == 1);
    CHECK(runner.order ==
          std::vector<std::string>{"prepare S/P_e=180"});  // stopped at the first failure
  }
  {
    granflow::test::FakeFileSystem fs;
    FakeRunner runner(fs);
    runner.failing = {"prepare S/P_e=180"};
    o.keep_going = true;
    CHECK(make(g, w, fs, runner, o, out) == 1);
    CHECK(runner.order.size() == 1 + 2 * 5);  // the other two state points ran through
    for (const std::string& label : runner.order)
      CHECK((label == "prepare S/P_e=180" || label.find("S/P_e=180") == std::string::npos));
  }
  {  // The failure is the last task to run: everything downstream of it, the analyses that
     // come first in make's list included, is skipped, nothing is left "not started".
    for (const Order order : {Order::kCriticalPath, Order::kDepthFirst}) {
      granflow::test::FakeFileSystem fs;
      FakeRunner runner(fs);
      runner.failing = {"prepare S/P_e=180"};
      MakeOptions k = o;
      k.order = order;
      k.targets = {"S/P_e=180"};
      std::ostringstream summary;
      CHECK(make(g, w, fs, runner, k, summary) == 1);
      INFO(to_string(order) << ": " << summary.str());
      CHECK(runner.order == std::vector<std::string>{"prepare S/P_e=180"});
      CHECK_THAT(summary.str(), Catch::Contains(", 4 skipped (their inputs failed)"));
      CHECK_THAT(summary.str(), !Catch::Contains("not started"));
    }
  }
  {  // A failed task is reported as failed (not "interrupted"), and a retry's failure shows
     // the lines of its own attempt, not the earlier attempt's again.
    granflow::test::FakeFileSystem fs;
    FakeRunner runner(fs);
    runner.failing = {"prepare S/P_e=180"};
    const std::size_t prep = g.find("S/P_e=180");
    std::ostringstream first;
    CHECK(make(g, w, fs, runner, o, first) == 1);
    CHECK_THAT(first.str(), Catch::Contains("| error in attempt 1"));
    const TaskStatus st = scan(g, w, fs)[prep];
    CHECK(st.state == TaskState::kIncomplete);
    CHECK_THAT(st.reason, Catch::StartsWith("failed (exit 3 at "));
    CHECK_THAT(st.reason, Catch::Contains("runs again from its start"));
    std::ostringstream second;
    CHECK(make(g, w, fs, runner, o, second) == 1);
    CHECK_THAT(second.str(), Catch::Contains("| error in attempt 2"));
    CHECK_THAT(second.str(), !Catch::Contains("attempt 1"));
    // Once it succeeds, nothing says failed any more.
    runner.failing.clear();
    std::ostringstream third;
    CHECK(make(g, w, fs, runner, o, third) == 0);
    CHECK(scan(g, w, fs)[prep].up_to_date());
  }
  CHECK_THROWS_WITH(select_tasks(g, {"H9"}), Catch::Contains("target 'H9' matches no task"));
  CHECK(select_tasks(g, {"S/P_e=60/r0/c1"}).size() == 4);  // the chunk and its inputs
}

TEST_CASE("variants and sweeps: each a study of its own, sharing what they share",
          "[workflow][manifest][graph]") {
  const json base = smoke();
  const std::size_t per_variant = 3 * (1 + 1 + 2 + 1) + 1;  // state point chains and the fit
  json j = base;
  j["variants"] = {{{"name", "soft"}, {"set", {{"/material/stiffness_number", 1e3}}}},
                   {{"name", "late"}, {"set", {{"/analysis/tail_delay", 5}}}},
                   {{"name", "taller"}, {"set", {{"/cells/*/N", 200}}}}};
  const Study s = study_of(j);
  REQUIRE(s.variants.size() == 3);
  CHECK(s.variants[0].material.stiffness == 0.0);
  CHECK(s.variants[0].stiffness_number == 1e3);
  CHECK(s.variants[2].cells[0].flowing == 200);
  const TaskGraph g = build_graph(s);
  // "late" changes only the analysis: it adds its fit task and shares every simulation.
  CHECK(g.tasks.size() == 3 * per_variant + 1 + 1);
  std::set<std::string> fits;
  for (const Task& t : g.tasks)
    if (t.kind == "fit") fits.insert(t.params["cell"].get<std::string>());
  CHECK(fits == std::set<std::string>{"default.S", "soft.S", "late.S", "taller.S"});
  CHECK(g.find("soft/S/P_e=60") < g.tasks.size());
  CHECK(g.find("default/S/P_e=60") < g.tasks.size());
  // The default variant's simulations are those of the plain study (labels aside).
  const TaskGraph plain = build_graph(study_of(base));
  CHECK(g.tasks[g.find("default/S/P_e=60")].id == plain.tasks[plain.find("S/P_e=60")].id);
  // A sweep: the full grid, named after its values.
  j = base;
  j["sweep"] = {{"/material/friction", {0.2, 0.6}}, {"/seed", {1, 2}}};
  const Study grid = study_of(j);
  std::set<std::string> names;
  for (const Study& v : grid.variants) names.insert(v.variant);
  CHECK(names == std::set<std::string>{"friction-0.2_seed-1", "friction-0.2_seed-2",
                                       "friction-0.6_seed-1", "friction-0.6_seed-2"});
  // Errors name the variant and the key, and what is allowed.
  j = base;
  j["variants"] = {{{"name", "bad"}, {"set", {{"/material/restitution", 2}}}}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("variant 'bad'") &&
                                     Catch::Contains("/material/restitution") &&
                                     Catch::Contains("out of range"));
  j["variants"] = {{{"name", "bad"}, {"set", {{"/study", "other"}}}}};
  CHECK_THROWS_WITH(study_of(j),
                    Catch::Contains("/variants/0/set") && Catch::Contains("cannot vary"));
  j["variants"] = {{{"name", "default"}, {"set", json::object()}}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("names two variants"));
  j["variants"] = {{{"name", "kn"}, {"set", {{"/material/kn", 1e6}}}}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("excludes /material/stiffness_number"));
  j["variants"] = {
      {{"name", "kn"}, {"set", {{"/material/kn", 1e6}, {"/material/stiffness_number", nullptr}}}}};
  CHECK(study_of(j).variants[0].material.stiffness == 1e6);
  j = base;
  j["sweep"] = {{"/material/friction", json::array()}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/sweep/") && Catch::Contains("non-empty"));
}

TEST_CASE("variants that point nowhere are refused, not crashed on", "[workflow][manifest]") {
  json j = smoke();
  for (const char* p : {"/seed/x", "/material/friction/0", "/cells/~2", "/material/"}) {
    INFO(p);
    j["variants"] = {{{"name", "v"}, {"set", {{p, 1}}}}};
    CHECK_THROWS_AS(study_of(j), granflow::InputError);
  }
  j.erase("variants");
  j["sweep"] = {{"/seed", json::array()}};
  for (int k = 0; k < 10; ++k) j["sweep"]["/seed"].push_back(k);
  j["sweep"]["/material/friction"] = {0.1, 0.2, 0.3};
  j["sweep"]["/material/restitution"] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("at most 256"));
}

TEST_CASE("a report ladder names variants of the study, each once", "[workflow][manifest]") {
  json j = smoke();
  j["variants"] = {{{"name", "stiff"}, {"set", {{"/material/stiffness_number", 1e5}}}}};
  j["report"] = {{"ladder", {"default", "stiff"}}};
  CHECK(study_of(j).report["ladder"] == json({"default", "stiff"}));
  j["report"]["ladder"] = {"default", "stif"};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/report/ladder/1: 'stif' is not a variant of "
                                                 "the study; allowed: default, stiff"));
  j["report"]["ladder"] = {"stiff", "stiff"};
  CHECK_THROWS_WITH(study_of(j),
                    Catch::Contains("/report/ladder/1: 'stiff' is on the ladder twice"));
  j["report"]["ladder"] = {"default"};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/report/ladder"));
}

TEST_CASE("state points placed by target phi_G", "[workflow][manifest][graph]") {
  json j = smoke();
  // P_e state points keep their preparation parameters (and identities): no target.
  for (const Task& t : build_graph(study_of(j)).tasks)
    if (t.kind == "prepare") CHECK_FALSE(t.params.contains("target_phi_G"));
  j["state_points"] = {{"phi_G", {0.74, 0.76}}};
  j["material"]["reference_pressure"] = 100;
  Study s = study_of(j);
  CHECK(s.points.target_phis == std::vector<double>{0.74, 0.76});
  CHECK(s.points.pressures == std::vector<double>{1000, 1000});  // /protocol/prepare_pressure
  TaskGraph g = build_graph(s);
  const std::size_t i = g.find("S/phi_G=0.76");
  REQUIRE(i < g.tasks.size());
  CHECK(g.tasks[i].kind == "prepare");
  CHECK(g.tasks[i].params["target_phi_G"] == 0.76);
  CHECK(g.tasks[i].params["phi_G_tolerance"] == 2e-4);
  CHECK(g.tasks[i].params["P_e"] == 1000);
  // One preparation pressure per target, or none; targets may not repeat.
  j["state_points"]["P_e"] = {50, 200};
  CHECK(study_of(j).points.pressures == std::vector<double>{50, 200});
  j["state_points"]["P_e"] = {50};
  CHECK_THROWS_WITH(study_of(j),
                    Catch::Contains("/state_points/P_e") && Catch::Contains("one per target"));
  j["state_points"] = {{"phi_G", {0.74, 0.74}}};
  CHECK_THROWS_WITH(study_of(j),
                    Catch::Contains("/state_points/phi_G/1") && Catch::Contains("repeats"));
  j["state_points"] = json::object();
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("give P_e or phi_G"));
  j["state_points"] = {{"phi_G", {0.95}}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/state_points/phi_G/0"));
}

TEST_CASE("steady-only state points: prepare, steady and aggregate, into the fit",
          "[workflow][graph]") {
  json j = smoke();
  const TaskGraph before = build_graph(study_of(j));
  j["state_points"]["steady_only"] = {{"phi_G", {0.79, 0.8}}, {"P_e", {900, 2000}}};
  const Study s = study_of(j);
  CHECK(s.points.steady_target_phis == std::vector<double>{0.79, 0.8});
  CHECK(s.points.steady_pressures == std::vector<double>{900, 2000});
  const TaskGraph g = build_graph(s);
  CHECK(g.tasks.size() == before.tasks.size() + std::size_t{2} * 3);  // no reversal chunks
  auto task = [&](const std::string& kind, const std::string& label) -> const Task& {
    for (const Task& t : g.tasks)
      if (t.kind == kind && t.label == label) return t;
    FAIL("no task " << kind << " " << label);
    return g.tasks.front();
  };
  CHECK(task("aggregate", "S/phi_G=0.8").inputs.size() == 1);  // the steady task only
  CHECK(task("prepare", "S/phi_G=0.8").params["target_phi_G"] == 0.8);
  CHECK(task("prepare", "S/phi_G=0.8").params["P_e"] == 2000);
  CHECK(task("fit", "S").inputs.size() == 3 + 2);
  // The reversal state points keep their identities.
  CHECK(changed(smoke(), j) == std::set<std::string>{"prepare S/phi_G=0.79", "steady S/phi_G=0.79",
                                                     "aggregate S/phi_G=0.79",
                                                     "prepare S/phi_G=0.8", "steady S/phi_G=0.8",
                                                     "aggregate S/phi_G=0.8", "fit S", "report t"});
  CHECK(task_count(s) == g.tasks.size());
  CHECK(task("steady", "S/phi_G=0.8").params["strain"] == 100);  // /protocol/steady_only_strain
  CHECK(task("steady", "S/P_e=60").params["strain"] == 4);       // /protocol/steady_strain
  json longer = j;
  longer["protocol"]["steady_only_strain"] = 150;
  CHECK(changed(j, longer) == std::set<std::string>{"steady S/phi_G=0.79", "aggregate S/phi_G=0.79",
                                                    "steady S/phi_G=0.8", "aggregate S/phi_G=0.8",
                                                    "fit S", "report t"});
  // The same rules as the state points; a label may not repeat across the two sets.
  j["state_points"]["steady_only"] = {{"phi_G", {0.79, 0.8}}, {"P_e", {900}}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/state_points/steady_only/P_e") &&
                                     Catch::Contains("one per target"));
  j["state_points"]["steady_only"] = {{"P_e", {60}}};
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/state_points/steady_only/P_e/0") &&
                                     Catch::Contains("repeats a state point"));
  j["state_points"]["steady_only"] = json::object();
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/state_points/steady_only/P_e") &&
                                     Catch::Contains("give P_e or phi_G"));
  // A study of steady-only state points alone: no reversal chunks at all.
  j["state_points"] = {{"steady_only", {{"P_e", {900}}}}};
  const TaskGraph alone = build_graph(study_of(j));
  CHECK(alone.tasks.size() == 3 + 2);
  for (const Task& t : alone.tasks) CHECK(t.kind != "reversal");
}

TEST_CASE("documents nested deeper than any manifest are refused before anything recurses",
          "[workflow][manifest]") {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string manifest = R"({"schema": 1, "study": "s", "title": )" + deep + "}";
  CHECK_THROWS_WITH(parse_manifest(manifest, "deep.json"),
                    Catch::Contains("deep.json") && Catch::Contains("levels deep"));
  CHECK_THROWS_WITH(parse_profile(R"({"granflow": )" + deep + "}", "profile.json"),
                    Catch::Contains("levels deep"));
  CHECK(json_depth(json::parse(R"({"a": [1, {"b": 2}]})")) == 3);
}

TEST_CASE("a key given twice in one object is refused, not silently the last",
          "[workflow][manifest]") {
  std::string m = kSmoke;
  m.replace(m.find(R"("seed")") == std::string::npos ? m.find(R"("title")") : 0, 0,
            R"("study": "u", )");
  CHECK_THROWS_WITH(parse_manifest(m, "twice.json"),
                    Catch::Contains("twice.json") && Catch::Contains("\"study\" appears twice"));
  CHECK_THROWS_WITH(parse_profile(R"({"mem": "1G", "mem": "2G"})", "p.json"),
                    Catch::Contains("\"mem\" appears twice"));
  // The same key in different objects is fine.
  CHECK_NOTHROW(
      parse_user_json(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})", "ok"));
}

TEST_CASE("a study with more tasks than the limit is refused naming the cause",
          "[workflow][manifest]") {
  json j = smoke();
  j["protocol"]["cycles"] = 1000000;
  j["protocol"]["cycles_per_chunk"] = 1;
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("/protocol") && Catch::Contains("tasks") &&
                                     Catch::Contains("at most 100000"));
  j = smoke();
  j["protocol"]["cycles"] = 1000;
  j["protocol"]["cycles_per_chunk"] = 1;
  j["sweep"] = {{"/seed", json::array()}};
  for (int k = 0; k < 200; ++k) j["sweep"]["/seed"].push_back(k);
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("at most 100000"));
  CHECK(task_count(study_of(smoke())) == build_graph(study_of(smoke())).tasks.size());
}

TEST_CASE("a sweep's grid is bounded before it is made", "[workflow][manifest]") {
  json j = smoke();
  j["sweep"] = json::object();
  for (int axis = 0; axis < 12; ++axis) {
    json values = json::array();
    for (int k = 0; k < 10; ++k) values.push_back(k + 1);
    j["sweep"]["/seed" + std::string(axis, ' ')] = values;  // distinct keys
  }
  CHECK_THROWS_WITH(study_of(j), Catch::Contains("at most 256"));
}

namespace {

/// A file system that "dies" (throws) right after the n-th write of a file with this name.
class DyingFileSystem : public granflow::test::FakeFileSystem {
 public:
  std::string name;
  int after = 1;
  void write_atomic(const std::string& p, const std::string& c) override {
    FakeFileSystem::write_atomic(p, c);
    if (!name.empty() && p.size() >= name.size() &&
        p.compare(p.size() - name.size(), name.size(), name) == 0 && --after == 0)
      throw std::runtime_error("killed");
  }
};

/// Runs task \a i of \a g (its inputs finished in \a fs) through its partial directory.
void run_in(const TaskGraph& g, std::size_t i, granflow::test::FakeFileSystem& fs) {
  const Workspace w("/w", "/r");
  const std::string dir = w.partial_dir(g.tasks[i]);
  fs.make_dirs(dir);
  fs.write_atomic(dir + "/task.json", task_json(g, i, w).dump());
  run_task(dir, fs);
}

}  // namespace

TEST_CASE("a damaged checkpoint is detected and the chunk redone to the same result",
          "[workflow][reliability]") {
  json j = smoke();
  j["cells"][0] = {{"name", "S"}, {"N", 60}, {"L", 10}};
  j["state_points"]["P_e"] = {50};
  j["protocol"] = {{"prepare_strain", 20},
                   {"steady_strain", 2},
                   {"half_period", 1},
                   {"cycles", 3},
                   {"cycles_per_chunk", 3}};
  j["sampling"] = {{"first", 0.05}, {"count", 4}, {"bins", 4}};
  const TaskGraph g = build_graph(study_of(j));
  std::size_t chunk = g.tasks.size();
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (g.tasks[i].kind == "reversal") chunk = i;
  REQUIRE(chunk < g.tasks.size());
  DyingFileSystem base;
  for (std::size_t i = 0; i < chunk; ++i) run_in(g, i, base);
  const Workspace w("/w", "/r");
  const std::string done = w.done_dir(g.tasks[chunk]) + "/samples.csv";
  const std::string partial = w.partial_dir(g.tasks[chunk]);
  DyingFileSystem whole = base;
  run_in(g, chunk, whole);
  const std::string reference = whole.read(done);
  // Killed right after the second checkpoint, then each file of the checkpoint damaged.
  for (const char* damage : {"none", "samples", "state", "pointer", "missing"}) {
    DyingFileSystem fs = base;
    fs.name = "checkpoint.json";
    fs.after = 2;
    CHECK_THROWS_WITH(run_in(g, chunk, fs), "killed");
    fs.name.clear();
    const json cp = json::parse(fs.read(partial + "/checkpoint.json"));
    REQUIRE(cp["cycles_done"] == 2);
    const std::string samples = partial + "/" + cp["samples"].get<std::string>();
    const std::string state = partial + "/" + cp["state"].get<std::string>();
    const std::string d = damage;
    if (d == "samples") {  // a line-aligned truncation: one half period's row gone
      std::string s = fs.read(samples);
      s.erase(s.rfind('\n', s.size() - 2) + 1);
      fs.files[samples] = s;
    } else if (d == "state") {
      fs.files[state].replace(fs.files[state].size() / 2, 3, "x!x");
    } else if (d == "pointer") {
      fs.files[partial + "/checkpoint.json"] = "{\"cycles_done\": ";
    } else if (d == "missing") {
      fs.remove_all(state);
    }
    const std::string reuse = fs.read(partial + "/task.json");
    fs.remove_all(partial + "/task.json");  // run_in writes it again
    fs.write_atomic(partial + "/task.json", reuse);
    run_in(g, chunk, fs);
    INFO("damage: " << damage);
    CHECK(fs.read(done) == reference);
    for (const std::string& name : fs.list(w.done_dir(g.tasks[chunk])))
      CHECK((name.rfind("checkpoint", 0) != 0 && name.rfind("samples-", 0) != 0));
  }
}

namespace {

/// Sets an environment variable for one scope, restoring what it was.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* v = std::getenv(name)) old_ = v;
    if (value != nullptr)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace

TEST_CASE("a steady task killed after a checkpoint resumes to the same result",
          "[workflow][reliability]") {
  json j = smoke();
  j["cells"][0] = {{"name", "S"}, {"N", 60}, {"L", 10}};
  j["state_points"]["P_e"] = {50};
  j["protocol"] = {{"prepare_strain", 20},
                   {"steady_strain", 4},
                   {"half_period", 1},
                   {"cycles", 1},
                   {"cycles_per_chunk", 1}};
  j["sampling"] = {{"first", 0.05}, {"count", 4}, {"bins", 4}};
  const TaskGraph g = build_graph(study_of(j));
  std::size_t steady = g.tasks.size();
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (g.tasks[i].kind == "steady") steady = i;
  REQUIRE(steady < g.tasks.size());
  DyingFileSystem base;
  for (std::size_t i = 0; i < steady; ++i) run_in(g, i, base);
  const Workspace w("/w", "/r");
  const std::string out = w.done_dir(g.tasks[steady]);
  const std::string partial = w.partial_dir(g.tasks[steady]);
  // The reference: uninterrupted, with the default interval (no checkpoint in so short a run).
  DyingFileSystem whole = base;
  whole.name = "checkpoint.json";
  run_in(g, steady, whole);
  const std::string shear = whole.read(out + "/shear.json");
  const std::string state = whole.read(out + "/state.gfc");

  const ScopedEnv every_chance(kCheckpointSecondsVariable, "0");
  const json other_build = {{"git_revision", "older"}};
  for (const char* damage : {"none", "series", "state", "pointer", "missing", "other build"}) {
    INFO("damage: " << damage);
    DyingFileSystem fs = base;
    fs.name = "checkpoint.json";
    fs.after = 3;
    CHECK_THROWS_WITH(run_in(g, steady, fs), "killed");
    fs.name.clear();
    const json cp = json::parse(fs.read(partial + "/checkpoint.json"));
    REQUIRE(cp["steps_done"].get<std::uint64_t>() > 0);
    const std::string series = partial + "/" + cp["series"].get<std::string>();
    const std::string saved = partial + "/" + cp["state"].get<std::string>();
    // The pointer, its two files and the two of the checkpoint before (the kill fell between
    // the pointer and their removal); the first checkpoint's files are gone.
    std::size_t files = 0;
    for (const std::string& name : fs.list(partial)) files += name.rfind("checkpoint", 0) == 0;
    CHECK(files == 5);
    const std::string d = damage;
    if (d == "series")
      fs.files[series].erase(fs.files[series].size() / 2);
    else if (d == "state")
      fs.files[saved].replace(fs.files[saved].size() / 2, 3, "x!x");
    else if (d == "pointer")
      fs.files[partial + "/checkpoint.json"] = "{\"steps_done\": ";
    else if (d == "missing")
      fs.remove_all(series);
    else if (d == "other build") {  // not damage: a checkpoint another build wrote
      json other = cp;
      other["builds"] = {other_build};
      fs.files[partial + "/checkpoint.json"] = other.dump();
    }
    const std::string reuse = fs.read(partial + "/task.json");
    fs.remove_all(partial + "/task.json");  // run_in writes it again
    fs.write_atomic(partial + "/task.json", reuse);
    run_in(g, steady, fs);
    CHECK(fs.read(out + "/shear.json") == shear);
    CHECK(fs.read(out + "/state.gfc") == state);
    // The record prices the whole work: the CPU time up to the checkpoint it resumed from,
    // and its own.
    const json record = json::parse(fs.read(out + "/record.json"));
    REQUIRE(record.contains("cpu_seconds"));
    if (d == "none") CHECK(record["cpu_seconds"].get<double>() >= cp["cpu_seconds"].get<double>());
    // Every checkpoint names the builds that made it; the record those its work rests on.
    CHECK(cp["builds"] == json::array({build_info()}));
    // (the resumed run's own checkpoints carry the other build forward)
    CHECK(record["builds"] == (d == "other build" ? json::array({other_build, build_info()})
                                                  : json::array({build_info()})));
    CHECK(record["cpu_seconds"].get<double>() > 0.0);
    for (const std::string& name : fs.list(out)) CHECK(name.rfind("checkpoint", 0) != 0);
  }
}

TEST_CASE("a prepare task killed after a checkpoint resumes to the same result",
          "[workflow][reliability]") {
  // A preparation to a target phi_G: the compression, then the gap phase. (Bulk walls go
  // through the same task code, their bulk run a stage of the checkpoint: the engine's
  // tests resume them at every stage.)
  // Deposited walls: a bulk packing is refused while it still compresses, as it does in a
  // preparation of 3 strain.
  json j = smoke();
  j["cells"][0] = {{"name", "S"}, {"N", 60}, {"L", 10}, {"walls", "deposit"}};
  j["state_points"] = {{"phi_G", {0.6}}, {"P_e", {40}}};
  j["protocol"] = {
      {"prepare_strain", 3},   {"steady_strain", 2}, {"half_period", 1},       {"cycles", 1},
      {"cycles_per_chunk", 1}, {"gap_speed", 0.2},   {"phi_G_tolerance", 1e-3}};
  j["sampling"] = {{"first", 0.05}, {"count", 4}, {"bins", 4}};
  const TaskGraph g = build_graph(study_of(j));
  std::size_t prep = g.tasks.size();
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (g.tasks[i].kind == "prepare") prep = i;
  REQUIRE(prep < g.tasks.size());
  const Workspace w("/w", "/r");
  const std::string out = w.done_dir(g.tasks[prep]);
  const std::string partial = w.partial_dir(g.tasks[prep]);
  // The reference: uninterrupted, with the default interval (no checkpoint in so short a run).
  DyingFileSystem whole;
  whole.name = "checkpoint.json";
  run_in(g, prep, whole);
  const std::string state = whole.read(out + "/state.gfc");
  const std::string summary = whole.read(out + "/summary.json");
  const ScopedEnv every_chance(kCheckpointSecondsVariable, "0");
  // Killed early (in the compression) and late (in the gap phase), there also with its
  // checkpoint damaged.
  for (const int after : {3, 830}) {
    for (const char* damage : {"none", "progress", "state"}) {
      if (after == 3 && std::string(damage) != "none") continue;
      INFO("killed after checkpoint " << after << ", damage: " << damage);
      DyingFileSystem fs;
      fs.name = "checkpoint.json";
      fs.after = after;
      CHECK_THROWS_WITH(run_in(g, prep, fs), "killed");
      fs.name.clear();
      const json cp = json::parse(fs.read(partial + "/checkpoint.json"));
      CHECK(cp["stage"].get<int>() == 1);
      const std::string d = damage;
      const std::string progress = partial + "/" + cp["progress"].get<std::string>();
      const std::string saved = partial + "/" + cp["state"].get<std::string>();
      if (after == 830) CHECK_THAT(fs.read(progress), Catch::Contains("\"gap\":true"));
      if (d == "progress")
        fs.files[progress].erase(fs.files[progress].size() / 2);
      else if (d == "state")
        fs.files[saved].replace(fs.files[saved].size() / 2, 3, "x!x");
      fs.remove_all(partial + "/task.json");  // run_in writes it again
      run_in(g, prep, fs);
      CHECK(fs.read(out + "/state.gfc") == state);
      CHECK(fs.read(out + "/summary.json") == summary);
      for (const std::string& name : fs.list(out)) CHECK(name.rfind("checkpoint", 0) != 0);
    }
  }
}

TEST_CASE("GRANFLOW_CHECKPOINT_SECONDS: a number of seconds or refused naming it",
          "[workflow][reliability]") {
  {
    const ScopedEnv unset(kCheckpointSecondsVariable, nullptr);
    CHECK(steady_checkpoint_seconds() == 600.0);
  }
  {
    const ScopedEnv set(kCheckpointSecondsVariable, "90.5");
    CHECK(steady_checkpoint_seconds() == 90.5);
  }
  for (const char* bad : {"", "ten", "-1", "60s", "nan", "1e10"}) {
    const ScopedEnv set(kCheckpointSecondsVariable, bad);
    CHECK_THROWS_WITH(steady_checkpoint_seconds(),
                      Catch::Contains("GRANFLOW_CHECKPOINT_SECONDS='" + std::string(bad) + "'") &&
                          Catch::Contains("0 <= seconds <= 1e9"));
  }
}

TEST_CASE("malformed records mean redo, never a crash", "[workflow][reliability]") {
  const TaskGraph g = build_graph(study_of(smoke()));
  const Workspace w("/w", "/r");
  const Task& t = g.tasks[0];
  const std::string dir = w.done_dir(t);
  for (const char* record :
       {"[1, 2]", "{\"id\": 3}", "{}", "null", "{\"outputs\": 1}",
        "{\"id\": \"ID\", \"outputs\": {\"state.gfc\": {}}}",
        "{\"id\": \"ID\", \"outputs\": {\"state.gfc\": {\"size\": \"big\", \"mtime_ns\": 1, "
        "\"sha256\": \"\"}}}",
        "{\"id\": \"ID\", \"outputs\": {\"../../x\": {\"size\": 1, \"mtime_ns\": 1, \"sha256\": "
        "\"\"}}}"}) {
    granflow::test::FakeFileSystem fs;
    fs.make_dirs(dir);
    std::string r = record;
    const auto at = r.find("ID");
    if (at != std::string::npos) r.replace(at, 2, t.id);
    fs.write_atomic(dir + "/record.json", r);
    fs.write_atomic(dir + "/state.gfc", "x");
    INFO(record);
    std::vector<TaskStatus> s;
    REQUIRE_NOTHROW(s = scan(g, w, fs));
    CHECK(s[0].state == TaskState::kCorrupt);
  }
  // An earlier run's record of the wrong shape only loses the explanation.
  granflow::test::FakeFileSystem fs;
  const std::string other =
      w.tasks() + "/" + t.dir().substr(0, t.dir().size() - 12) + "000000000000";
  fs.make_dirs(other);
  fs.write_atomic(other + "/record.json", "{\"label\": \"" + t.label + "\", \"identity\": 5}");
  CHECK(scan(g, w, fs)[0].state == TaskState::kNew);
  // A raised revision is said as such, not as "input changed".
  json identity = t.identity(g.tasks);
  identity["revision"] = identity["revision"].get<int>() - 1;
  fs.write_atomic(other + "/record.json",
                  json({{"label", t.label}, {"identity", identity}}).dump());
  const TaskStatus st = scan(g, w, fs)[0];
  CHECK(st.state == TaskState::kCodeChanged);
  CHECK(st.reason.find("code of the prepare task changed: revision") != std::string::npos);
}

TEST_CASE("locks: one holder, released when it ends, however it ends", "[workflow][reliability]") {
  const std::string dir =
      std::filesystem::temp_directory_path() / ("granflow-lock-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/lock";
  {
    WorkLock a(path);
    CHECK_FALSE(a.took_over());
    CHECK(lock_holder(path).find(std::to_string(::getpid()) + " ") == 0);
    CHECK_THROWS_WITH(WorkLock(path), Catch::Contains("in use by another granflow make") &&
                                          Catch::Contains("pid " + std::to_string(::getpid())));
    CHECK_THROWS_WITH(WorkLock(path, "task x"),
                      Catch::Contains("task x is in use by another granflow process"));
  }
  CHECK(lock_holder(path).empty());
  { WorkLock again(path); }
  // An empty lock file (a holder killed before it wrote its name) is simply free.
  { std::ofstream truncate(path); }
  {
    WorkLock c(path);
    CHECK_FALSE(c.took_over());
  }
  // The name of a process that is gone (a killed run): taken over, and said so.
  { std::ofstream(path) << "999999999 " << host_name() << " 2026-01-01T00:00:00Z\n"; }
  {
    WorkLock b(path);
    CHECK(b.took_over());
    b.remove_file();
    CHECK_FALSE(std::filesystem::exists(path));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("processes: one fork and exec; output captured, discarded or logged",
          "[workflow][system]") {
  // run_command (the Slurm commands): argv[0] looked up on PATH, stdout and stderr apart,
  // stdin at end of file, the exit status; a command that is not found exits 127 and says so.
  const CommandResult ok = run_command({"sh", "-c", "echo out; echo err >&2; exit 3"});
  CHECK(ok.status == 3);
  CHECK(ok.out == "out\n");
  CHECK(ok.err == "err\n");
  CHECK(run_command({"cat"}).out.empty());
  const CommandResult missing = run_command({"granflow-no-such-command"});
  CHECK(missing.status == 127);
  CHECK_THAT(missing.err, Catch::Contains("granflow-no-such-command: "));
  CHECK(run_command({"sh", "-c", "kill -TERM $$"}).status == 128 + SIGTERM);

  // run_in_directory (gnuplot): in that directory, its output discarded.
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("granflow-process-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  CHECK(run_in_directory({"sh", "-c", "pwd > where; echo noise"}, dir) == 0);
  CHECK(read_file(dir + "/where") == std::filesystem::canonical(dir).string() + "\n");
  CHECK(run_in_directory({"true"}, dir + "/none") == 127);

  // PosixProcessRunner (the tasks): argv[0] is a path, not looked up; output appended to the log.
  PosixProcessRunner runner;
  write_file_atomic(dir + "/log.txt", "before\n");
  const int started =
      runner.start({"/bin/sh", "-c", "echo hello; echo oops >&2; exit 4"}, dir + "/log.txt");
  const std::pair<int, int> ended = runner.wait_any();
  CHECK(ended.first == started);
  CHECK(ended.second == 4);
  CHECK(read_file(dir + "/log.txt") == "before\nhello\noops\n");
  runner.start({"sh", "-c", "exit 0"}, dir + "/log2.txt");
  CHECK(runner.wait_any().second == 127);
  std::filesystem::remove_all(dir);
}

TEST_CASE("every task record says which build ran it", "[workflow][provenance]") {
  granflow::test::FakeFileSystem fs;
  fs.write_atomic("d/out.txt", "x");
  const json task = {{"id", "abc"},
                     {"kind", "fit"},
                     {"label", "S"},
                     {"identity", {{"engine", engine_version()}}},
                     {"inputs", json::array()}};
  const json record = make_record(task, {"out.txt"}, "d", fs, "2026-01-01T00:00:00Z", 1.0);
  CHECK(record["builds"] == json::array({build_info()}));
  CHECK_FALSE(record.contains("accepted_checkpoint"));
  // Resumed from a checkpoint of other builds (one too old to name its builds): all of them,
  // this one last; from a checkpoint of older code taken over: the task it came from.
  const json other = {{"git_revision", "older"}};
  fs.write_atomic("d/checkpoint.json", json({{"builds", {nullptr, other}}}).dump());
  fs.write_atomic("d/" + std::string(kAcceptedCheckpointFile),
                  json({{"from", {{{"code", "older"}}}}}).dump());
  const json resumed = make_record(task, {"out.txt"}, "d", fs, "2026-01-01T00:00:00Z", 1.0);
  CHECK(resumed["builds"] == json::array({nullptr, other, build_info()}));
  CHECK(resumed["accepted_checkpoint"][0]["code"] == "older");
  fs.write_atomic("d/checkpoint.json", json({{"cycles_done", 1}}).dump());
  CHECK(builds_so_far("d", fs) == json::array({nullptr, build_info()}));
  fs.write_atomic("d/checkpoint.json", json({{"builds", {build_info()}}}).dump());
  CHECK(builds_so_far("d", fs) == json::array({build_info()}));
  // This build went on after the other: it is last (the build that ends it is).
  fs.write_atomic("d/checkpoint.json", json({{"builds", {build_info(), other}}}).dump());
  CHECK(builds_so_far("d", fs) == json::array({other, build_info()}));
  REQUIRE(record.contains("build"));
  const json& b = record["build"];
  CHECK(b == build_info());
  CHECK(b["version"] == engine_version());
  const std::string rev = b["git_revision"].get<std::string>();
  // A git checkout gives the full hash and a yes/no dirty flag; a tarball "unknown" twice.
  if (rev == "unknown") {
    CHECK(b["git_dirty"] == "unknown");
  } else {
    CHECK(rev.size() == 40);
    CHECK(rev.find_first_not_of("0123456789abcdef") == std::string::npos);
    CHECK(b["git_dirty"].is_boolean());
  }
  CHECK_FALSE(b["compiler"].get<std::string>().empty());
  CHECK(b["flags"].get<std::string>().find("-W") != std::string::npos);
  for (const char* lib : {"GSL", "Boost", "nlohmann_json", "Eigen", "md4c"}) {
    INFO(lib);
    CHECK(b["libraries"].contains(lib));
  }
  CHECK(b["libraries"]["GSL"].get<std::string>().rfind(gsl_version, 0) == 0);
}

TEST_CASE("the cost model: recorded speed per kind, --speed, the benchmark as fallback",
          "[workflow][cost]") {
  granflow::test::FakeFileSystem fs;
  auto finished = [&](const std::string& root, const std::string& name, const std::string& kind,
                      double steps, const std::string& record) {
    fs.make_dirs(root + "/tasks");
    fs.make_dirs(root + "/tasks/" + name);
    fs.write_atomic(root + "/tasks/" + name + "/task.json",
                    json{{"kind", kind}, {"particle_steps", steps}}.dump());
    fs.write_atomic(root + "/tasks/" + name + "/record.json", record);
  };
  finished("w", "r1", "reversal", 1e8, R"({"seconds": 10})");
  finished("w", "r2", "reversal", 2e8, R"({"seconds": 10})");
  finished("w", "p1", "prepare", 1e7, R"({"seconds": 2})");
  finished("w", "a1", "aggregate", 0, R"({"seconds": 4})");
  finished("w", "a2", "aggregate", 0, R"({"seconds": 6})");
  finished("w", "bad", "reversal", 1e9, R"({"seconds": )");  // damaged: ignored
  fs.make_dirs("w/tasks/bad2");
  fs.write_atomic("w/tasks/bad2/task.json", R"({"kind": "reversal", "particle_steps": "x"})");
  fs.write_atomic("w/tasks/bad2/record.json", R"({"seconds": 1})");  // damaged too
  int benchmarks = 0;
  auto bench = [&] {
    ++benchmarks;
    return 1e6;
  };
  const CostModel c = cost_model({"w"}, fs, 0.0, bench);
  CHECK(benchmarks == 0);
  CHECK(c.speed.at("reversal") == Approx(1.5e7));
  CHECK(c.speed.at("prepare") == Approx(5e6));
  CHECK(c.seconds.at("aggregate") == Approx(5.0));
  CHECK(c.default_speed == Approx(3.1e8 / 22.0));  // pooled, for a kind not yet recorded
  CHECK_THAT(c.source, Catch::Contains("reversal 1.5e+07 (2 tasks)"));
  Task rev{"reversal", "x", json::object(), {}, "id", 3e8};
  CHECK(c.task_seconds(rev) == Approx(20.0));
  Task steady{"steady", "x", json::object(), {}, "id", 3.1e8 / 22.0};
  CHECK(c.task_seconds(steady) == Approx(1.0));
  Task agg{"aggregate", "x", json::object(), {}, "id", 0.0};
  CHECK(c.task_seconds(agg) == Approx(5.0));
  // --speed overrides every stepping kind.
  const CostModel s = cost_model({"w"}, fs, 3e7, bench);
  CHECK(s.task_seconds(rev) == Approx(10.0));
  CHECK(s.task_seconds(agg) == Approx(5.0));
  CHECK_THAT(s.source, Catch::Contains("--speed"));
  // Another study's records (--speed-from) count beside the study's own.
  finished("other", "r3", "reversal", 6e8, R"({"seconds": 10})");
  CHECK(cost_model({"w", "other"}, fs, 0.0, bench).speed.at("reversal") == Approx(3e7));
  CHECK(benchmarks == 0);
  // Nothing recorded: the micro-benchmark, once.
  const CostModel b = cost_model({"empty"}, fs, 0.0, bench);
  CHECK(benchmarks == 1);
  CHECK(b.task_seconds(rev) == Approx(300.0));
  CHECK_THAT(b.source, Catch::Contains("micro-benchmark"));
  CHECK_THAT(c.source, Catch::Contains("wall time: records without CPU time"));
  // A record with its CPU time is priced by it (a task resumed after a kill, or run on a
  // loaded machine, took more wall time than its work costs); the others by their wall.
  finished("cpu", "r4", "reversal", 1e8, R"({"seconds": 50, "cpu_seconds": 10})");
  finished("cpu", "r5", "reversal", 1e8, R"({"seconds": 20, "cpu_seconds": 10})");
  const CostModel u = cost_model({"cpu"}, fs, 0.0, bench);
  CHECK(u.speed.at("reversal") == Approx(1e7));
  CHECK_THAT(u.source, Catch::Contains("(CPU time)"));
  finished("cpu", "r6", "reversal", 1e8, R"({"seconds": 10})");
  const CostModel mixed = cost_model({"cpu"}, fs, 0.0, bench);
  CHECK(mixed.speed.at("reversal") == Approx(3e8 / 30.0));
  CHECK_THAT(mixed.source, Catch::Contains("wall time where a record has none"));
}

TEST_CASE("the plan: total, critical path, and the list schedule's wall time", "[workflow][cost]") {
  // Four 50-s tasks first in graph order, then a chain of three 100-s tasks.
  TaskGraph g;
  for (int k = 0; k < 4; ++k)
    g.tasks.push_back({"steady", "s" + std::to_string(k), {}, {}, "", 1.5e9});
  g.tasks.push_back({"reversal", "c0", {}, {}, "", 3e9});
  g.tasks.push_back({"reversal", "c1", {}, {4}, "", 3e9});
  g.tasks.push_back({"reversal", "c2", {}, {5}, "", 3e9});
  CostModel c;  // 3e7 particle-steps/s: 50 s and 100 s
  const std::vector<std::size_t> all = {0, 1, 2, 3, 4, 5, 6};
  const std::vector<double> path = remaining_path(g, all, c);
  CHECK(path[4] == Approx(300.0));
  CHECK(path[6] == Approx(100.0));
  CHECK(path[0] == Approx(50.0));
  const Plan two = plan(g, all, c, 2);
  CHECK(two.total == Approx(500.0));
  CHECK(two.critical_path == Approx(300.0));
  // The chain starts at once beside the short tasks: max(300, 500 / 2). In graph order it
  // would start after all four: 400.
  CHECK(two.wall == Approx(300.0));
  CHECK(plan(g, all, c, 1).wall == Approx(500.0));
  CHECK(plan(g, {0, 1}, c, 2).wall == Approx(50.0));
}

TEST_CASE("make starts the ready task with the longest remaining path first",
          "[workflow][runner][cost]") {
  // A second, bigger cell listed after the first: in graph order its chain would start last.
  json j = smoke();
  j["cells"].push_back({{"name", "B"}, {"N", 600}, {"L", 30}});
  const TaskGraph g = build_graph(study_of(j));
  granflow::test::FakeFileSystem fs;
  FakeRunner runner(fs);
  const Workspace w{"work/t"};
  MakeOptions o;
  o.granflow = "granflow";
  std::ostringstream out;
  CHECK(make(g, w, fs, runner, o, out) == 0);
  REQUIRE_FALSE(runner.order.empty());
  CHECK(runner.order.front().rfind("prepare B/", 0) == 0);
  // A state point's aggregate (no simulation, seconds) runs as soon as its last chunk is
  // done, before the simulations still waiting, not after all of them.
  std::map<std::string, std::size_t> at;
  for (std::size_t k = 0; k < runner.order.size(); ++k) at[runner.order[k]] = k;
  CHECK(at.at("aggregate B/P_e=180") == at.at("reversal B/P_e=180/r0/c1") + 1);
  CHECK(at.at("aggregate B/P_e=180") < at.at("prepare S/P_e=20"));
  // Dry run: the totals line with the critical path and the expected wall time at -j.
  granflow::test::FakeFileSystem empty;
  o.dry_run = true;
  o.jobs = 2;
  std::ostringstream dry;
  CHECK(make(g, w, empty, runner, o, dry) == 0);
  CHECK_THAT(dry.str(), Catch::Contains("; critical path "));
  CHECK_THAT(dry.str(), Catch::Contains("expected wall time "));
  CHECK_THAT(dry.str(), Catch::Contains(" at -j 2 (--order critical-path; depth-first: "));
  CHECK_THAT(dry.str(), Catch::Contains(")\ncosts from "));
}

TEST_CASE("make --order depth-first: a started chain goes on first, state points finish in turn",
          "[workflow][runner][cost]") {
  // Three chains of three 100-s tasks on two cores, worked by hand. Critical path: a0 b0 |
  // c0 a1 | b1 c1 | a2 b2 | c2, 500 s. Depth-first: a0 b0 | a1 b1 | a2 b2 | c0 | c1 | c2,
  // 600 s: the price of chains finishing in turn when more of equal length wait than cores.
  TaskGraph g;
  for (const char* chain : {"a", "b", "c"})
    for (int k = 0; k < 3; ++k) {
      const std::size_t n = g.tasks.size();
      g.tasks.push_back({k == 0 ? "prepare" : "reversal",
                         std::string(chain) + std::to_string(k),
                         {},
                         k == 0 ? std::vector<std::size_t>{} : std::vector<std::size_t>{n - 1},
                         "",
                         3e9});
    }
  CostModel c;  // 3e7 particle-steps/s: 100 s each
  std::vector<std::size_t> all(g.tasks.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  CHECK(plan(g, all, c, 2, Order::kCriticalPath).wall == Approx(500.0));
  CHECK(plan(g, all, c, 2, Order::kDepthFirst).wall == Approx(600.0));
  CHECK(plan(g, all, c, 2).wall == Approx(500.0));  // the default is the critical path
  CHECK(plan(g, all, c, 3, Order::kDepthFirst).wall == Approx(300.0));  // a core per chain
  CHECK(parse_order("depth-first") == Order::kDepthFirst);
  CHECK(parse_order("critical-path") == Order::kCriticalPath);
  CHECK_THROWS_WITH(parse_order("breadth-first"),
                    Catch::Contains("'breadth-first' is not an order; allowed: critical-path"));
  // make on one core: depth-first, every state point's tasks run in one block (preparation,
  // steady run, chunks, aggregate), in the order of their chains' length; by the critical
  // path, the equal chains of the smoke study interleave.
  const TaskGraph s = build_graph(study_of(smoke()));
  struct Run {
    std::vector<std::string> blocks;  // the state points in the order their tasks started
    std::size_t most_open = 0;        // most state points started and not yet aggregated
    int most_at_once = 0;
  };
  auto run = [&](Order order, int jobs) {
    granflow::test::FakeFileSystem fs;
    FakeRunner runner(fs);
    MakeOptions o;
    o.granflow = "granflow";
    o.order = order;
    o.jobs = jobs;
    std::ostringstream out;
    REQUIRE(make(s, Workspace{"work/t"}, fs, runner, o, out) == 0);
    // The state point of each task that belongs to one ("S/P_e=60/r0/c1" -> "S/P_e=60").
    Run r;
    r.most_at_once = runner.most_at_once;
    std::set<std::string> open;
    for (const std::string& name : runner.order) {
      const std::string kind = name.substr(0, name.find(' '));
      const std::string label = name.substr(name.find(' ') + 1);
      if (label.find("/P_e=") == std::string::npos) continue;  // the fit and the report
      const std::string point = label.substr(0, label.find('/', label.find("/P_e=") + 1));
      if (r.blocks.empty() || r.blocks.back() != point) r.blocks.push_back(point);
      if (kind == "aggregate")
        open.erase(point);
      else
        open.insert(point);
      r.most_open = std::max(r.most_open, open.size());
    }
    return r;
  };
  const Run depth = run(Order::kDepthFirst, 1);
  INFO(Catch::Detail::stringify(depth.blocks));
  CHECK(depth.blocks.size() == 3);  // the three state points, one block each
  CHECK(std::set<std::string>(depth.blocks.begin(), depth.blocks.end()).size() == 3);
  CHECK(depth.most_open == 1);
  CHECK(run(Order::kCriticalPath, 1).blocks.size() > 3);
  CHECK(run(Order::kCriticalPath, 1).most_open == 3);
  // On two cores: two state points half way at most, never more tasks than cores.
  const Run two = run(Order::kDepthFirst, 2);
  CHECK(two.most_open == 2);
  CHECK(two.most_at_once == 2);
}

TEST_CASE("a study named like one of its cells still has its report found", "[workflow][graph]") {
  json j = smoke();
  j["study"] = "S";  // the cell's name: the fit task of cell S is labelled "S" too
  const TaskGraph g = build_graph(study_of(j));
  REQUIRE(g.report() < g.tasks.size());
  CHECK(g.tasks[g.report()].kind == "report");
  CHECK(g.tasks[g.find("S")].kind == "fit");  // why find(study name) was the wrong lookup
}

TEST_CASE("one table of task kinds: every kind a study makes, its outputs, Slurm keys",
          "[workflow][graph]") {
  // Every task of a study with cells, variants and a cross-check has its kind in the table,
  // and the identity carries the table's revision.
  json j = smoke();
  j["crosscheck"] = {{"parts", {1}}};
  const TaskGraph g = build_graph(study_of(j));
  std::set<std::string> made;
  for (const Task& t : g.tasks) {
    const TaskKind& k = task_kind(t.kind);
    made.insert(t.kind);
    CHECK(t.identity(g.tasks)["revision"] == k.revision);
    CHECK(k.steps == (t.particle_steps > 0.0));
    CHECK_FALSE(k.outputs.empty());
  }
  std::set<std::string> listed;
  for (const TaskKind& k : task_kinds()) listed.insert(std::string(k.name));
  CHECK(made == listed);  // no kind in the table that no study makes
  CHECK_THROWS_WITH(task_kind("bogus"), Catch::Contains("unknown task kind 'bogus'") &&
                                            Catch::Contains("prepare, steady, reversal"));
  CHECK(slurm_time_keys() == std::vector<std::string>{"prepare", "steady", "reversal", "default"});
  // A profile's time object accepts those keys and names them when it does not.
  CHECK_NOTHROW(parse_profile(R"({"time": {"reversal": "1:00:00", "default": "10:00"}})", "p"));
  CHECK_THROWS_WITH(parse_profile(R"({"time": {"fit": "10:00"}})", "p"),
                    Catch::Contains("allowed in /time: prepare, steady, reversal, default"));
  // A target that matches nothing lists the kinds from the table.
  CHECK_THROWS_WITH(select_tasks(g, {"nothing"}), Catch::Contains("aggregate, fit, crosscheck"));
}

TEST_CASE("the simulation kinds' code identity leaves out the analysis tasks' code",
          "[workflow][graph]") {
  // A change to how the aggregate, fit or report task works must not rerun simulations: no
  // source in the simulation kinds' lists may define those tasks (the aggregate task once
  // lived in execute.cpp, so adding one output file to it made every simulation out of date).
  std::ifstream in(GRANFLOW_CODE_INPUTS);
  REQUIRE(in);
  std::string line, sim;
  while (std::getline(in, line))
    if (line.rfind("set(GRANFLOW_CODE_reversal \"", 0) == 0) sim = line;
  REQUIRE_FALSE(sim.empty());
  const std::string list = sim.substr(sim.find('"') + 1, sim.rfind('"') - sim.find('"') - 1);
  std::size_t files = 0;
  for (std::size_t at = 0; at <= list.size();) {
    const std::size_t end = std::min(list.find(';', at), list.size());
    const std::string file = list.substr(at, end - at);
    at = end + 1;
    if (file.empty()) continue;
    ++files;
    std::ifstream src(std::string(GRANFLOW_SOURCE_DIR) + "/" + file);
    const std::string text((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
    INFO(file);
    for (const char* task :
         {"void run_aggregate_task(", "void run_fit_task(", "void run_report_task("})
      CHECK(text.find(task) == std::string::npos);
  }
  CHECK(files > 10);
  CHECK(list.find("workflow/src/execute.cpp") != std::string::npos);
}

TEST_CASE("code identities: a code change reruns its kinds, --accept-code keeps older results",
          "[workflow][graph]") {
  // Every kind has a code identity from the build, and it is part of every identity.
  for (const TaskKind& k : task_kinds()) CHECK(build::code_identity(k.name).size() == 64);
  CHECK(build::code_identity("prepare") == build::code_identity("steady"));  // same sources
  CHECK(build::code_identity("fit") != build::code_identity("prepare"));
  granflow::test::FakeFileSystem fs;
  FakeRunner runner(fs);
  TaskGraph g = build_graph(study_of(smoke()));
  const Workspace w{"work/t"};
  MakeOptions o;
  o.granflow = "granflow";
  std::ostringstream out;
  REQUIRE(make(g, w, fs, runner, o, out) == 0);
  // Make the finished results look as an older build made them: each record's identity
  // with code "older", its id that identity's hash (inputs' older ids included), its
  // directory renamed to match.
  std::vector<std::string> old_ids;
  for (const Task& t : g.tasks) {
    json identity = t.identity(g.tasks);
    identity["code"] = "older";
    identity["inputs"] = json::array();
    for (std::size_t in : t.inputs) identity["inputs"].push_back(old_ids[in]);
    old_ids.push_back(sha256_hex(identity.dump()));
    Task old = t;
    old.id = old_ids.back();
    json record = json::parse(fs.read(w.done_dir(t) + "/record.json"));
    record["id"] = old.id;
    record["identity"] = identity;
    fs.write_atomic(w.done_dir(t) + "/record.json", record.dump());
    fs.rename(w.done_dir(t), w.done_dir(old));
  }
  auto count_done = [&](const TaskGraph& graph) {
    std::size_t n = 0;
    for (const TaskStatus& s : scan(graph, w, fs)) n += s.up_to_date();
    return n;
  };
  CHECK(count_done(g) == 0);
  const std::vector<TaskStatus> before = scan(g, w, fs);
  CHECK(before[0].state == TaskState::kCodeChanged);
  CHECK(before[0].reason.find("code of the prepare task changed") != std::string::npos);
  CHECK(before[0].reason.find("--accept-code prepare") != std::string::npos);
  // All kinds: every older result is taken, and said so.
  TaskGraph all = g;
  CHECK(accept_older_code(all, w, fs, {"all"}) == g.tasks.size());
  for (std::size_t i = 0; i < g.tasks.size(); ++i) CHECK(all.tasks[i].id == old_ids[i]);
  const std::vector<TaskStatus> accepted = scan(all, w, fs);
  for (const TaskStatus& s : accepted) CHECK(s.up_to_date());
  CHECK(accepted[0].reason == "up to date (result of older prepare code accepted: older)");
  // Only prepare: the steady tasks keep their own (changed) code and rerun, so does all
  // downstream of them; the prepare tasks are not rerun.
  TaskGraph some = g;
  accept_older_code(some, w, fs, {"prepare"});
  const std::vector<TaskStatus> partly = scan(some, w, fs);
  for (std::size_t i = 0; i < some.tasks.size(); ++i) {
    INFO(some.tasks[i].kind << " " << some.tasks[i].label << ": " << partly[i].reason);
    CHECK(partly[i].up_to_date() == (some.tasks[i].kind == "prepare"));
    if (some.tasks[i].kind == "steady")
      CHECK(partly[i].reason.find("code of the steady task changed") != std::string::npos);
  }
  // Nothing that differs in parameters is taken, with any kinds accepted.
  json changed_json = smoke();
  changed_json["material"]["restitution"] = 0.6;
  TaskGraph changed = build_graph(study_of(changed_json));
  CHECK(accept_older_code(changed, w, fs, {"all"}) == 0);
  CHECK_THROWS_WITH(accept_older_code(g, w, fs, {"prepare", "bogus"}),
                    Catch::Contains("--accept-code: unknown task kind 'bogus'"));
  // A damaged older result is not taken.
  TaskGraph damaged = g;
  Task first = g.tasks[0];
  first.id = old_ids[0];
  fs.write_atomic(w.done_dir(first) + "/out.txt", "damaged");
  accept_older_code(damaged, w, fs, {"prepare"});
  CHECK(damaged.tasks[0].id == g.tasks[0].id);
  CHECK_FALSE(damaged.accepted_code.count(0));
}

TEST_CASE("make --accept-code resumes an unfinished task from older code's checkpoint",
          "[workflow][graph]") {
  granflow::test::FakeFileSystem fs;
  FakeRunner runner(fs);
  TaskGraph g = build_graph(study_of(smoke()));
  // A real directory for the work directory's root: the take-over probes the older task's
  // lock file with flock(2), which the fake file system does not have.
  const std::string root = std::filesystem::temp_directory_path() /
                           ("granflow-accept-checkpoint-" + std::to_string(::getpid()));
  std::filesystem::create_directories(root + "/partial");
  const Workspace w{root};
  MakeOptions o;
  o.granflow = "granflow";
  std::ostringstream out;
  REQUIRE(make(g, w, fs, runner, o, out) == 0);
  std::size_t c = g.tasks.size();
  for (std::size_t i = 0; i < g.tasks.size(); ++i)
    if (g.tasks[i].kind == "reversal") c = i;
  REQUIRE(c < g.tasks.size());
  const Task& t = g.tasks[c];
  // The chunk as an older build left it: not finished, a partial directory under another
  // code identity (and so another id) holding a checkpoint.
  fs.remove_all(w.done_dir(t));
  fs.make_dirs(w.partial());
  auto older = [&](const std::string& code, double cpu, int cycles) {
    json task = task_json(g, c, w);
    task["identity"]["code"] = code;
    task["identity"]["params"]["cycles"] = cycles;
    Task o2 = t;
    o2.id = sha256_hex(task["identity"].dump());
    task["id"] = o2.id;
    fs.make_dirs(w.partial_dir(o2));
    fs.write_atomic(w.partial_dir(o2) + "/task.json", task.dump());
    fs.write_atomic(w.partial_dir(o2) + "/checkpoint.json",
                    json({{"cycles_done", 1}, {"cpu_seconds", cpu}}).dump());
    return o2.dir();
  };
  const int cycles = task_json(g, c, w)["identity"]["params"]["cycles"];
  const std::string a = older("older", 10.0, cycles), b = older("oldest", 20.0, cycles);
  older("other-params", 30.0, cycles + 1);  // differs in more than code: never taken
  // Not for a kind that is not accepted: the chunk is new and starts from its input.
  TaskGraph not_reversal = g;
  accept_older_code(not_reversal, w, fs, {"prepare"});
  CHECK(not_reversal.accepted_checkpoint.empty());
  CHECK(scan(not_reversal, w, fs)[c].state == TaskState::kNew);
  // Accepted: the checkpoint holding the most CPU time of those differing only in code.
  TaskGraph accepted = g;
  CHECK(accept_older_code(accepted, w, fs, {"reversal"}) == 0);  // (no finished result taken)
  REQUIRE(accepted.accepted_checkpoint.size() == 1);
  CHECK(accepted.accepted_checkpoint.at(c).dir == b);
  CHECK(accepted.accepted_checkpoint.at(c).code == "oldest");
  const TaskStatus before = scan(accepted, w, fs)[c];
  CHECK(before.state == TaskState::kIncomplete);
  CHECK(before.reason ==
        "incomplete: resumes from the checkpoint of older reversal code "
        "(accepted: oldest, in " +
            w.partial() + "/" + b + ")");
  CHECK(checkpoint_dir(accepted, w, c) == w.partial() + "/" + b);
  CHECK(checkpoint_dir(g, w, c) == w.partial_dir(t));
  // A task with a checkpoint of its own keeps it.
  fs.make_dirs(w.partial_dir(t));
  fs.write_atomic(w.partial_dir(t) + "/task.json", task_json(g, c, w).dump());
  fs.write_atomic(w.partial_dir(t) + "/checkpoint.json", "{}");
  TaskGraph own = g;
  accept_older_code(own, w, fs, {"reversal"});
  CHECK(own.accepted_checkpoint.empty());
  fs.remove_all(w.partial_dir(t) + "/checkpoint.json");  // (its task.json stays: replaced)
  auto local = [&](const std::string& d) { return local_in_use(fs, d); };
  // The older task's lock held (a process of it still runs), or a Slurm job record this
  // executor cannot ask about: refused, naming it, and nothing moved (it would run twice).
  {
    TaskGraph busy = accepted;
    const WorkLock held(w.partial() + "/" + b + ".lock", "task");
    CHECK(scan(busy, w, fs)[c].reason.rfind("running (pid " + std::to_string(::getpid()) + " on " +
                                                host_name() +
                                                ") as a task of older reversal code, " +
                                                "whose checkpoint is accepted (oldest, in ",
                                            0) == 0);
    CHECK_THROWS_WITH(adopt_accepted_checkpoints(busy, w, fs, local),
                      Catch::Contains("checkpoints of older code are in use") &&
                          Catch::Contains("reversal " + t.label + ": " + w.partial() + "/" + b +
                                          " (its task process: " + std::to_string(::getpid())));
    CHECK(fs.exists(w.partial() + "/" + b + "/checkpoint.json"));
    CHECK_FALSE(fs.exists(w.partial() + "/" + b + "/" + kAcceptedCheckpointFile));
  }
  {
    TaskGraph queued = accepted;
    fs.write_atomic(w.partial() + "/" + b + "/slurm.json", R"({"job": "41"})");
    CHECK_THROWS_WITH(adopt_accepted_checkpoints(queued, w, fs, local),
                      Catch::Contains("(it has Slurm job 41, which this executor cannot ask "
                                      "about: use --executor slurm)"));
    // The Slurm executor asks Slurm: a job that has ended is no use.
    const TakeOver ended =
        adopt_accepted_checkpoints(queued, w, fs, [](const std::string&) { return std::string(); });
    CHECK(ended.taken == 1);
    CHECK_FALSE(fs.exists(w.partial_dir(t) + "/slurm.json"));  // the task runs as itself
    // (put back as it was, for what follows)
    fs.rename(w.partial_dir(t), w.partial() + "/" + b);
    fs.remove_all(w.partial() + "/" + b + "/" + kAcceptedCheckpointFile);
    fs.make_dirs(w.partial_dir(t));
    fs.write_atomic(w.partial_dir(t) + "/task.json", task_json(g, c, w).dump());
  }
  // What changed since the graph was read is seen: the task has a checkpoint of its own
  // now, or a process or job of its own, or the older directory is gone.
  {
    TaskGraph late = accepted;
    fs.write_atomic(w.partial_dir(t) + "/checkpoint.json", "{}");
    const TakeOver own = adopt_accepted_checkpoints(late, w, fs, local);
    CHECK(own.taken == 0);
    REQUIRE(own.left.size() == 1);
    CHECK_THAT(own.left[0], Catch::EndsWith("is not needed: the task has a checkpoint of its own"));
    fs.remove_all(w.partial_dir(t) + "/checkpoint.json");
    late = accepted;
    const TakeOver runs = adopt_accepted_checkpoints(late, w, fs, [&](const std::string& d) {
      return d == w.partial_dir(t) ? std::string("its Slurm job 7, PENDING") : std::string();
    });
    CHECK(runs.taken == 0);
    REQUIRE(runs.left.size() == 1);
    CHECK_THAT(runs.left[0],
               Catch::EndsWith("the task has one of its own (its Slurm job 7, PENDING)"));
    late = accepted;
    late.accepted_checkpoint.at(c).dir = "vanished";
    const TakeOver gone = adopt_accepted_checkpoints(late, w, fs, local);
    REQUIRE(gone.left.size() == 1);
    CHECK_THAT(gone.left[0], Catch::EndsWith("/vanished is gone"));
  }
  // The take-over: the older directory becomes the task's own, naming what it came from.
  const TakeOver took = adopt_accepted_checkpoints(accepted, w, fs, local);
  CHECK(took.taken == 1);
  CHECK(took.left.empty());
  CHECK(accepted.accepted_checkpoint.empty());
  CHECK_FALSE(fs.exists(w.partial() + "/" + b));
  CHECK(fs.exists(w.partial() + "/" + a));  // the other older one is left alone
  REQUIRE(fs.exists(w.partial_dir(t) + "/checkpoint.json"));
  const json from =
      json::parse(fs.read(w.partial_dir(t) + "/" + kAcceptedCheckpointFile)).at("from");
  REQUIRE(from.size() == 1);
  CHECK(from[0]["dir"] == b);
  CHECK(from[0]["code"] == "oldest");
  CHECK(from[0]["id"].get<std::string>().substr(0, 12) == b.substr(b.size() - 12));
  CHECK(scan(accepted, w, fs)[c].reason ==
        "incomplete: interrupted, resumes from its checkpoint "
        "(one of older code, taken over by --accept-code)");
  // A make then runs it in its own directory, and the study is up to date.
  REQUIRE(make(accepted, w, fs, runner, o, out) == 0);
  for (const TaskStatus& st : scan(g, w, fs)) CHECK(st.up_to_date());
  CHECK(fs.exists(w.done_dir(t) + "/" + kAcceptedCheckpointFile));
  std::filesystem::remove_all(root);
}

TEST_CASE("the ETA counts from the first fraction a run reports, so a resumed run's is right",
          "[workflow][runner]") {
  // A run from 0: el * (1 - f) / f, the closed form of a constant rate.
  Eta fresh;
  CHECK_FALSE(fresh.update(0.0, 0.0));
  CHECK(*fresh.update(100.0, 0.25) == Approx(300.0));
  CHECK(*fresh.update(200.0, 0.50) == Approx(200.0));
  // A run resumed at 70 %: 5 % in 312 s leaves 25 % for 1560 s. Dividing by the whole
  // fraction gave 104 s (the figures of a two-cell reversal chunk's log, resumed at 7 of 10
  // cycles).
  Eta resumed;
  CHECK_FALSE(resumed.update(0.0, 0.70));
  CHECK_FALSE(resumed.update(5.0, 0.70));  // no progress yet: no estimate, no division by 0
  CHECK(*resumed.update(312.0, 0.75) == Approx(1560.0));
  // A stale fraction first (the interrupted run's progress file, 0.78): the resumed run's
  // rewrite to its checkpoint's 0.70 starts over from there.
  Eta stale;
  CHECK_FALSE(stale.update(0.0, 0.78));
  CHECK_FALSE(stale.update(1.0, 0.70));
  CHECK(*stale.update(313.0, 0.75) == Approx(1560.0));
}

TEST_CASE("a task's progress file reads back as the fraction written", "[workflow][runner]") {
  granflow::test::FakeFileSystem fs;
  CHECK_FALSE(read_progress("p", fs));  // none yet
  const ProgressFn progress = progress_file("p", fs);
  progress(0.1);
  CHECK(read_progress("p", fs) == 0.1);
  progress(0.2);  // within the second: not rewritten
  CHECK(read_progress("p", fs) == 0.1);
  progress(1.0);  // the end always is
  CHECK(read_progress("p", fs) == 1.0);
  fs.write_atomic("p/progress", "garbled\n");
  CHECK_FALSE(read_progress("p", fs));
}

TEST_CASE("make's progress lines give no ETA for a resumed task before it has progressed",
          "[workflow][runner]") {
  // The partial directory of an interrupted task still holds its last fraction; the line
  // drawn right after the resume has no rate to go on (dividing the time since the start
  // by that fraction said "ETA 0 s").
  class SlowRunner : public FakeRunner {  // every other poll: still running
   public:
    using FakeRunner::FakeRunner;
    std::optional<std::pair<int, int>> poll(int ms) override {
      return polls_++ % 2 == 0 ? std::nullopt : FakeRunner::poll(ms);
    }
    std::pair<int, int> wait_any() override { return *FakeRunner::poll(0); }

   private:
    int polls_ = 0;
  };
  granflow::test::FakeFileSystem fs;
  SlowRunner runner(fs);
  const TaskGraph g = build_graph(study_of(smoke()));
  const Workspace w{"work/t"};
  fs.write_atomic(w.partial_dir(g.tasks.front()) + "/progress", "0.78\n");
  MakeOptions o;
  o.granflow = "granflow";
  o.terminal = true;
  o.targets = {g.tasks.front().label};
  std::ostringstream out;
  REQUIRE(make(g, w, fs, runner, o, out) == 0);
  CHECK_THAT(out.str(), Catch::Contains("78.0%  ETA      ? s"));
}
