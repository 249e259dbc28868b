#include "granflow/eddm/growth.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"

namespace granflow::eddm {
namespace {

/// Scales every length of a periodic box by \a f and gives each disk its radius in \a radii
/// (by id): the grown packing brought back to the drawn diameters.
void scale_lengths(Configuration& c, double f,
                   const std::unordered_map<std::uint32_t, double>& radii) {
  c.cell.length *= f;
  c.cell.box_height *= f;
  Particles& p = c.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = c.cell.wrap_x(p.x[i] * f);
    p.y[i] = c.cell.wrap_y(p.y[i] * f);
    p.radius[i] = radii.at(p.id[i]);
  }
}

}  // namespace

Configuration grow_packing(const Configuration& start, const GrowthSpec& spec) {
  if (!start.cell.periodic_y) throw InputError("growth: only periodic boxes (no walls) can grow");
  const double phi0 = global_packing_fraction(start), target = spec.packing_fraction;
  if (!(target >= phi0) || !(target < 0.9))
    throw InputError("growth: target packing fraction " + std::to_string(target) +
                     " must lie in [" + std::to_string(phi0) + ", 0.9)");
  if (target == phi0) return start;
  if (!(spec.speed > 0.0) || !(spec.temperature > 0.0) || !(spec.rescale_every >= 1.0))
    throw InputError("growth: speed and temperature must be positive, rescale_every >= 1");
  const double scale = std::sqrt(target / phi0);
  // Overshoot by a hair so that the drawn diameters never overlap after scaling back.
  const double lambda = scale * (1.0 + 1e-9);
  Options options;
  options.reach_factor = lambda;
  Simulation sim(start, CollisionModel{}, options);
  const std::size_t n = sim.flowing_count();
  double mean_d = 0.0;
  std::unordered_map<std::uint32_t, double> radii;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    mean_d += 2.0 * sim.radius(i) / static_cast<double>(n);
    radii[sim.id(i)] = sim.radius(i);
  }
  const double t_now = temperature(sim);
  if (!(t_now > 0.0)) throw InputError("growth: the disks need velocities (temperature is 0)");
  sim.scale_velocities(std::sqrt(spec.temperature / t_now));
  const double rate = spec.speed * std::sqrt(spec.temperature) / mean_d;  // dr/dt / r0
  const double t_end = sim.time() + (lambda - 1.0) / rate;
  const std::uint64_t limit = 2000 * static_cast<std::uint64_t>(n);  // 0.80 takes ~100 per disk
  double chunk = 0.1 * mean_d / std::sqrt(spec.temperature);
  sim.set_growth_rate(rate);
  while (sim.time() < t_end) {
    const double t0 = sim.time();
    const std::uint64_t c0 = sim.collisions();
    sim.advance_to(std::min(t_end, t0 + chunk));
    if (sim.collisions() > limit)
      throw InputError("growth to packing fraction " + std::to_string(target) +
                       " stalled (jammed?); lower it or use a wider size distribution");
    const double per_disk =
        static_cast<double>(sim.collisions() - c0) / ((sim.time() - t0) * static_cast<double>(n));
    chunk = spec.rescale_every / std::max(per_disk, 1e-3);
    sim.scale_velocities(std::sqrt(spec.temperature / temperature(sim)));
  }
  sim.set_growth_rate(0.0);
  Configuration out = sim.configuration();
  scale_lengths(out, 1.0 / scale, radii);
  out.time = start.time;
  out.step = start.step;
  for (auto it = out.properties.begin(); it != out.properties.end();)
    it = it->first.rfind("eddm.", 0) == 0 ? out.properties.erase(it) : it + 1;
  return out;
}

}  // namespace granflow::eddm
