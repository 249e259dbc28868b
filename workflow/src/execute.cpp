#include "granflow/workflow/execute.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "granflow/engine/protocols.hpp"
#include "granflow/engine/reversal.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/steady_sampler.hpp"
#include "granflow/workflow/progress.hpp"
#include "granflow/workflow/task_kinds.hpp"
#include "granflow/workflow/workspace.hpp"
#include "simulation_tasks.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

/// The CSV rows of one reversal sample: one per bin, then one for the central band; the
/// contact fabric of each in the lab frame (fabric_xx, fabric_xy, fabric_yy, contacts).
std::string sample_rows(const ReversalSample& s, double centre) {
  std::string out;
  auto row = [&](const char* region, std::size_t k, const StripFields& f, double y,
                 const Fabric& fabric) {
    const double tau = -s.direction * f.sigma_xy(k);  // along the drive (units.hpp)
    out += std::to_string(s.half) + "," + (s.direction > 0 ? "1" : "-1") + "," +
           std::to_string(s.time_index) + "," + exact_text(s.time) + "," + region + "," +
           std::to_string(k) + "," + exact_text(y) + "," + exact_text(f.phi[k]) + "," +
           exact_text(s.direction * f.u[k]) + "," + exact_text(f.sigma_yy(k)) + "," +
           exact_text(tau) + "," + exact_text(f.temperature[k]) + "," +
           exact_text(f.coordination[k]) + "," + exact_text(s.walls.pressure) + "," +
           exact_text(s.walls.shear) + "," + exact_text(fabric.tensor(0, 0)) + "," +
           exact_text(fabric.tensor(0, 1)) + "," + exact_text(fabric.tensor(1, 1)) + "," +
           std::to_string(fabric.contacts) + "\n";
  };
  for (std::size_t k = 0; k < s.bins.size(); ++k)
    row("bin", k, s.bins, 0.5 * (s.bins.edges[k] + s.bins.edges[k + 1]) - centre, s.bin_fabrics[k]);
  row("band", 0, s.band, 0.0, s.band_fabric);
  return out;
}

/// Writes a result document without its wall-clock fields, which go to timing.json (not
/// an output: results must be byte-identical run to run, timings are not).
void write_result(const std::string& dir, const std::string& name, json doc, FileSystem& fs) {
  json timing = json::object();
  for (const char* key : {"seconds", "stepping_seconds", "particle_steps_per_s"})
    if (doc.contains(key)) {
      timing[key] = doc[key];
      doc.erase(key);
    }
  fs.write_atomic(dir + "/" + name, doc.dump(2) + "\n");
  fs.write_atomic(dir + "/timing.json", timing.dump(2) + "\n");
}

const char* kSampleHeader =
    "half,direction,time_index,time,region,bin,y,phi,u,P,tau,T,Z,wall_P,wall_tau,fabric_xx,"
    "fabric_xy,fabric_yy,contacts\n";

/// Removes a partial directory's checkpoint: checkpoint.json first, so that no moment has
/// a checkpoint.json naming a removed file.
void remove_checkpoints(const std::string& dir, FileSystem& fs) {
  fs.remove_all(dir + "/checkpoint.json");
  for (const std::string& name : fs.list(dir))
    if (name.rfind("checkpoint-", 0) == 0 || name.rfind("samples-", 0) == 0)
      fs.remove_all(dir + "/" + name);
}

/// The CPU time of the task being run: what the work its checkpoint holds cost (over the
/// attempts before this one, up to that checkpoint), and this attempt's clock at its start.
/// The work a kill lost and that was redone is not counted twice. (One task per process:
/// `granflow task`; the tests run tasks one after the other.)
struct TaskCpu {
  double before = 0.0;  ///< of the work in the checkpoint this attempt resumed from
  double start = 0.0;   ///< process_cpu_seconds() when this attempt began
  double now() const { return before + (process_cpu_seconds() - start); }
};
TaskCpu task_cpu;

/// One file of a checkpoint: the key checkpoint.json names it under (with its hash under
/// key + "_sha256"), its name in the partial directory and its contents.
struct CheckpointFile {
  std::string key, name, contents;
};

/// Writes a checkpoint: its files under names of their own, then checkpoint.json, which
/// names them with their hashes beside \a info (written last, so it only ever names
/// complete files; removed first, remove_checkpoints); then the files of the checkpoint
/// before, which nothing names any more.
void write_checkpoint(const std::string& dir, FileSystem& fs, json info,
                      const std::vector<CheckpointFile>& files) {
  std::vector<std::string> before;
  if (fs.exists(dir + "/checkpoint.json")) {
    try {
      const json old = json::parse(fs.read(dir + "/checkpoint.json"));
      for (const CheckpointFile& f : files)
        if (old.contains(f.key) && old[f.key].is_string()) before.push_back(old[f.key]);
    } catch (const json::exception&) {  // (a damaged pointer names nothing to keep)
    }
  }
  for (const CheckpointFile& f : files) {
    fs.write_atomic(dir + "/" + f.name, f.contents);
    info[f.key] = f.name;
    info[f.key + "_sha256"] = fs.hash(dir + "/" + f.name);
  }
  info["cpu_seconds"] = task_cpu.now();
  info["builds"] = builds_so_far(dir, fs);  // the previous checkpoint's, carried forward
  fs.write_atomic(dir + "/checkpoint.json", info.dump() + "\n");
  for (const std::string& name : before)
    if (std::none_of(files.begin(), files.end(),
                     [&](const CheckpointFile& f) { return f.name == name; }))
      fs.remove_all(dir + "/" + name);
}

/// A checkpoint read back: checkpoint.json's fields and the contents of its files by key.
struct Checkpoint {  // NOLINT(bugprone-exception-escape): json's noexcept move
  json info;
  std::map<std::string, std::string> files;
};

/// The partial directory's checkpoint, if it has one whose files (under \a keys) all have
/// the hashes it recorded; std::nullopt if it has none. Damage (truncated, garbled,
/// missing, malformed; or \a check refusing what it reads) is said on stderr and the
/// checkpoint removed: the task starts over from its input, which gives the same result
/// (runs are deterministic).
std::optional<Checkpoint> read_checkpoint(const std::string& dir, FileSystem& fs,
                                          const std::vector<std::string>& keys,
                                          const std::function<void(const Checkpoint&)>& check) {
  if (!fs.exists(dir + "/checkpoint.json")) return std::nullopt;
  try {
    Checkpoint cp;
    cp.info = json::parse(fs.read(dir + "/checkpoint.json"));
    for (const std::string& key : keys) {
      const std::string file = cp.info.at(key).get<std::string>();
      if (file.find('/') != std::string::npos || !fs.exists(dir + "/" + file) ||
          fs.hash(dir + "/" + file) != cp.info.at(key + "_sha256"))
        throw InputError(file + " is missing or does not match its hash");
      cp.files[key] = fs.read(dir + "/" + file);
    }
    check(cp);
    const double cpu = cp.info.value("cpu_seconds", 0.0);  // (none in an older checkpoint)
    task_cpu.before = std::isfinite(cpu) && cpu > 0.0 ? cpu : 0.0;
    return cp;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granflow task: the checkpoint in %s is damaged (%s); starting over\n",
                 dir.c_str(), e.what());
    // (a checkpoint of older code taken over and refused: the work is not resumed from it;
    // removed first, as a kill between the two must not leave it naming no checkpoint)
    fs.remove_all(dir + "/" + kAcceptedCheckpointFile);
    remove_checkpoints(dir, fs);
    return std::nullopt;
  }
}

/// The final state of the task's first input, read through \a fs like every other file.
Configuration input_state(const json& task, const FileSystem& fs) {
  const std::string path = task["work"].get<std::string>() + "/tasks/" +
                           task["inputs"][0]["dir"].get<std::string>() + "/state.gfc";
  return parse_configuration(fs.read(path), path);
}

}  // namespace

double steady_checkpoint_seconds() {
  const char* v = std::getenv(kCheckpointSecondsVariable);
  if (v == nullptr) return 600.0;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  if (*v == '\0' || *end != '\0' || !(s >= 0.0 && s <= 1e9))
    throw InputError(std::string(kCheckpointSecondsVariable) + "='" + v +
                     "': allowed is a number of seconds, 0 <= seconds <= 1e9 (unset: 600)");
  return s;
}

ShearSpec steady_shear_spec(double strain, std::size_t bins) {
  ShearSpec spec;
  spec.strain = strain;
  spec.discard = 0.25 * spec.strain;
  spec.bins = bins;
  return spec;
}

void run_prepare_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& p = task["params"];
  const json& c = p["cell"];
  WallCellSpec spec;
  spec.flowing = c["N"].get<std::size_t>();
  spec.length = c["L"].get<double>();
  spec.wall_thickness = c["W"].get<double>();
  spec.diameters = DiameterDistribution::parse(c["diameters"].get<std::string>(), "cell.diameters");
  spec.packing_fraction = c["initial_phi"].get<double>();
  spec.seed = c["seed"].get<std::uint64_t>();
  const Material m = material_from_json(p["material"], "material");
  // (the key is written only for bulk walls: deposit-wall tasks keep their identity)
  const WallModel walls = c.contains("walls")
                              ? parse_wall_model(c["walls"].get<std::string>(), "cell.walls")
                              : WallModel::kDeposit;
  PrepareSpec prep;
  prep.pressure = p["P_e"].get<double>();
  prep.strain = p["strain"].get<double>();
  prep.wall_speed_limit = p["wall_speed_limit"].get<double>();
  if (p.contains("target_phi_G")) {
    prep.target_phi = p["target_phi_G"].get<double>();
    prep.phi_tolerance = p["phi_G_tolerance"].get<double>();
    prep.gap_speed = p["gap_speed"].get<double>();
  }
  prep.progress = progress_file(dir, fs);
  prep.checkpoint_seconds = steady_checkpoint_seconds();
  // Resume from the last checkpoint (the stage's state and its progress), or start anew.
  PrepareProgress resume;
  Configuration state;
  const std::optional<Checkpoint> cp =
      read_checkpoint(dir, fs, {"state", "progress"}, [&](const Checkpoint& c) {
        state = parse_configuration(c.files.at("state"),
                                    dir + "/" + c.info["state"].get<std::string>());
        resume = parse_prepare_progress(c.files.at("progress"),
                                        dir + "/" + c.info["progress"].get<std::string>());
      });
  const auto checkpoint = [&](const Simulation& sim, const PrepareProgress& at) {
    // (stage, compression steps, aims, steps of the aim) names one point of the run.
    const std::string name = "checkpoint-s" + std::to_string(at.stage) + "-" +
                             std::to_string(at.run.steps_done) + "-" + std::to_string(at.run.aims) +
                             "-" + std::to_string(at.run.aim_done);
    write_checkpoint(dir, fs, {{"stage", at.stage}, {"steps_done", at.run.steps_done}},
                     {{"state", name + ".gfc", format_configuration(sim.configuration())},
                      {"progress", name + "-progress.json", format_prepare_progress(at)}});
  };
  const PreparedCell prepared = prepare_wall_cell(spec, m, prep, walls, {}, checkpoint,
                                                  cp ? &resume : nullptr, cp ? &state : nullptr);
  fs.write_atomic(dir + "/state.gfc", format_configuration(prepared.config));
  const json& summary = prepared.summary;
  write_result(dir, "summary.json", summary, fs);
}

void run_steady_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& p = task["params"];
  // Resume from the last checkpoint (the state, the samples so far), or start from the
  // input's final state.
  ShearProgress resume;
  Configuration start;
  const std::optional<Checkpoint> cp =
      read_checkpoint(dir, fs, {"state", "series"}, [&](const Checkpoint& c) {
        start = parse_configuration(c.files.at("state"),
                                    dir + "/" + c.info["state"].get<std::string>());
        resume.series = parse_steady_series(c.files.at("series"),
                                            dir + "/" + c.info["series"].get<std::string>());
        resume.steps_done = c.info.at("steps_done").get<std::uint64_t>();
        resume.stepping_seconds = c.info.at("stepping_seconds").get<double>();
        resume.rebuilds = c.info.at("rebuilds").get<std::uint64_t>();
      });
  if (!cp) {
    resume = ShearProgress{};
    start = input_state(task, fs);
  }
  const Material m = stored_material(start, Material{});
  Simulation sim(std::move(start), ContactModel::make(m));
  sim.set_wall_speed(0.5 * p["shear_rate"].get<double>() * sim.cell().flow_height());
  ShearSpec spec = steady_shear_spec(p["strain"].get<double>(), p["bins"].get<std::size_t>());
  spec.progress = progress_file(dir, fs);
  spec.resume = cp ? &resume : nullptr;
  spec.checkpoint_seconds = steady_checkpoint_seconds();
  spec.checkpoint = [&](const ShearProgress& at) {
    const std::string name = "checkpoint-" + std::to_string(at.steps_done);
    write_checkpoint(dir, fs,
                     {{"steps_done", at.steps_done},
                      {"stepping_seconds", at.stepping_seconds},
                      {"rebuilds", at.rebuilds}},
                     {{"state", name + ".gfc", format_configuration(sim.configuration())},
                      {"series", name + "-series.txt", format_steady_series(at.series)}});
  };
  const json result = run_shear(sim, spec);
  fs.write_atomic(dir + "/state.gfc", format_configuration(sim.configuration()));
  write_result(dir, "shear.json", result, fs);
}

void run_reversal_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& p = task["params"];
  const std::size_t cycles = p["cycles"].get<std::size_t>();
  const std::size_t first_cycle = p["first_cycle"].get<std::size_t>();
  // Resume from the last checkpoint, or start from the input's final state.
  std::size_t done = 0;
  std::string rows = kSampleHeader;
  Configuration start;
  const std::optional<Checkpoint> cp =
      read_checkpoint(dir, fs, {"state", "samples"}, [&](const Checkpoint& c) {
        start = parse_configuration(c.files.at("state"),
                                    dir + "/" + c.info["state"].get<std::string>());
        done = c.info.at("cycles_done").get<std::size_t>();
        if (done > cycles) throw InputError("it claims more cycles than the chunk has");
      });
  const bool resumed = cp.has_value();
  if (resumed)
    rows = cp->files.at("samples");
  else
    done = 0;
  if (!resumed) {
    start = input_state(task, fs);
    const std::uint64_t seed = p["replica_seed"].get<std::uint64_t>();
    // An independent replica: a tiny perturbation of the steady state.
    if (seed != 0) perturb_velocities(start, seed, std::abs(start.walls.top_vx));
  }
  const Material m = stored_material(start, Material{});
  Simulation sim(std::move(start), ContactModel::make(m));
  if (done < cycles) {
    ReversalSpec spec;
    spec.half_period = p["half_period"].get<double>();
    spec.cycles = cycles - done;
    spec.times = p["times"].get<std::vector<double>>();
    spec.bins = p["bins"].get<std::size_t>();
    spec.first_half = 2 * (first_cycle + done);
    spec.sample = [&](const ReversalSample& s) { rows += sample_rows(s, sim.cell().centre_y()); };
    auto progress = progress_file(dir, fs);
    spec.progress = [&, progress](double f) {
      progress((static_cast<double>(done) + f * static_cast<double>(cycles - done)) /
               static_cast<double>(cycles));
    };
    const std::size_t resumed_at = done;
    spec.cycle_done = [&](std::size_t k) {
      const std::size_t total = resumed_at + k;
      write_checkpoint(dir, fs, {{"cycles_done", total}},
                       {{"state", "checkpoint-" + std::to_string(total) + ".gfc",
                         format_configuration(sim.configuration())},
                        {"samples", "samples-" + std::to_string(total) + ".csv", rows}});
    };
    run_reversals(sim, spec);
  }
  fs.write_atomic(dir + "/samples.csv", rows);
  fs.write_atomic(dir + "/state.gfc", format_configuration(sim.configuration()));
  const json summary = {{"cycles", cycles},
                        {"first_cycle", first_cycle},
                        {"steps", sim.steps()},
                        {"time", sim.time()}};
  fs.write_atomic(dir + "/summary.json", summary.dump(2) + "\n");
}

void run_task(const std::string& partial_dir, FileSystem& fs) {
  const json task = json::parse(fs.read(partial_dir + "/task.json"));
  const std::string kind = task["kind"].get<std::string>();
  // A file a killed run was writing (an atomic write's temporary) goes before anything else,
  // so that none can travel into the finished directory.
  for (const std::string& name : fs.list(partial_dir))
    if (name.find(".tmp.") != std::string::npos) fs.remove_all(partial_dir + "/" + name);
  const TaskKind* found = nullptr;
  try {
    found = &task_kind(kind);
  } catch (const InputError& e) {
    throw InputError(partial_dir + "/task.json: " + e.what());
  }
  const TaskKind& k = *found;
  if (!k.fresh_dir.empty()) fs.remove_all(partial_dir + "/" + std::string(k.fresh_dir));
  const std::string start = now_iso8601();
  const auto t0 = std::chrono::steady_clock::now();
  task_cpu = {0.0, process_cpu_seconds()};  // (a checkpoint read by the task adds its own)
  k.run(task, partial_dir, fs);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json record = make_record(task, k.outputs, partial_dir, fs, start, seconds, task_cpu.now());
  // Checkpoints are no longer needed once the outputs are complete.
  remove_checkpoints(partial_dir, fs);
  fs.write_atomic(partial_dir + "/record.json", record.dump(2) + "\n");
  const std::string work = task["work"].get<std::string>();
  fs.make_dirs(work + "/tasks");
  fs.rename(partial_dir, work + "/tasks/" + task["dir"].get<std::string>());
}

}  // namespace granflow::workflow
