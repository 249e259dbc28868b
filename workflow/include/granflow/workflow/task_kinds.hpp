#pragma once
/// \file task_kinds.hpp
/// The one table of task kinds: for each, its outputs (the files its record hashes), the
/// function that runs it, how the cost model prices it, the key of a Slurm profile's time
/// table, and the revision of its code that enters every identity. Everything that needs to
/// know about a kind (graph.cpp's identities, execute.cpp's dispatch, the cost model,
/// the Slurm profile and job scripts (slurm_profile.cpp, slurm.cpp), `granflow validate`'s
/// counts) reads it here.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "granflow/workflow/system.hpp"

namespace granflow::build {

/// The code identity of a task kind: the SHA-256 of the sources its results depend on
/// (their paths and contents), computed at every build by cmake/code_identity.cmake from
/// the lists in workflow/CMakeLists.txt; "" for a kind it does not know. Part of every
/// task identity, so a code change reruns exactly the tasks of the kinds it touches
/// (`make --accept-code` keeps results of older code instead).
std::string_view code_identity(std::string_view kind);

}  // namespace granflow::build

namespace granflow::workflow {

struct TaskKind {
  std::string_view name;             ///< prepare | steady | reversal | aggregate | ...
  std::vector<std::string> outputs;  ///< the files its record hashes
  /// Runs a task of this kind: reads task.json's parameters and its inputs' outputs, writes
  /// the outputs into \a dir (the partial directory).
  void (*run)(const nlohmann::json& task, const std::string& dir, FileSystem& fs);
  /// True if its tasks step a simulation (the cross-check steps the soft engine): the cost
  /// model prices them by particle-steps at the kind's recorded speed, else by the kind's
  /// mean recorded seconds.
  bool steps;
  /// The key of a Slurm profile's `time` object for this kind ("default" for the rest).
  std::string_view slurm_time_key;
  /// Raised whenever a change of the code alters what the kind's tasks write, so a study
  /// made with the older code reruns exactly those tasks (and what depends on them).
  int revision;
  /// A subdirectory of the outputs written afresh at every attempt ("" for none): a resumed
  /// task keeps none of its files from the attempt before.
  std::string_view fresh_dir;
  std::string_view summary;  ///< one line for `granflow validate`, help and errors
  /// The outputs only its readers need (Snakemake's temp()): `clean --intermediates` removes
  /// them once every reader is finished. Not what the report reads itself (the steady
  /// configuration it draws) nor a summary.
  std::vector<std::string> intermediates = {};
};

/// Every kind, in the order a study runs them.
const std::vector<TaskKind>& task_kinds();

/// The kind named \a name; throws InputError naming it and the kinds there are.
const TaskKind& task_kind(std::string_view name);
/// The kind named \a name, or nullptr (a record of another granflow, say).
const TaskKind* find_task_kind(std::string_view name);
/// "prepare, steady, ...": the kinds in table order, for messages.
std::string task_kind_names();

/// The Slurm profile's `time` keys: the kinds with their own (the long simulation kinds)
/// and "default" (every other kind).
std::vector<std::string> slurm_time_keys();

}  // namespace granflow::workflow
