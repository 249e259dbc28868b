// granflow hard-gas: an event-driven hard-disk gas in a periodic box; Z, collision rate,
// cooling trace.
#include <cmath>
#include <iostream>

#include "cli.hpp"
#include "granflow/eddm/gas.hpp"
#include "granflow/geometry/error.hpp"

namespace granflow::cli {

int cmd_hard_gas(const std::vector<std::string>& args) {
  po::options_description o("granflow hard-gas");
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("n", po::value<std::size_t>()->required(), "N, number of disks")
    ("phi", po::value<double>()->required(), "area fraction of the box")
    ("diameters", po::value<std::string>()->default_value("mono"), "mono | uniform:LO:HI | binary:D1:D2:FRACTION (in d)")
    ("restitution", po::value<double>()->default_value(1.0, "1"), "normal restitution e_n of the measured run")
    ("friction", po::value<double>()->default_value(0.0, "0"), "mu_p of Walton's rule (0: smooth disks)")
    ("tangential-restitution", po::value<double>()->default_value(-1.0, "-1"), "beta_0 of Walton's rule, in [-1, 1]")
    ("tc", po::value<double>()->default_value(0.0, "0"), "TC model: a collision within t_c of a partner's previous one is elastic, in 1/gamma_w (0: off)")
    ("collisions", po::value<std::uint64_t>(), "C, collisions of the measured run")
    ("collisions-per-particle", po::value<double>(), "c: C = c N (instead of --collisions) [100]")
    ("equilibrate", po::value<double>()->default_value(50.0, "50"), "c0: elastic collisions per disk before measuring")
    ("temperature", po::value<double>()->default_value(1.0, "1"), "start temperature T, in m_p d^2 gamma_w^2")
    ("samples", po::value<std::size_t>()->default_value(100, "100"), "intervals of the measured run (the Z series)")
    ("blocks", po::value<std::size_t>()->default_value(10, "10"), "blocks for the standard errors")
    ("seed", po::value<std::uint64_t>()->default_value(1, "1"), "seed of the start (positions, velocities)")
    ("trace", po::value<std::string>(), "write collisions,time,T (CSV) every N/10 collisions to this file")
    ("json", po::value<std::string>(), "also write the JSON result to this file");
  // clang-format on
  po::variables_map vm;
  if (!parse(args, o, vm,
             "Usage: granflow hard-gas --n N --phi PHI [--diameters mono|uniform:LO:HI|"
             "binary:D1:D2:FRACTION]\n"
             "       [--restitution E] [--collisions C | --collisions-per-particle c] "
             "[--equilibrate c0]\n"
             "       [--seed S] [--trace FILE.csv] [--json FILE]\n\n"
             "Event-driven hard disks in a periodic box, from a non-overlapping start (random up "
             "to\n"
             "phi = 0.45, a lattice above, Lubachevsky-Stillinger growth where the lattice "
             "cannot\n"
             "reach phi), velocities uniform with zero momentum, elastic equilibration, then the\n"
             "measured run. JSON: Z = P A / (N T) {mean, sem} over blocks, Z_eos (Henderson-"
             "Luding;\n"
             "Santos-Yuste-Lopez de Haro for mixtures), collisions, collisions_per_s, "
             "collision_rate\n"
             "(per disk and unit time), T_initial, T_final, energy_drift, momentum, max_overlap,\n"
             "tc_elastic_fraction."))
    return 0;
  eddm::HardGasSpec spec;
  spec.count = vm["n"].as<std::size_t>();
  spec.packing_fraction = vm["phi"].as<double>();
  spec.diameters = DiameterDistribution::parse(vm["diameters"].as<std::string>(), "--diameters");
  spec.model.restitution = vm["restitution"].as<double>();
  spec.model.friction = vm["friction"].as<double>();
  spec.model.tangential_restitution = vm["tangential-restitution"].as<double>();
  spec.model.tc = vm["tc"].as<double>();
  if (vm.count("collisions") && vm.count("collisions-per-particle"))
    throw InputError("--collisions and --collisions-per-particle exclude each other; give one");
  const double per =
      vm.count("collisions-per-particle") ? vm["collisions-per-particle"].as<double>() : 100.0;
  if (!(per > 0.0)) throw InputError("--collisions-per-particle must be positive");
  spec.collisions =
      vm.count("collisions")
          ? vm["collisions"].as<std::uint64_t>()
          : static_cast<std::uint64_t>(std::llround(per * static_cast<double>(spec.count)));
  // (0 is the library's default of 100 per disk, not what c N rounded to 0 asked for)
  if (spec.collisions == 0)
    rule_of(eddm::hard_gas_rules(), "collisions")
        .refuse("--collisions-per-particle " + rule_number(per) + " gives no collisions");
  spec.equilibrate = vm["equilibrate"].as<double>();
  spec.temperature = vm["temperature"].as<double>();
  spec.samples = vm["samples"].as<std::size_t>();
  spec.blocks = vm["blocks"].as<std::size_t>();
  spec.seed = vm["seed"].as<std::uint64_t>();
  if (vm.count("trace")) spec.trace = vm["trace"].as<std::string>();
  spec.validate();  // (hard_gas_rules, collision_rules)
  spec.progress = terminal_progress("hard-gas");
  emit_json(eddm::run_hard_gas(spec), vm.count("json") ? vm["json"].as<std::string>() : "");
  return 0;
}

}  // namespace granflow::cli
