#pragma once
/// \file cli.hpp
/// Shared pieces of the granflow command line: option groups, parsing, JSON output,
/// progress on a terminal.
#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/engine/material.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/lammps_io.hpp"

namespace granflow::cli {

namespace po = boost::program_options;

/// Parses \a args against \a options; prints help and returns false on --help.
/// Unknown options and bad values become InputError (exit code 2).
bool parse(const std::vector<std::string>& args, const po::options_description& options,
           po::variables_map& vm, const std::string& usage);

/// The material options shared by prepare and shear.
po::options_description material_options();
/// The material from the options; values not given come from \a base. \a pressure is the
/// stress the stiffness number refers to (0 if unknown). Names the option on bad input.
Material material_from(const po::variables_map& vm, const Material& base, double pressure);

/// Prints \a doc to stdout (indented) and writes it to \a path atomically if not empty.
void emit_json(const nlohmann::json& doc, const std::string& path);

/// A progress reporter: a line with percentage and ETA on stderr, rewritten in place when
/// it is a terminal, else one line every 30 s (a log).
ProgressFn terminal_progress(const std::string& label);

/// Loads a configuration in the named format (granflow | lammps); InputError names the path.
Configuration load_any(const std::string& path, const std::string& format,
                       const LammpsTypes& types = {});

int cmd_prepare(const std::vector<std::string>& args);
int cmd_shear(const std::vector<std::string>& args);
int cmd_bench(const std::vector<std::string>& args);
int cmd_convert(const std::vector<std::string>& args);
int cmd_hard_gas(const std::vector<std::string>& args);
int cmd_crosscheck(const std::vector<std::string>& args);
/// `granflow bench eddm` (bench_eddm.cpp): \a seconds of timed collisions per size.
int bench_eddm(bool json, double seconds);
int cmd_make(const std::vector<std::string>& args);
int cmd_status(const std::vector<std::string>& args);
int cmd_clean(const std::vector<std::string>& args);
int cmd_validate(const std::vector<std::string>& args);
int cmd_task(const std::vector<std::string>& args);
int cmd_report(const std::vector<std::string>& args);

}  // namespace granflow::cli
