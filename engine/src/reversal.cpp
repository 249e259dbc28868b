#include "granflow/engine/reversal.hpp"

#include <cmath>

#include "granflow/geometry/error.hpp"

namespace granflow {

std::vector<std::uint64_t> sample_steps(const std::vector<double>& times, double rate, double dt) {
  std::vector<std::uint64_t> steps;
  for (double t : times) {
    auto k = static_cast<std::uint64_t>(std::max<long long>(1, std::llround(t / (rate * dt))));
    if (!steps.empty() && k <= steps.back()) k = steps.back() + 1;
    steps.push_back(k);
  }
  return steps;
}

void run_reversals(Simulation& sim, const ReversalSpec& spec) {
  const double speed = std::abs(sim.walls().top_vx);
  if (!(speed > 0.0)) throw InputError("reversal cycles need moving walls (U_w > 0)");
  const double rate = 2.0 * speed / sim.cell().flow_height();
  const double dt = sim.dt();
  const auto half_steps = static_cast<std::uint64_t>(std::llround(spec.half_period / (rate * dt)));
  const std::vector<std::uint64_t> at = sample_steps(spec.times, rate, dt);
  if (!at.empty() && at.back() > half_steps)
    throw InputError("the last sample time lies beyond the half period");
  const std::size_t bins =
      spec.bins ? spec.bins : std::max<std::size_t>(4, std::lround(sim.cell().flow_height()));
  const std::size_t halves = 2 * spec.cycles;
  for (std::size_t h = 0; h < halves; ++h) {
    sim.set_wall_speed(-sim.walls().top_vx);  // the reversal: an instant sign flip
    const double direction = sim.walls().top_vx > 0.0 ? 1.0 : -1.0;
    std::uint64_t done = 0;
    for (std::size_t k = 0; k < at.size(); ++k) {
      sim.run(at[k] - done - 1);
      sim.record_contacts(true);
      sim.step();
      sim.record_contacts(false);
      done = at[k];
      if (!spec.sample) continue;
      ReversalSample s;
      s.half = spec.first_half + h;
      s.direction = direction;
      s.time_index = k;
      s.time = static_cast<double>(done) * dt * rate;
      s.bins = measure_strips(sim, flow_bins(sim.cell(), bins));
      s.band = measure_strips(sim, central_band(sim.cell()));
      s.walls = wall_stress(sim);
      spec.sample(s);
    }
    sim.run(half_steps - done);
    if (spec.progress) spec.progress(static_cast<double>(h + 1) / static_cast<double>(halves));
    if (h % 2 == 1 && spec.cycle_done) spec.cycle_done(h / 2 + 1);
  }
}

}  // namespace granflow
