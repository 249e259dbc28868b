#pragma once
/// \file graph.hpp
/// The task graph of a study: prepare(cell, P_e) -> steady -> reversal chunks (chained within
/// a replica) -> aggregate(cell, P_e) -> ... . A task's identity is the SHA-256 of a canonical JSON
/// form of everything that determines its output: its kind, its parameters, its inputs' identities
/// and the engine version. Fields that cannot change a result (titles, report options) are
/// not in any simulation task's parameters.
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/workflow/manifest.hpp"

namespace granflow::workflow {

struct Task {
  std::string kind;                 ///< one of task_kinds() (task_kinds.hpp)
  std::string label;                ///< readable name, e.g. H1/P_e=300/r0/c2
  nlohmann::json params;            ///< what determines the output besides the inputs
  std::vector<std::size_t> inputs;  ///< indices of the input tasks in the graph
  std::string id;                   ///< 64 hex digits
  double particle_steps = 0.0;      ///< cost estimate: flowing disks x steps
  /// Directory name under work/<study>/tasks/: kind-label-id12, readable and unique.
  std::string dir() const;
  /// The canonical JSON whose hash is the id (kind, params, input ids, engine version, the
  /// kind's revision and code identity).
  nlohmann::json identity(const std::vector<Task>& all) const;
};

struct TaskGraph {
  std::vector<Task> tasks;  ///< in dependency order: inputs come before their users
  /// The tasks for which `--accept-code` took a finished result of older code, by index:
  /// the code identity of that result ("none" for one from before code identities).
  std::map<std::size_t, std::string> accepted_code;
  /// An unfinished task's checkpoint of older code that `--accept-code` lets a task resume
  /// from: that task's partial directory (its name under partial/) and code identity.
  struct OlderCheckpoint {
    std::string dir, code;
  };
  /// The tasks that resume from one, by index (none of them has a finished result, of its
  /// own or of older code, nor a checkpoint of its own). `make` moves the directory to the
  /// task's own before anything runs (adopt_accepted_checkpoints).
  std::map<std::size_t, OlderCheckpoint> accepted_checkpoint;
  /// Index of the task with this id or directory name or label; tasks.size() if none.
  std::size_t find(const std::string& name) const;
  /// Index of the study's report task; tasks.size() if none. (Not find(study name): a study
  /// named like one of its cells shares its label with that cell's fit task.)
  std::size_t report() const;
};

/// The engine version that enters every identity; bump when results change.
std::string engine_version();

/// The revision of the code of one task kind (task_kinds.hpp); part of every task identity
/// beside the engine version, so a code change that alters one kind's outputs reruns just
/// those tasks.
int task_revision(const std::string& kind);

/// Builds the graph of a study and computes the identities.
TaskGraph build_graph(const Study& study);

/// Seeds derived from the master seed and a purpose, stable under reordering of the manifest.
std::uint64_t derived_seed(std::uint64_t master, const std::string& purpose);

}  // namespace granflow::workflow
