// granflow bench engine: particle-steps per second of the soft engine on the paper's cell.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/version.hpp"

namespace granflow::cli {
namespace {

/// The processor's model name (/proc/cpuinfo), "unknown" elsewhere.
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "unknown";
}

/// Mobile particle-steps per second of \a steps steps (after \a warmup untimed ones).
double time_steps(Simulation& sim, std::uint64_t warmup, std::uint64_t steps) {
  sim.run(warmup);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(steps);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(sim.flowing_count()) * static_cast<double>(steps) / s;
}

/// The paper's H1 cell in steady shear at k_n / P ~ 1e4: compressed under P_e with a soft
/// material first (fast), then with the target stiffness until steady, then frozen.
Configuration h1_cell(const Material& stiff, double pressure, double strain, bool verbose) {
  WallCellSpec spec;  // N = 800, L = 45, W = 1.5, uniform [0.5, 1.5]
  Material soft = stiff;
  soft.stiffness = stiff.stiffness / 10.0;
  Simulation pre(make_wall_cell(spec), ContactModel::make(soft));
  PrepareSpec prep;
  prep.pressure = pressure;
  prep.strain = strain;
  if (verbose) prep.progress = terminal_progress("bench: preparing H1 (soft)");
  run_prepare(pre, prep);
  Configuration c = pre.configuration();
  c.list_x.clear();
  c.list_y.clear();
  Simulation sim(std::move(c), ContactModel::make(stiff));
  prep.strain = 0.2 * strain;
  if (verbose) prep.progress = terminal_progress("bench: preparing H1 (stiff)");
  run_prepare(sim, prep);
  return sim.configuration();
}

}  // namespace

int cmd_bench(const std::vector<std::string>& args) {
  po::options_description o("granflow bench");
  // clang-format off
  o.add_options()
    ("help,h", "this help")
    ("what", po::value<std::string>()->default_value("engine"), "what to measure: engine | eddm")
    ("json", po::bool_switch(), "print JSON instead of a table")
    ("pressure", po::value<double>()->default_value(300.0, "300"), "P_e of the H1 preparation, in m_p gamma_w^2 (phi_G ~ 0.78)")
    ("stiffness-number", po::value<double>()->default_value(1e4, "1e4"), "k_n / (P d)")
    ("prepare-strain", po::value<double>()->default_value(15.0, "15"), "strain of the (soft) preparation")
    ("seconds", po::value<double>()->default_value(2.0, "2"), "target timed seconds per size")
    ("sizes", po::value<std::vector<int>>()->multitoken(), "copies of the H1 cell side by side in x [1 4 16 64]")
    ("kernel", po::value<std::string>()->default_value("auto"), "pair kernel of the sizes' runs: auto | scalar | split | avx2 (all give the same bits; the kernel table compares them; auto measures scalar against avx2 on the run's own list)");
  // clang-format on
  po::positional_options_description pos;
  pos.add("what", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(o).positional(pos).run(), vm);
    if (vm.count("help")) {
      std::cout
          << "Usage: granflow bench engine [--json]\n\n"
             "The paper's H1 cell (N = 800 flowing disks, L = 45, H ~ 20, k_n/P ~ 1e4, e_n = 0.5,\n"
             "mu_p = 0.4, dt = t_c/25) in steady shear at gamma_w = 1: mobile particle-steps per\n"
             "second, then the same cell repeated 4, 16 and 64 times in x (N = 3200, 12800,\n"
             "51200) to show that the cost per particle-step stays flat, and the plain O(N^2)\n"
             "reference path on N = 800 as the baseline measured in the same run.\n\n"
          << o << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw InputError(std::string(e.what()) + " (see --help)");
  }
  if (vm["what"].as<std::string>() == "eddm")
    return bench_eddm(vm["json"].as<bool>(), vm["seconds"].as<double>());
  if (vm["what"].as<std::string>() != "engine")
    throw InputError("bench: '" + vm["what"].as<std::string>() +
                     "' is not a benchmark; allowed: engine, eddm");
  const bool json = vm["json"].as<bool>();
  const double pressure = vm["pressure"].as<double>();
  const double seconds = vm["seconds"].as<double>();
  std::vector<int> sizes =
      vm.count("sizes") ? vm["sizes"].as<std::vector<int>>() : std::vector<int>{1, 4, 16, 64};
  for (int s : sizes)
    if (s < 1) throw InputError("--sizes: copies must be at least 1");

  const SimulationOptions::PairKernel kernel = parse_pair_kernel(vm["kernel"].as<std::string>());
  Material m;  // the paper's material: e_n = 0.5, mu_p = 0.4, k_t = k_n / 2, dt = t_c / 25
  m.stiffness = vm["stiffness-number"].as<double>() * pressure;
  m.validate();
  const ContactModel model = ContactModel::make(m);
  const Configuration h1 = h1_cell(m, pressure, vm["prepare-strain"].as<double>(), !json);

  nlohmann::json out;
  out["version"] = kVersion;
  out["model"] = model_json(model);
  out["H"] = h1.cell.flow_height();
  out["phi_G"] = global_packing_fraction(h1);
  out["sizes"] = nlohmann::json::array();
  double base = 0.0;
  SimulationOptions chosen;
  chosen.pair_kernel = kernel;
  for (int copies : sizes) {
    Simulation sim(tile_x(h1, copies), model, chosen);
    sim.set_wall_speed(0.5 * h1.cell.flow_height());  // gamma_w = 1
    // Calibrate the number of steps on a short run, then time about `seconds`.
    const double rough = time_steps(sim, 200, 200);
    const auto steps = static_cast<std::uint64_t>(
        std::max(200.0, seconds * rough / static_cast<double>(sim.flowing_count())));
    const std::uint64_t rebuilds0 = sim.rebuilds();
    const double rate = time_steps(sim, 0, steps);
    if (copies == sizes.front()) base = rate;
    out["sizes"].push_back({{"N", sim.flowing_count()},
                            {"L", sim.cell().length},
                            {"steps", steps},
                            {"rebuilds", sim.rebuilds() - rebuilds0},
                            {"particle_steps_per_s", rate},
                            {"ns_per_particle_step", 1e9 / rate},
                            {"relative_cost", base / rate}});
  }
  // Baseline: the plain reference path (every pair at every step) on the H1 cell.
  SimulationOptions reference;
  reference.reference = true;
  Configuration ref_start = h1;
  Simulation ref(ref_start, model, reference);
  ref.set_wall_speed(0.5 * h1.cell.flow_height());
  const double ref_rate = time_steps(ref, 5, 40);
  out["reference_particle_steps_per_s"] = ref_rate;
  out["speedup_over_reference"] = out["sizes"][0]["particle_steps_per_s"].get<double>() / ref_rate;
  out["particle_steps_per_s"] = out["sizes"][0]["particle_steps_per_s"];
  // The pair kernels on N = 800, against the scalar loop in the same run: three rounds
  // of short runs in turn, the best of each kernel kept (a loaded machine slows all alike).
  {
    using K = SimulationOptions::PairKernel;
    std::vector<std::pair<std::string, K>> kernels = {{"scalar", K::kScalar}, {"split", K::kSplit}};
    if (avx2_available()) kernels.push_back({"avx2", K::kAvx2});
    kernels.push_back({"auto", K::kAuto});  // what a run gets: the faster, measured
    std::vector<double> best(kernels.size(), 0.0);
    const double per_round = std::max(0.2, seconds / 3.0);
    for (int round = 0; round < 3; ++round)
      for (std::size_t k = 0; k < kernels.size(); ++k) {
        SimulationOptions o;
        o.pair_kernel = kernels[k].second;
        Simulation sim(h1, model, o);
        sim.set_wall_speed(0.5 * h1.cell.flow_height());
        const double rough = time_steps(sim, 200, 200);
        const auto steps = static_cast<std::uint64_t>(
            std::max(200.0, per_round * rough / static_cast<double>(sim.flowing_count())));
        best[k] = std::max(best[k], time_steps(sim, 0, steps));
      }
    out["kernels"] = nlohmann::json::array();
    for (std::size_t k = 0; k < kernels.size(); ++k)
      out["kernels"].push_back({{"kernel", kernels[k].first},
                                {"particle_steps_per_s", best[k]},
                                {"speedup_over_scalar", best[k] / best[0]}});
  }
  out["cpu"] = cpu_model();
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("granflow %s bench engine: H1 cell, H = %.2f, phi_G = %.4f, k_n = %.4g, dt = %.4g\n",
              kVersion, h1.cell.flow_height(), out["phi_G"].get<double>(), m.stiffness, model.dt);
  std::printf("%8s %8s %10s %16s %14s %14s\n", "N", "L", "steps", "particle-steps/s",
              "ns/particle-step", "cost vs N=800");
  for (const auto& row : out["sizes"])
    std::printf("%8zu %8.0f %10llu %16.4g %14.2f %14.3f\n", row["N"].get<std::size_t>(),
                row["L"].get<double>(),
                static_cast<unsigned long long>(row["steps"].get<std::uint64_t>()),
                row["particle_steps_per_s"].get<double>(),
                row["ns_per_particle_step"].get<double>(), row["relative_cost"].get<double>());
  std::printf(
      "reference path (all pairs, N = 800): %.4g particle-steps/s; fast path is %.1fx faster\n",
      ref_rate, out["speedup_over_reference"].get<double>());
  std::printf("pair kernels on N = 800 (best of 3 rounds each, in turn):\n");
  for (const auto& row : out["kernels"])
    std::printf("%8s %16.4g particle-steps/s  %5.2fx the scalar loop\n",
                row["kernel"].get<std::string>().c_str(), row["particle_steps_per_s"].get<double>(),
                row["speedup_over_scalar"].get<double>());
  std::printf("cpu: %s\n", out["cpu"].get<std::string>().c_str());
  std::printf("particle_steps_per_s %.6g\n", out["particle_steps_per_s"].get<double>());
  return 0;
}

}  // namespace granflow::cli
