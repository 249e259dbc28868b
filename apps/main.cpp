// granflow: the command line. Each subcommand lives in its own cmd_*.cpp.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/version.hpp"
#include "granflow/workflow/build_info.hpp"

namespace {

const char* kUsage =
    R"(granflow — soft-contact DEM of sheared 2D granular packings, and its pipeline.

Usage: granflow COMMAND [OPTIONS]     (granflow COMMAND --help for each command)

Commands:
  prepare   build a cell between rough walls and compress it under an imposed wall stress
            P_e while shearing; save the configuration; print a JSON summary
  shear     shear a configuration at constant volume; print time-averaged wall and central
            stresses, packing fractions, inertial numbers and profiles as JSON
  convert   convert configurations between the granflow format, LAMMPS data files, and
            snapshots for OVITO / ParaView (LAMMPS dump, legacy VTK)
  bench     benchmarks: `granflow bench engine` (particle-steps per second), `bench eddm`
  hard-gas  event-driven hard disks in a periodic box: Z, collision rate, cooling trace
  crosscheck  the soft engine in the stiff limit against event-driven hard disks (gas)
  make      run a study's manifest: the tasks that are not up to date, in parallel (-j)
  status    which tasks of a study are up to date, and why not
  validate  check a manifest (exit 2 naming the key on error)
  clean     remove a study's work directory
  task      run one task of a study (what make's executors launch)
  report    regenerate a study's report from its finished tasks (no simulation)

Units: lengths in the mean diameter d, masses in the mean grain mass m_p, times in
1/gamma_w (the imposed wall shear rate); see docs/units.md.
Exit codes: 0 success, 2 bad input (the message names the option or file), 3 a run
stopped by a guard (overlap, NaN, a grain leaving the cell; the message names the step).)";

}  // namespace

int main(int argc, char** argv) {
  // Everything in the try: no exception leaves main (the --version block reads JSON too).
  std::string who = "granflow";
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      std::cout << kUsage << "\n";
      return args.empty() ? 2 : 0;
    }
    if (args[0] == "--version") {
      // The first line is the version alone; then what bit-identity depends on (the same
      // document as every task record's "build").
      const auto build = granflow::workflow::build_info();
      std::cout << "granflow " << granflow::kVersion << "\n";
      std::string dirty = build["git_dirty"].is_boolean()
                              ? (build["git_dirty"].get<bool>() ? " (uncommitted changes)" : "")
                              : " (changes unknown)";
      std::cout << "git revision: " << build["git_revision"].get<std::string>() << dirty << "\n"
                << "compiler: " << build["compiler"].get<std::string>() << ", "
                << build["build_type"].get<std::string>() << " "
                << build["flags"].get<std::string>() << "\n";
      for (const auto& [name, v] : build["libraries"].items())
        std::cout << name << ": " << v.get<std::string>() << "\n";
      return 0;
    }
    const std::string command = args[0];
    who += " " + command;
    args.erase(args.begin());
    // One table for the dispatch and for the message that lists the commands.
    using Command = int (*)(const std::vector<std::string>&);
    const std::pair<const char*, Command> commands[] = {
        {"prepare", granflow::cli::cmd_prepare},   {"shear", granflow::cli::cmd_shear},
        {"convert", granflow::cli::cmd_convert},   {"bench", granflow::cli::cmd_bench},
        {"hard-gas", granflow::cli::cmd_hard_gas}, {"crosscheck", granflow::cli::cmd_crosscheck},
        {"make", granflow::cli::cmd_make},         {"status", granflow::cli::cmd_status},
        {"clean", granflow::cli::cmd_clean},       {"validate", granflow::cli::cmd_validate},
        {"task", granflow::cli::cmd_task},         {"report", granflow::cli::cmd_report}};
    std::string names;
    for (const auto& [name, run] : commands) {
      if (command == name) return run(args);
      names += (names.empty() ? "" : ", ") + std::string(name);
    }
    std::cerr << "granflow: unknown command '" << command << "'; allowed: " << names
              << " (granflow --help)\n";
    return 2;
  } catch (const granflow::InputError& e) {
    std::cerr << who << ": error: " << e.what() << "\n";
    return 2;
  } catch (const granflow::RunError& e) {
    std::cerr << who << ": run stopped: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {  // a bug, or a file that passed validation but is damaged
    std::cerr << who << ": internal error: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << who << ": internal error: an exception of unknown type\n";
    return 1;
  }
}
