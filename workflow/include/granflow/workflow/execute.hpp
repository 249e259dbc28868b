#pragma once
/// \file execute.hpp
/// Runs one task in this process: what `granflow task DIR` does, and what both executors
/// launch. The task reads <partial>/task.json and its inputs' outputs, writes its own
/// outputs into the partial directory (reversal chunks checkpoint there after every cycle,
/// steady runs every GRANFLOW_CHECKPOINT_SECONDS of wall time, and both resume from the last
/// checkpoint), then writes record.json and renames the partial
/// directory to work/<study>/tasks/<dir> in one step.
#include <cstddef>
#include <string>

#include "granflow/engine/protocols.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// Runs the task in \a partial_dir. Throws InputError / RunError on failure; the partial
/// directory (with its log and checkpoints) stays for the next attempt.
void run_task(const std::string& partial_dir, FileSystem& fs);

/// The steady shear of a steady task: \a strain at the default sampling, the first quarter
/// discarded, \a bins y-bins. The manifest checks it against each state point's time step.
ShearSpec steady_shear_spec(double strain, std::size_t bins);

/// The environment variable that sets the wall time between two checkpoints of a steady
/// or prepare task, in seconds (default 600; 0 checkpoints at every chance, every 1000 steps). What
/// a kill can lose; results do not depend on it.
inline constexpr const char* kCheckpointSecondsVariable = "GRANFLOW_CHECKPOINT_SECONDS";
/// Its value, 600 if it is unset; InputError naming it and what is allowed if it is not a
/// number of seconds in [0, 1e9].
double steady_checkpoint_seconds();

}  // namespace granflow::workflow
