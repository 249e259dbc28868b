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

std::optional<FitStatus> fit_status_from_string(std::string_view name) {
  for (FitStatus s : {FitStatus::kOk, FitStatus::kExactlyDetermined, FitStatus::kTooFewPoints,
                      FitStatus::kInvalidInput, FitStatus::kDegenerate, FitStatus::kNotConverged,
                      FitStatus::kNoMaximum, FitStatus::kNotDecaying, FitStatus::kNotExponential,
                      FitStatus::kIllPosed})
    if (name == to_string(s)) return s;
  return std::nullopt;
}

}  // namespace granflow::analysis
