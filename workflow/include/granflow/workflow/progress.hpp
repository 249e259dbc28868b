#pragma once
#include <optional>
#include <string>
#include <utility>

#include "granflow/geometry/progress.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// The time left of a run that reports its fraction done, from the rate since the first
/// fraction it reported. A task resumed from a checkpoint starts at that checkpoint's
/// fraction: dividing the time since the resume by the whole fraction done would count the
/// part done before the interruption as done in no time (at 75 % after 312 s of a run
/// resumed at 70 %, 104 s left instead of 1560 s).
class Eta {
 public:
  /// One observation: seconds on any fixed clock and the fraction done (0..1). Returns the
  /// seconds left, or nothing while there has been no progress since the first observation.
  /// A fraction below the first one starts over from it: the reader saw a stale fraction
  /// (a progress file left by the interrupted run) before the resumed run rewrote it.
  std::optional<double> update(double seconds, double fraction);

 private:
  std::optional<std::pair<double, double>> first_;  ///< seconds, fraction
};

/// A task's progress reporter (execute.cpp): writes the fraction done to <dir>/progress at
/// most once a second (read by `make` and `status`) and a line with the ETA to the task's
/// log (stderr) once a minute. Outside the simulation kinds' code identity: how progress is
/// reported changes no result.
ProgressFn progress_file(const std::string& dir, FileSystem& fs);

/// The fraction in <dir>/progress; nothing when there is none yet or it does not parse.
std::optional<double> read_progress(const std::string& dir, const FileSystem& fs);

}  // namespace granflow::workflow
