#pragma once
/// \file crosscheck_task.hpp
/// The crosscheck task: one part of the stiff-limit cross-check (eddm/crosscheck.hpp) from a
/// manifest's /crosscheck section. Writes part.json (crosscheck::run_crosscheck_part's result) and
/// part.md (that part's Markdown). A part runs as one piece without checkpoints (minutes):
/// a kill loses that part only.
#include <nlohmann/json.hpp>
#include <string>

#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// The task parameters of part \a part from a validated /crosscheck section, in the units of
/// docs/manifest.md, with \a seed (the study's seed itself, as `granflow crosscheck --seed`).
nlohmann::json crosscheck_params(int part, const nlohmann::json& section, std::uint64_t seed);

/// Rough cost of a part in particle-steps of the soft engine (for make -n): each rung's
/// steps at the time step t_c / 25 of its stiffness, with a hard-disk wall pressure of ~30
/// m_p gamma_w^2 guessed for the sheared cell (the hard runs are cheap beside the stiff soft
/// rungs).
double crosscheck_cost(const nlohmann::json& params);

void run_crosscheck_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);

/// The report section of the cross-check: every part's tables and the conclusion line.
std::string crosscheck_report_section(const nlohmann::json& parts);

}  // namespace granflow::workflow
