// granflow crosscheck: the soft engine in the stiff limit against event-driven hard disks.
#include <cmath>
#include <iostream>

#include "cli.hpp"
#include "granflow/crosscheck/crosscheck.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"

namespace granflow::cli {
namespace {

template <class T>
T positive(const po::variables_map& vm, const char* name) {
  const T v = vm[name].as<T>();
  if (!(v > T{0})) throw InputError(std::string("--") + name + " must be positive");
  return v;
}

}  // namespace

int cmd_crosscheck(const std::vector<std::string>& args) {
  po::options_description o("granflow crosscheck");
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("part", po::value<std::vector<int>>()->multitoken(), "parts to run: 1 (gas), 2 (sheared cell, binary collisions), 3 (towards the paper's densities) [1 2 3]")
    ("markdown", po::value<std::string>(), "write the report (all parts run, the conclusion line) as Markdown to this file")
    ("json", po::value<std::string>(), "also write the JSON result ({parts: [...], conclusion}) to this file")
    ("from", po::value<std::vector<std::string>>()->multitoken(), "run nothing: join the parts of these earlier --json results (e.g. parts run separately) into one report and conclusion")
    // part 1
    ("n", po::value<std::size_t>()->default_value(400, "400"), "part 1: N, disks per box")
    ("phi", po::value<std::vector<double>>()->multitoken(), "part 1: area fractions, one table each [0.5 0.65]")
    ("stiffness", po::value<std::vector<double>>()->multitoken(), "part 1: the ladder of S = k_n d^2 / (k T) [1e3 3e3 1e4 3e4 1e5 3e5]")
    ("diameters", po::value<std::string>()->default_value("mono"), "part 1: mono | uniform:LO:HI | binary:D1:D2:FRACTION")
    ("duration", po::value<double>()->default_value(100.0, "100"), "part 1: soft run per rung, in d sqrt(m_p / kT)")
    ("hard-collisions", po::value<double>()->default_value(2000.0, "2000"), "part 1: eddm collisions per disk measured")
    ("samples", po::value<std::size_t>()->default_value(400, "400"), "part 1: eddm intervals (the soft engine samples once per t_c)")
    ("blocks", po::value<std::size_t>()->default_value(10, "10"), "blocks for the standard errors (all parts)")
    ("seed", po::value<std::uint64_t>()->default_value(1, "1"), "seed of the common starts (all parts)")
    // parts 2 and 3
    ("cell-n", po::value<std::size_t>()->default_value(400, "400"), "parts 2-3: N, flowing disks (the paper's H1: 800 with --cell-length 45)")
    ("cell-length", po::value<double>()->default_value(22.5, "22.5"), "parts 2-3: L, in d")
    ("cell-diameters", po::value<std::string>()->default_value("uniform:0.5:1.5"), "parts 2-3: diameters of flowing and wall disks")
    ("part2-phi", po::value<std::vector<double>>()->multitoken(), "part 2: target phi_G, one case each [0.72]")
    ("part3-phi", po::value<std::vector<double>>()->multitoken(), "part 3: target phi_G, one case each [0.78 0.79]")
    ("friction", po::value<std::vector<double>>()->multitoken(), "parts 2-3: mu_p of both engines, one case each [0 0.4]")
    ("restitution", po::value<double>()->default_value(0.5, "0.5"), "parts 2-3: e_n of both engines")
    ("kt-ratio", po::value<double>()->default_value(0.5, "0.5"), "parts 2-3: soft k_t / k_n")
    ("tangential-restitution", po::value<double>(), "parts 2-3: Walton's beta_0 in [-1, 1] [matched to k_t/k_n and e_n, docs/crosscheck.md]")
    ("cell-stiffness", po::value<std::vector<double>>()->multitoken(), "parts 2-3: the ladder of S = k_n / (P d), P the hard wall pressure [1e2 1e3 1e4 1e5 1e6]")
    ("tc-stiffness", po::value<double>()->default_value(0.0, "0"), "parts 2-3: eddm's TC t_c = soft t_c at this S (0: the largest S)")
    ("match-tc-per-rung", po::value<bool>()->default_value(true, "true"), "parts 2-3: also run eddm per rung with t_c = that rung's soft t_c and compare each rung with it (false: every rung against the single reference)")
    ("tc-friction", po::value<bool>()->default_value(true, "true"), "parts 2-3: eddm's TC collisions keep Walton's friction (false: smooth, the earlier rule)")
    ("equilibrate-strain", po::value<double>()->default_value(50.0, "50"), "parts 2-3: eddm strain under shear before the common start")
    ("cell-strain", po::value<double>()->default_value(80.0, "80"), "parts 2-3: measured strain, both engines")
    ("discard", po::value<double>()->default_value(2.0, "2"), "parts 2-3: soft strain from the common start before measuring")
    ("sample-every", po::value<double>()->default_value(0.05, "0.05"), "parts 2-3: strain between samples")
    ("max-collision-rate", po::value<double>()->default_value(1e6, "1e6"), "parts 2-3: eddm's collapse guard, collisions per disk per unit time (0: off)");
  // clang-format on
  po::variables_map vm;
  if (!parse(args, o, vm,
             "Usage: granflow crosscheck [--part 1|2|3 ...] [--json FILE] [--markdown FILE]\n"
             "       [part 1 options] [parts 2-3 options]\n\n"
             "The stiff-limit study: the soft engine at a ladder of stiffnesses against the\n"
             "event-driven hard-disk engine, both from the same configuration.\n"
             " 1. elastic frictionless gas (periodic box): Z(S), S = k_n d^2 / (k T), its fit\n"
             "    Z_inf + a S^(-1/2) + b/S and the exponent of |Z(S) - Z_hard|;\n"
             " 2. the paper's sheared cell (rough walls at +-U_w, periodic x, constant volume,\n"
             "    gamma_w = 1, e_n = 0.5) at phi_G where collisions are binary, mu_p = 0 and 0.4\n"
             "    (Walton's rule with the matched beta_0): wall P, mu, T, profiles per\n"
             "    S = k_n / (P d), P the hard wall pressure;\n"
             " 3. the same towards the paper's densities, with the coordination number, the\n"
             "    soft contact duration over the hard mean free time and eddm's TC fraction.\n"
             "Prints JSON {parts, conclusion}; the conclusion gives the smallest S at which wall\n"
             "P and mu agree with the hard limit within 1 % (see docs/crosscheck.md)."))
    return 0;
  std::vector<int> parts{1, 2, 3};
  if (vm.count("part")) parts = vm["part"].as<std::vector<int>>();
  for (int p : parts)
    if (p < 1 || p > 3)
      throw InputError("--part: " + std::to_string(p) + " is not a part; allowed: 1, 2, 3");

  crosscheck::CrosscheckSpec gas;
  gas.count = vm["n"].as<std::size_t>();
  if (vm.count("phi")) gas.packing_fractions = vm["phi"].as<std::vector<double>>();
  if (vm.count("stiffness")) gas.stiffness = vm["stiffness"].as<std::vector<double>>();
  gas.diameters = DiameterDistribution::parse(vm["diameters"].as<std::string>(), "--diameters");
  gas.duration = positive<double>(vm, "duration");
  gas.hard_collisions = positive<double>(vm, "hard-collisions");
  gas.samples = vm["samples"].as<std::size_t>();
  gas.blocks = vm["blocks"].as<std::size_t>();
  gas.seed = vm["seed"].as<std::uint64_t>();

  crosscheck::ShearedCrosscheckSpec cell;
  cell.count = vm["cell-n"].as<std::size_t>();
  cell.length = vm["cell-length"].as<double>();
  cell.diameters =
      DiameterDistribution::parse(vm["cell-diameters"].as<std::string>(), "--cell-diameters");
  if (vm.count("friction")) cell.frictions = vm["friction"].as<std::vector<double>>();
  cell.restitution = vm["restitution"].as<double>();
  cell.kt_ratio = vm["kt-ratio"].as<double>();
  if (vm.count("tangential-restitution"))
    cell.tangential_restitution = vm["tangential-restitution"].as<double>();
  if (vm.count("cell-stiffness")) cell.stiffness = vm["cell-stiffness"].as<std::vector<double>>();
  cell.tc_stiffness = vm["tc-stiffness"].as<double>();
  cell.match_tc_per_rung = vm["match-tc-per-rung"].as<bool>();
  cell.tc_friction = vm["tc-friction"].as<bool>();
  cell.equilibrate = vm["equilibrate-strain"].as<double>();
  cell.strain = vm["cell-strain"].as<double>();
  cell.discard = vm["discard"].as<double>();
  cell.sample_every = vm["sample-every"].as<double>();
  cell.blocks = gas.blocks;
  cell.max_collision_rate = vm["max-collision-rate"].as<double>();
  cell.seed = gas.seed;

  nlohmann::json result;
  result["parts"] = nlohmann::json::array();
  if (vm.count("from")) {
    for (const std::string& path : vm["from"].as<std::vector<std::string>>()) {
      nlohmann::json doc;
      try {
        doc = nlohmann::json::parse(read_file(path));
      } catch (const nlohmann::json::exception& e) {
        throw InputError("--from " + path + ": not JSON (" + e.what() + ")");
      }
      if (!doc.contains("parts") || !doc["parts"].is_array())
        throw InputError("--from " + path + ": no 'parts' array (not a crosscheck --json result)");
      for (const auto& part : doc["parts"]) result["parts"].push_back(part);
    }
    parts.clear();
  }
  for (int p : parts) {
    const std::string label = "crosscheck part " + std::to_string(p);
    gas.progress = terminal_progress(label);
    cell.progress = gas.progress;
    cell.packing_fractions.clear();
    const char* phi_key = p == 2 ? "part2-phi" : "part3-phi";
    if (p != 1 && vm.count(phi_key)) cell.packing_fractions = vm[phi_key].as<std::vector<double>>();
    result["parts"].push_back(crosscheck::run_crosscheck_part(p, gas, cell));
  }
  result["conclusion"] = crosscheck::crosscheck_conclusion(result["parts"]);
  if (vm.count("markdown"))
    write_file_atomic(vm["markdown"].as<std::string>(),
                      crosscheck::crosscheck_markdown_parts(result["parts"]));
  emit_json(result, vm.count("json") ? vm["json"].as<std::string>() : "");
  std::cerr << result["conclusion"]["text"].get<std::string>() << "\n";
  return 0;
}

}  // namespace granflow::cli
