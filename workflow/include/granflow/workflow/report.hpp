#pragma once
/// \file report.hpp
/// The report task of a study (inputs: every cell's fit, aggregates and steady states):
/// report.md and report.html with the manifest summary and provenance, tables (also as CSV
/// and LaTeX booktabs files), and figures like the paper's (gnuplot, SVG and PNG; the report
/// says so when gnuplot is missing). Written in the task directory, then published to
/// reports/<study>/: copied aside, the old one renamed away, the new one renamed into place.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/analysis/scaling.hpp"
#include "granflow/analysis/steady_fits.hpp"
#include "granflow/workflow/fits_document.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

void run_report_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);

/// Publishes the report built in \a built to \a target (reports/<study>): copied aside,
/// then renamed into place, so a reader sees the old report or the new one.
void publish_report(const std::string& built, const std::string& target, FileSystem& fs);
/// True when \a target holds the report.md and report.html of \a built, byte for byte.
bool report_published(const std::string& built, const std::string& target, const FileSystem& fs);

/// The paper's values, for the tables (H1 or H2): mu1, mu2, I0, phi_star, m, phi_star_G.
nlohmann::json paper_values(const std::string& cell);

/// The steady laws over the pooled state points of several cells (the report's joint
/// section): one mu(I) for all, and phi_c(I_c) with a phi* of each cell's own and one m for
/// all (the paper's two heights: phi* 0.813 and 0.818, m = 0.28). Each point is selected for
/// each law as its own cell's fit selected it (its phi_G range, loose points in mu(I)).
struct PooledSteadyLaws {
  analysis::MuOfIFit mu_of_i;
  analysis::CommonSlopePackingFit phi_of_i;  ///< phi_max in the order of the cells
};
PooledSteadyLaws pooled_steady_laws(const std::vector<const FitsDocument*>& cells);
/// chi(kappa) fitted to the first-phase points of several cells' fits (each fit task
/// directory's collapse.csv), pooled.
analysis::NonlocalCollapse pooled_collapse_fit(const std::vector<std::string>& fit_dirs,
                                               const FileSystem& fs);

}  // namespace granflow::workflow
