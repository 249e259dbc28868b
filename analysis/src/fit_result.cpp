#include "granflow/analysis/fit_result.hpp"

namespace granflow::analysis {

const char* to_string(FitStatus status) {
  switch (status) {
    case FitStatus::kOk:
      return "ok";
    case FitStatus::kExactlyDetermined:
      return "exactly determined";
    case FitStatus::kTooFewPoints:
      return "too few points";
    case FitStatus::kInvalidInput:
      return "invalid input";
    case FitStatus::kDegenerate:
      return "degenerate design";
    case FitStatus::kNotConverged:
      return "not converged";
    case FitStatus::kNoMaximum:
      return "no maximum";
    case FitStatus::kNotDecaying:
      return "not decaying";
    case FitStatus::kNotExponential:
      return "not exponential";
    case FitStatus::kIllPosed:
      return "ill-posed";
  }
  return "unknown";
}

}  // namespace granflow::analysis
