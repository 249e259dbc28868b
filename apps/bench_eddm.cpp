// granflow bench eddm: collisions per second of the event-driven engine, elastic
// monodisperse disks at phi = 0.5, the cost per collision from N = 4096 to 65536, and the
// baselines in the same run: the binary heap at N = 65536, the reference path at N = 256.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <vector>

#include "cli.hpp"
#include "granflow/eddm/gas.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/version.hpp"

namespace granflow::cli {
namespace {

struct Timing {
  std::uint64_t collisions = 0;
  double seconds = 0.0;      // wall clock
  double cpu_seconds = 0.0;  // this process's CPU time (less sensitive to a busy machine)
  double events_per_collision = 0.0;
  double rate() const { return static_cast<double>(collisions) / seconds; }
  double cpu_rate() const { return static_cast<double>(collisions) / cpu_seconds; }
};

/// The 1-minute load average, or -1 if unknown.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

Timing time_collisions(eddm::Simulation& sim, std::uint64_t collisions) {
  const std::uint64_t c0 = sim.collisions(), e0 = sim.events();
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  sim.run_collisions(collisions);
  Timing t;
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  t.collisions = sim.collisions() - c0;
  t.events_per_collision =
      static_cast<double>(sim.events() - e0) / static_cast<double>(t.collisions);
  return t;
}

/// An equilibrated elastic gas at phi = 0.5 (20 collisions per disk, untimed).
eddm::Simulation gas(std::size_t n, const eddm::Options& options) {
  eddm::HardGasSpec spec;
  spec.count = n;
  spec.packing_fraction = 0.5;
  eddm::Simulation sim(eddm::make_hard_gas(spec), eddm::CollisionModel{}, options);
  sim.run_collisions(20 * n);
  return sim;
}

}  // namespace

int bench_eddm(bool json, double seconds) {
  nlohmann::json out;
  out["version"] = kVersion;
  out["phi"] = 0.5;
  out["sizes"] = nlohmann::json::array();
  // The sizes, and the binary heap at N = 65536 (the event calendar's baseline), timed in
  // interleaved rounds, so that a drift in the machine's speed (other processes, other
  // tenants of a shared cache) hits every case alike; each figure is the median over rounds,
  // the relative cost the median of the rounds' ratios.
  constexpr int kRounds = 5;
  eddm::Options heap;
  heap.sorter = eddm::SorterKind::kHeap;
  struct Case {
    std::size_t n;
    eddm::Options options;
    std::vector<Timing> rounds;
  };
  std::vector<Case> cases = {{4096, {}, {}}, {65536, {}, {}}, {65536, heap, {}}};
  std::vector<eddm::Simulation> sims;
  std::vector<std::uint64_t> counts;
  for (const Case& c : cases) {
    if (!json)
      std::cerr << "bench eddm: N = " << c.n
                << (c.options.sorter == eddm::SorterKind::kHeap ? ", binary heap" : "") << " ...\n";
    sims.push_back(gas(c.n, c.options));
    const Timing rough = time_collisions(sims.back(), 200000);  // calibrate
    counts.push_back(static_cast<std::uint64_t>(std::max(1e5, seconds / kRounds * rough.rate())));
  }
  for (int r = 0; r < kRounds; ++r)
    for (std::size_t k = 0; k < cases.size(); ++k)
      cases[k].rounds.push_back(time_collisions(sims[k], counts[k]));
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto rates = [&](const Case& c, bool cpu) {
    std::vector<double> v;
    for (const Timing& t : c.rounds) v.push_back(cpu ? t.cpu_rate() : t.rate());
    return v;
  };
  for (std::size_t k = 0; k < 2; ++k) {
    const Case& c = cases[k];
    std::vector<double> ratio;
    std::uint64_t collisions = 0;
    for (int r = 0; r < kRounds; ++r) {
      ratio.push_back(cases[0].rounds[r].rate() / c.rounds[r].rate());
      collisions += c.rounds[r].collisions;
    }
    const double rate = median(rates(c, false));
    out["sizes"].push_back({{"N", c.n},
                            {"L", sims[k].cell().length},
                            {"collisions", collisions},
                            {"collisions_per_s", rate},
                            {"cpu_collisions_per_s", median(rates(c, true))},
                            {"ns_per_collision", 1e9 / rate},
                            {"events_per_collision", c.rounds.back().events_per_collision},
                            {"relative_cost", median(ratio)},
                            {"relative_cost_range",
                             {*std::min_element(ratio.begin(), ratio.end()),
                              *std::max_element(ratio.begin(), ratio.end())}},
                            {"max_overlap", sims[k].max_overlap()}});
  }
  out["rounds"] = kRounds;
  out["heap_N65536_collisions_per_s"] = median(rates(cases[2], false));
  // Baseline: the reference scheduler and event list (all pairs, linear scan) on N = 256.
  eddm::Options reference;
  reference.scheduler = eddm::SchedulerKind::kAllPairs;
  reference.sorter = eddm::SorterKind::kLinear;
  eddm::Simulation ref = gas(256, reference), fast = gas(256, {});
  const double ref_rate = time_collisions(ref, 20000).rate();
  const double fast_rate = time_collisions(fast, 200000).rate();
  out["reference_N256_collisions_per_s"] = ref_rate;
  out["fast_N256_collisions_per_s"] = fast_rate;
  out["collisions_per_s"] = out["sizes"][0]["collisions_per_s"];
  out["load_average"] = load_average();
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("granflow %s bench eddm: elastic monodisperse hard disks, phi = 0.5, one core\n",
              kVersion);
  std::printf("medians over %d interleaved rounds\n", kRounds);
  std::printf("%8s %8s %12s %14s %14s %14s %10s %14s %16s\n", "N", "L", "collisions",
              "collisions/s", "(CPU time)", "ns/collision", "events/c", "cost vs 4096", "(range)");
  for (const auto& row : out["sizes"])
    std::printf("%8zu %8.1f %12llu %14.4g %14.4g %14.1f %10.2f %14.3f %7.3f-%.3f\n",
                row["N"].get<std::size_t>(), row["L"].get<double>(),
                static_cast<unsigned long long>(row["collisions"].get<std::uint64_t>()),
                row["collisions_per_s"].get<double>(), row["cpu_collisions_per_s"].get<double>(),
                row["ns_per_collision"].get<double>(), row["events_per_collision"].get<double>(),
                row["relative_cost"].get<double>(), row["relative_cost_range"][0].get<double>(),
                row["relative_cost_range"][1].get<double>());
  const double heap_rate = out["heap_N65536_collisions_per_s"].get<double>();
  std::printf(
      "binary heap instead of the event calendar, N = 65536: %.4g collisions/s; calendar "
      "%.2fx faster\n",
      heap_rate, out["sizes"][1]["collisions_per_s"].get<double>() / heap_rate);
  std::printf(
      "reference path (all pairs, linear scan; N = 256): %.4g collisions/s; fast path "
      "on N = 256: %.4g (%.0fx)\n",
      ref_rate, fast_rate, fast_rate / ref_rate);
  if (out["load_average"].get<double>() > 1.0)
    std::printf(
        "warning: load average %.2f: other processes share the cores; wall-clock rates "
        "are low, compare the CPU-time column\n",
        out["load_average"].get<double>());
  std::printf("collisions_per_s %.6g\n", out["collisions_per_s"].get<double>());
  return 0;
}

}  // namespace granflow::cli
