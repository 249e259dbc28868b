#pragma once
// The task kinds that run the soft engine (execute.cpp); the table of kinds (task_kinds.cpp)
// calls them. The aggregate of their outputs is aggregate.hpp's.
#include <nlohmann/json.hpp>
#include <string>

#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

void run_prepare_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);
void run_steady_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);
void run_reversal_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);

}  // namespace granflow::workflow
