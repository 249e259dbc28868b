#pragma once
/// \file fit_task.hpp
/// The fit task of a cell (inputs: the aggregates of its state points): steady mu(I),
/// phi_c(I_c), phi_G(I_G); per state point Delta mu(t), kappa(t), the maximum of phi_c,
/// tau_1 and tau_2 with a bootstrap over half periods; across state points the tau laws and
/// the non-local collapse. Writes fits.json (values, errors, statuses) and series.csv.
#include <nlohmann/json.hpp>
#include <string>

#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

void run_fit_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);

}  // namespace granflow::workflow
