// granflow convert: configurations between the granflow format, LAMMPS data files and
// snapshots for OVITO / ParaView.
#include <iostream>

#include "cli.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/lammps_io.hpp"
#include "granflow/geometry/snapshot_io.hpp"

namespace granflow::cli {
namespace {

/// Format from a file name's ending when not given: .gfc -> granflow, .data/.lmp -> lammps,
/// .dump, .vtk; any other ending is refused (naming the option that would say it).
std::string guess_format(const std::string& path, const char* option, bool output) {
  auto ends = [&](const char* s) {
    const std::string e(s);
    return path.size() >= e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".gfc")) return "granflow";
  if (ends(".data") || ends(".lmp")) return "lammps";
  if (output && ends(".dump")) return "dump";
  if (output && ends(".vtk")) return "vtk";
  throw InputError("'" + path + "': the format is not known from its name; give " + option +
                   (output ? " (granflow, lammps, dump, vtk)" : " (granflow, lammps)") +
                   " or name it .gfc, .data or .lmp" + (output ? ", .dump, .vtk" : ""));
}

LammpsTypes types_from(const po::variables_map& vm) {
  LammpsTypes t;
  const auto v = vm["lammps-types"].as<std::vector<int>>();
  if (v.size() != 3)
    throw InputError("--lammps-types takes three types: flowing bottom-wall top-wall");
  t.flowing = v[0];
  t.bottom_wall = v[1];
  t.top_wall = v[2];
  check_lammps_types(t);
  return t;
}

}  // namespace

Configuration load_any(const std::string& path, const std::string& format,
                       const LammpsTypes& types) {
  if (format == "granflow") return load_configuration(path);
  if (format == "lammps") return load_lammps_data(path, types);
  throw InputError("--format: '" + format + "' is not an input format; allowed: granflow, lammps");
}

int cmd_convert(const std::vector<std::string>& args) {
  po::options_description o("granflow convert");
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("input", po::value<std::string>()->required(), "input file")
    ("output", po::value<std::string>()->required(), "output file")
    ("from", po::value<std::string>(), "input format: granflow | lammps [from the name: .gfc, .data/.lmp]")
    ("to", po::value<std::string>(), "output format: granflow | lammps | dump | vtk [from the name: .gfc, .data/.lmp, .dump, .vtk]")
    ("lammps-types", po::value<std::vector<int>>()->multitoken()->default_value({1, 2, 3}, "1 2 3"),
     "LAMMPS atom types of flowing, bottom-wall and top-wall disks");
  // clang-format on
  po::positional_options_description pos;
  pos.add("input", 1).add("output", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(o).positional(pos).run(), vm);
    if (vm.count("help")) {
      std::cout
          << "Usage: granflow convert INPUT OUTPUT [--from granflow|lammps]\n"
             "       [--to granflow|lammps|dump|vtk] [--lammps-types F B T]\n\n"
             "LAMMPS data files are atom_style sphere with a Velocities section; LAMMPS ids are\n"
             "granflow ids + 1. Dumps (LAMMPS text dump) open in OVITO, VTK (legacy POLYDATA with\n"
             "radius) in ParaView. A LAMMPS input must give the disks their disk inertia\n"
             "(fix nve/sphere disc): the data file cannot.\n\n"
          << o << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw InputError(std::string(e.what()) + " (see --help)");
  }
  const std::string in = vm["input"].as<std::string>(), out = vm["output"].as<std::string>();
  const std::string from =
      vm.count("from") ? vm["from"].as<std::string>() : guess_format(in, "--from", false);
  const std::string to =
      vm.count("to") ? vm["to"].as<std::string>() : guess_format(out, "--to", true);
  const LammpsTypes types = types_from(vm);
  const Configuration config = load_any(in, from, types);
  if (to == "granflow")
    save_configuration(config, out);
  else if (to == "lammps")
    save_lammps_data(config, out, types);
  else if (to == "dump")
    write_file_atomic(out, format_lammps_dump(config, types, config.step));
  else if (to == "vtk")
    write_file_atomic(out, format_vtk(config));
  else
    throw InputError("--to: '" + to +
                     "' is not an output format; allowed: granflow, lammps, dump, vtk");
  std::cerr << "granflow convert: " << config.particles.size() << " disks, " << from << " -> " << to
            << ": " << out << "\n";
  return 0;
}

}  // namespace granflow::cli
