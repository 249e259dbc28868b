#pragma once
// The task kinds that run the soft engine, and the aggregate of their outputs (execute.cpp);
// the table of kinds (task_kinds.cpp) calls them.
#include <nlohmann/json.hpp>
#include <string>

#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

void run_prepare_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);
void run_steady_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);
void run_reversal_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);
void run_aggregate_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);

}  // namespace granflow::workflow
