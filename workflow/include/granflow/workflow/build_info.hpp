#pragma once
/// \file
/// What bit-identical results depend on besides the manifest and the seed: the source
/// revision, the compiler and its flags, and the libraries' versions. Written into every
/// task record (`record.json`, key "build"), the report's provenance section and
/// `granflow --version`. Not part of a task's identity: a rebuild with the same engine
/// version does not redo finished tasks, and the records say which build ran each one.
#include <nlohmann/json.hpp>
#include <string>

namespace granflow::workflow {

/// {"version", "git_revision", "git_dirty" (true / false / "unknown"), "compiler",
///  "build_type", "flags", "libraries": {"GSL", "Boost", "nlohmann_json", "Eigen", "md4c"}}.
nlohmann::json build_info();

/// One line for people, "not recorded" for a record without one: "granflow 0.1.0, git
/// 7a2933e7e69a (uncommitted changes), GNU 12.2.0 Release -O3 -DNDEBUG ..., Boost 1.74.0,
/// Eigen 3.4.0, GSL 2.7.1, md4c 0.4.8, nlohmann_json 3.11.2".
std::string build_summary(const nlohmann::json& build);

}  // namespace granflow::workflow
