#pragma once
// The parts of the report task (report.cpp): its tables (report_tables.cpp) and figures
// (report_figures.cpp), all read from the typed fit documents (fits_document.hpp).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/analysis/fit_result.hpp"
#include "granflow/workflow/fits_document.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// A table kept as rows of cells, written as Markdown, CSV and LaTeX (booktabs).
struct ReportTable {
  std::string name, caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string markdown() const;
  std::string csv() const;
  std::string latex() const;
};

/// "0.277 ± 0.004" (digits + 1 significant digits, the error to two), the value alone when
/// its error is NaN, \a missing when the value is NaN.
std::string pm(const analysis::Estimate& e, int digits = 3, const std::string& missing = "—");
/// pm of the estimate when its fit is usable, else "not fitted: <status>".
std::string fit_cell(const analysis::FitQuality& fit, const analysis::Estimate& e);
/// A number for gnuplot scripts and captions (%.9g; "NaN" when not finite).
std::string num(double v);

/// The tables of one cell: steady state per state point, the steady fits beside the
/// paper's \a paper values, the relaxations, the laws and the collapse.
std::vector<ReportTable> cell_tables(const FitsDocument& fits, const nlohmann::json& paper);
/// With variants: per cell, every observable of every variant beside the default's.
std::vector<ReportTable> sensitivity_tables(const std::vector<FitsDocument>& all);
/// With variants: per cell, one line per variant naming what it sets (from the manifest's
/// \a variants) and the observables of the sensitivity table it shifts by more than two
/// combined errors, largest first, and how many agree within two. Markdown; "" without
/// variants.
std::string sensitivity_summary(const std::vector<FitsDocument>& all,
                                const nlohmann::json& variants);
/// `/report/ladder` (variants ordered along one parameter, softest first, e.g. the stiffness
/// ladder): per cell, a table of every observable of the sensitivity table on every rung,
/// each beside the reference (the last rung that measures it) in combined errors, and the
/// verdict: the lowest rung from which every rung up the ladder agrees with the reference
/// within two combined errors on the reversal observables (tau_1, tau_2, m, phi*_G; the
/// steady ones are listed beside). Markdown (its tables appended to \a tables); "" when
/// \a ladder is empty.
std::string ladder_section(const std::vector<FitsDocument>& all,
                           const std::vector<std::string>& ladder,
                           std::vector<ReportTable>& tables);
/// Every number and claim of the paper (data/paper-reference.json, cell \a ref_cell)
/// beside granflow's value for \a cell and a verdict.
ReportTable fidelity_table(const FitsDocument& fits, const std::string& cell,
                           const std::string& ref_cell);

/// (v - ref) / sqrt(e_v^2 + e_ref^2): how far \a v lies from \a ref in their combined errors,
/// signed; NaN when either value or error is missing.
double shift_in_errors(const analysis::Estimate& v, const analysis::Estimate& ref);

/// How far \a value +- \a error lies from the paper's \a paper, in granflow's errors (the
/// paper gives none): "agrees within 2 sigma (x sigma)", "differs by x sigma", "not measured"
/// (value not finite) or "measured, no error to judge by".
std::string verdict(double value, double error, double paper);

/// True when gnuplot is on the PATH.
bool have_gnuplot();
/// The Markdown of figure \a file (figures/<file>.svg) under its caption, which is also its
/// alt text.
std::string figure_markdown(const std::string& file, const std::string& caption,
                            const std::string& extension = "svg");
/// A gnuplot panel that says \a what in its middle instead of plotting (gnuplot stops on a
/// plot without a single defined point).
std::string placeholder_plot(const std::string& what);
/// Runs a gnuplot script (\a body, after the terminal and output lines) once for SVG and
/// once for PNG into \a dir/figures/\a name.{svg,png}, the scripts beside them; false if
/// gnuplot failed. \a width, \a height: the SVG's size in pixels (the PNG 1.25 times it).
/// \a png_only: PNG alone, for pictures of many shapes (gnuplot's SVG draws every disk of
/// a cell as two polygons of ~100 vertices: 3.5 MB for 970 disks, against 0.4 MB of PNG).
bool plot_figure(const std::string& dir, const std::string& name, const std::string& body,
                 FileSystem& fs, int width, int height, bool png_only = false);
/// With two or more cells (of the default variant, with reversals): the table joint_cells
/// (each cell's steady laws, collapse and tau laws beside the fits over the pooled state
/// points, and for two cells how far apart they lie in sigma), appended to \a tables, and
/// with \a figures fig. 5, fig. 4c and the steady laws of all cells on common axes (read from
/// the cells' figure data, so after cell_figures). Returns the section's Markdown, "" for
/// fewer than two cells. \a fit_dirs: the fit task directory of each of \a all. Without
/// \a with_paper (paper_reference "none") no paper value: no fidelity_cells, no paper curve.
std::string joint_cells_section(const std::vector<FitsDocument>& all,
                                const std::vector<std::string>& fit_dirs, const std::string& out,
                                bool figures, bool with_paper, FileSystem& fs,
                                std::vector<ReportTable>& tables);
/// The figures of one cell (fit task directory \a fdir), like the paper's figs 1a, 2, 3, 4
/// and 5, written under \a out/figures; returns their Markdown.
std::string cell_figures(const std::string& out, const std::string& work, const std::string& fdir,
                         const FitsDocument& fits, const nlohmann::json& paper, FileSystem& fs);

}  // namespace granflow::workflow
