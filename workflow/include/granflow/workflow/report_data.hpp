#pragma once
/// \file report_data.hpp
/// The report's tidy data (reports/<study>/data/, docs/report.md): numbers only, one row per
/// cell x state point (state_points.csv) and per cell x state point x time (series.csv),
/// every axis a column of its own (variant, cell, N, L, W, walls, P_e, target phi_G, the
/// material), every quantity a value column and a `_sem` column; and fits.json, the fitted
/// parameters of every cell as {value, error, status}. For pandas without regular
/// expressions: `pd.read_csv("data/state_points.csv")`.
#include <string>
#include <vector>

#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// The directory of the \a index-th input of \a kind of the finished task in \a dir (read
/// from its task.json); RunError if it has none.
std::string input_dir_at(const std::string& work, const std::string& dir, const std::string& kind,
                         std::size_t index, const FileSystem& fs);

/// Writes state_points.csv, series.csv and fits.json into \a out_dir from the finished fit
/// tasks in \a fit_dirs (and, through their task.json inputs, the aggregates, steady runs
/// and preparations behind every state point).
void write_tidy_data(const std::vector<std::string>& fit_dirs, const std::string& work,
                     const std::string& out_dir, FileSystem& fs);

}  // namespace granflow::workflow
