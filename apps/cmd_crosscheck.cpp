// granflow crosscheck: the soft engine in the stiff limit against event-driven hard disks.
#include <iostream>

#include "cli.hpp"
#include "granflow/eddm/crosscheck.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"

namespace granflow::cli {

int cmd_crosscheck(const std::vector<std::string>& args) {
  po::options_description o("granflow crosscheck");
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("n", po::value<std::size_t>()->default_value(400, "400"), "N, disks per box")
    ("phi", po::value<std::vector<double>>()->multitoken(), "area fractions, one part each [0.5 0.65]")
    ("stiffness", po::value<std::vector<double>>()->multitoken(), "the ladder of S = k_n d^2 / (k T) [1e3 3e3 1e4 3e4 1e5 3e5]")
    ("diameters", po::value<std::string>()->default_value("mono"), "mono | uniform:LO:HI | binary:D1:D2:FRACTION")
    ("duration", po::value<double>()->default_value(100.0, "100"), "soft run per rung, in d sqrt(m_p / kT)")
    ("hard-collisions", po::value<double>()->default_value(2000.0, "2000"), "eddm collisions per disk measured")
    ("samples", po::value<std::size_t>()->default_value(400, "400"), "eddm intervals (the soft engine samples once per t_c)")
    ("blocks", po::value<std::size_t>()->default_value(10, "10"), "blocks for the standard errors")
    ("seed", po::value<std::uint64_t>()->default_value(1, "1"), "seed of the common start")
    ("markdown", po::value<std::string>(), "write the report as Markdown to this file")
    ("json", po::value<std::string>(), "also write the JSON result to this file");
  // clang-format on
  po::variables_map vm;
  if (!parse(args, o, vm,
             "Usage: granflow crosscheck [--json FILE] [--markdown FILE] [--phi PHI...]\n"
             "       [--stiffness S...] [--n N]\n\n"
             "The stiff-limit study, part 1: an elastic frictionless gas (e_n = 1, mu_p = 0)\n"
             "equilibrated by the event-driven engine, then run from that same configuration by\n"
             "eddm and by the soft engine at each stiffness S = k_n d^2 / (k T). Prints JSON per\n"
             "phi: Z_hard, the ladder of soft Z(S) with overlaps, the fit Z = Z_inf + a "
             "S^(-1/2) + b/S\n"
             "and the exponent of |Z(S) - Z_hard| (-1/2 expected). The sheared walled cell "
             "(parts\n"
             "2-3 of the study) is not covered yet."))
    return 0;
  eddm::CrosscheckSpec spec;
  spec.count = vm["n"].as<std::size_t>();
  if (vm.count("phi")) spec.packing_fractions = vm["phi"].as<std::vector<double>>();
  for (double phi : spec.packing_fractions)
    if (!(phi > 0.0 && phi < 0.8)) throw InputError("--phi: every value must lie in (0, 0.8)");
  if (vm.count("stiffness")) spec.stiffness = vm["stiffness"].as<std::vector<double>>();
  spec.diameters = DiameterDistribution::parse(vm["diameters"].as<std::string>(), "--diameters");
  spec.duration = vm["duration"].as<double>();
  if (!(spec.duration > 0.0)) throw InputError("--duration must be positive");
  spec.hard_collisions = vm["hard-collisions"].as<double>();
  if (!(spec.hard_collisions > 0.0)) throw InputError("--hard-collisions must be positive");
  spec.samples = vm["samples"].as<std::size_t>();
  spec.blocks = vm["blocks"].as<std::size_t>();
  spec.seed = vm["seed"].as<std::uint64_t>();
  spec.progress = terminal_progress("crosscheck");
  const nlohmann::json result = eddm::run_crosscheck(spec);
  if (vm.count("markdown"))
    write_file_atomic(vm["markdown"].as<std::string>(), eddm::crosscheck_markdown(result));
  emit_json(result, vm.count("json") ? vm["json"].as<std::string>() : "");
  return 0;
}

}  // namespace granflow::cli
