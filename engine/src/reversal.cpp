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

const std::vector<FieldRule>& reversal_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"half_period", "/protocol/half_period", "", 0, 1e6, true, "0 < half period <= 1e6"},
    {"cycles", "/protocol/cycles or /protocol/cycles_per_chunk", "", 1, 1e6, false, "1 <= cycles <= 1e6"},
    // Each time; the manifest's times run from /sampling/first to /sampling/last.
    {"times", "/sampling/first", "", 0, 1e6, true, "0 < t <= 1e6, the last (in steps) within the half period"},
    {"bins", "/sampling/bins", "", 0, 10000, false, "0 (about one per d) <= bins <= 10000"},
  };
  // clang-format on
  return rules;
}

void ReversalSpec::validate() const {
  const auto& rules = reversal_rules();
  auto rule = [&](const char* field) -> const FieldRule& { return rule_of(rules, field); };
  rule("half_period").check(half_period);
  rule("cycles").check(static_cast<double>(cycles));
  rule("times").check(times, 0);
  rule("bins").check(static_cast<double>(bins));
}

void ReversalSpec::validate(double rate, double dt) const {
  validate();
  const auto half_steps = static_cast<std::uint64_t>(std::llround(half_period / (rate * dt)));
  const std::vector<std::uint64_t> at = sample_steps(times, rate, dt);
  if (!at.empty() && at.back() > half_steps)
    rule_of(reversal_rules(), "times")
        .refuse("the last, " + rule_number(times.back()) + " (step " + std::to_string(at.back()) +
                "), lies beyond the half period " + rule_number(half_period) + " (step " +
                std::to_string(half_steps) + ")");
}

void run_reversals(Simulation& sim, const ReversalSpec& spec) {
  const double speed = std::abs(sim.walls().top_vx);
  if (!(speed > 0.0)) throw InputError("reversal cycles need moving walls (U_w > 0)");
  const double rate = 2.0 * speed / sim.cell().flow_height();
  const double dt = sim.dt();
  spec.validate(rate, dt);
  const auto half_steps = static_cast<std::uint64_t>(std::llround(spec.half_period / (rate * dt)));
  const std::vector<std::uint64_t> at = sample_steps(spec.times, rate, dt);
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
      s.bin_fabrics = strip_fabrics(sim, s.bins.edges);
      s.band_fabric = strip_fabrics(sim, s.band.edges)[0];
      s.walls = wall_stress(sim);
      spec.sample(s);
    }
    sim.run(half_steps - done);
    if (spec.progress) spec.progress(static_cast<double>(h + 1) / static_cast<double>(halves));
    if (h % 2 == 1 && spec.cycle_done) spec.cycle_done(h / 2 + 1);
  }
}

}  // namespace granflow
