// granflow prepare: build a wall cell, compress it under P_e while shearing, save it.
#include <cmath>
#include <iostream>

#include "cli.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"

namespace granflow::cli {

int cmd_prepare(const std::vector<std::string>& args) {
  po::options_description o("granflow prepare");
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("n", po::value<std::size_t>()->default_value(800, "800"), "N, number of flowing disks")
    ("length", po::value<double>()->default_value(45.0, "45"), "L, cell length (period in x), in d")
    ("height", po::value<double>(), "initial height H of the flowing region, in d (instead of --phi)")
    ("phi", po::value<double>()->default_value(0.45, "0.45"), "initial area fraction of the flowing disks (random placement: at most ~0.5)")
    ("wall-thickness", po::value<double>()->default_value(1.5, "1.5"), "W, thickness of each rough wall layer, in d")
    ("walls", po::value<std::string>()->default_value("bulk"), "wall model: bulk (cut from a sheared bulk packing; docs/model.md) | deposit (a row of touching disks on each face, a random deposit on it)")
    ("diameters", po::value<std::string>()->default_value("uniform:0.5:1.5"), "mono[:D] | uniform:LO:HI | binary:D1:D2:FRACTION, in d")
    ("seed", po::value<std::uint64_t>()->default_value(1, "1"), "random seed of the placement")
    ("pressure", po::value<double>()->default_value(100.0, "100"), "P_e, normal stress imposed on the top wall, in m_p gamma_w^2")
    ("strain", po::value<double>()->default_value(30.0, "30"), "shear strain of the preparation")
    ("shear-rate", po::value<double>()->default_value(1.0, "1"), "shear rate gamma_w during preparation (U_w = gamma_w H / 2)")
    ("wall-speed-limit", po::value<double>()->default_value(2.0, "2"), "cap on the compressing top wall's speed, in d gamma_w")
    ("skin", po::value<double>()->default_value(0.3, "0.3"), "Verlet skin, in d")
    ("save", po::value<std::string>()->required(), "output configuration (granflow format)")
    ("json", po::value<std::string>(), "also write the JSON summary to this file");
  // clang-format on
  o.add(material_options());
  po::variables_map vm;
  if (!parse(
          args, o, vm,
          "Usage: granflow prepare --save FILE [--n N] [--length L] [--height H | --phi PHI]\n"
          "       [--pressure P_e] [--kn K | --stiffness-number S] [material options] [--strain "
          "S]\n\n"
          "Builds N disks between two rough walls (periodic in x), compresses the cell under the\n"
          "wall stress P_e while shearing at gamma_w, then fixes the walls in y and saves it.\n"
          "Prints a JSON summary: H, phi_G, walls.P, walls.mu (last quarter), H_relative_drift."))
    return 0;
  WallCellSpec spec;
  spec.flowing = vm["n"].as<std::size_t>();
  spec.length = vm["length"].as<double>();
  if (vm.count("height")) spec.height = vm["height"].as<double>();
  spec.packing_fraction = vm["phi"].as<double>();
  spec.wall_thickness = vm["wall-thickness"].as<double>();
  spec.diameters = DiameterDistribution::parse(vm["diameters"].as<std::string>(), "--diameters");
  spec.seed = vm["seed"].as<std::uint64_t>();
  PrepareSpec prep;
  prep.pressure = vm["pressure"].as<double>();
  prep.strain = vm["strain"].as<double>();
  prep.shear_rate = vm["shear-rate"].as<double>();
  prep.wall_speed_limit = vm["wall-speed-limit"].as<double>();
  prep.validate();  // (prepare_rules: the ranges of the library and the manifest)
  const Material material = material_from(vm, Material{}, prep.pressure);
  SimulationOptions options;
  options.skin = vm["skin"].as<double>();

  const WallModel walls = parse_wall_model(vm["walls"].as<std::string>(), "--walls");
  prep.progress = terminal_progress("prepare");
  PreparedCell prepared = prepare_wall_cell(spec, material, prep, walls, options);
  nlohmann::json& summary = prepared.summary;
  // Not converged: H still drifting, or the wall stress far from P_e. Said, not hidden.
  nlohmann::json warnings = nlohmann::json::array();
  const double drift = summary["H_relative_drift"].get<double>();
  const double wall_p = summary["walls"]["P"]["mean"].get<double>();
  if (std::abs(drift) > 0.01)
    warnings.push_back("H drifted by " + std::to_string(100.0 * drift) +
                       " % over the second half: not steady yet (raise --strain)");
  if (std::abs(wall_p - prep.pressure) > 0.2 * prep.pressure)
    warnings.push_back("the wall stress " + std::to_string(wall_p) +
                       " is more than 20 % off P_e = " + std::to_string(prep.pressure) +
                       " (raise --strain)");
  summary["converged"] = warnings.empty();
  if (!warnings.empty()) summary["warnings"] = warnings;
  for (const auto& w : warnings)
    std::cerr << "granflow prepare: warning: " << w.get<std::string>() << "\n";
  Configuration& out = prepared.config;
  out.set_property("prepared.pressure", std::to_string(prep.pressure));
  out.set_property("prepared.seed", std::to_string(spec.seed));
  save_configuration(out, vm["save"].as<std::string>());
  summary["config"] = vm["save"].as<std::string>();
  emit_json(summary, vm.count("json") ? vm["json"].as<std::string>() : "");
  return 0;
}

}  // namespace granflow::cli
