// granflow shear: steady shear of a configuration at constant volume.
#include <cmath>
#include <iostream>

#include "cli.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/rng.hpp"

namespace granflow::cli {

int cmd_shear(const std::vector<std::string>& args) {
  po::options_description o("granflow shear");
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("config", po::value<std::string>()->required(), "input configuration")
    ("format", po::value<std::string>()->default_value("granflow"), "input format: granflow | lammps")
    ("wall-speed", po::value<double>(), "U_w: top wall at +U_w, bottom at -U_w, in d gamma_w")
    ("shear-rate", po::value<double>(), "G: U_w = G H / 2 (instead of --wall-speed) [1]")
    ("pressure", po::value<double>(), "P for --stiffness-number, in m_p gamma_w^2")
    ("strain", po::value<double>()->default_value(10.0, "10"), "total strain S of the run")
    ("discard", po::value<double>()->default_value(2.0, "2"), "strain S0 discarded before averaging")
    ("sample-every", po::value<double>()->default_value(0.02, "0.02"), "strain between samples")
    ("bins", po::value<std::size_t>()->default_value(0, "0"), "y-bins of the profiles (0: about one per d)")
    ("blocks", po::value<std::size_t>()->default_value(10, "10"), "blocks for the standard errors")
    ("seed", po::value<std::uint64_t>()->default_value(0, "0"), "replica seed: nonzero adds a velocity perturbation of relative size 1e-6 U_w drawn from it")
    ("skin", po::value<double>()->default_value(0.3, "0.3"), "Verlet skin, in d")
    ("save", po::value<std::string>(), "save the final configuration (granflow format, restartable)")
    ("snapshots", po::value<std::string>(), "write snapshots to this LAMMPS dump file (OVITO)")
    ("snapshot-every", po::value<double>()->default_value(1.0, "1"), "strain between snapshots")
    ("json", po::value<std::string>(), "also write the JSON result to this file");
  // clang-format on
  o.add(material_options());
  po::variables_map vm;
  if (!parse(
          args, o, vm,
          "Usage: granflow shear --config FILE [--format granflow|lammps] [--kn K |\n"
          "       --stiffness-number S --pressure P] [material options] [--wall-speed U |\n"
          "       --shear-rate G] [--strain S] [--discard S0] [--seed N] [--save FILE]\n"
          "       [--snapshots FILE] [--json FILE]\n\n"
          "Shears at constant volume and prints JSON: walls.{P,tau,mu}, central.{P,tau,mu,phi,I},\n"
          "global.{phi_G,I_G}, each {mean, sem} over blocks after the discarded strain (central =\n"
          "the middle third of H); profiles; steps; particle_steps_per_s. The material defaults "
          "to\n"
          "the one stored in the configuration by prepare."))
    return 0;
  Configuration config = load_any(vm["config"].as<std::string>(), vm["format"].as<std::string>());
  Material base;
  if (has_stored_material(config))
    base = stored_material(config, base);
  else if (!vm.count("kn") && !vm.count("stiffness-number"))
    throw InputError("--config " + vm["config"].as<std::string>() +
                     " carries no material: give --kn K or --stiffness-number S --pressure P");
  const double pressure = vm.count("pressure") ? vm["pressure"].as<double>() : 0.0;
  const Material material = material_from(vm, base, pressure);
  if (vm.count("wall-speed") && vm.count("shear-rate"))
    throw InputError("--wall-speed and --shear-rate exclude each other; give one");
  const double H = config.cell.flow_height();
  const double U = vm.count("wall-speed")
                       ? vm["wall-speed"].as<double>()
                       : 0.5 * (vm.count("shear-rate") ? vm["shear-rate"].as<double>() : 1.0) * H;
  rule_of(shear_rules(), "wall_speed").check(U);
  ShearSpec spec;
  spec.strain = vm["strain"].as<double>();
  spec.discard = vm["discard"].as<double>();
  spec.sample_every = vm["sample-every"].as<double>();
  spec.bins = vm["bins"].as<std::size_t>();
  spec.blocks = vm["blocks"].as<std::size_t>();
  if (vm.count("snapshots")) spec.snapshots = vm["snapshots"].as<std::string>();
  spec.snapshot_every = vm["snapshot-every"].as<double>();
  spec.validate();  // (shear_rules: the ranges of the library and the manifest)
  const std::uint64_t seed = vm["seed"].as<std::uint64_t>();
  if (seed != 0) config.rng_state = rng_to_string(perturb_velocities(config, seed, U));
  store_material(material, config);
  SimulationOptions options;
  options.skin = vm["skin"].as<double>();
  Simulation sim(std::move(config), ContactModel::make(material), options);
  sim.set_wall_speed(U);
  spec.progress = terminal_progress("shear");
  nlohmann::json result = run_shear(sim, spec);
  if (vm.count("save")) save_configuration(sim.configuration(), vm["save"].as<std::string>());
  emit_json(result, vm.count("json") ? vm["json"].as<std::string>() : "");
  return 0;
}

}  // namespace granflow::cli
