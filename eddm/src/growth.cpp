#include "granflow/eddm/growth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_map>

#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/strip.hpp"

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

/// Grows every radius of \a sim by \a lambda (from now), holding the temperature of the
/// flowing disks at spec.temperature by rescaling; throws InputError naming \a target if the
/// growth stalls (jamming).
void grow(Simulation& sim, double lambda, const GrowthSpec& spec, double mean_d, double target) {
  const std::size_t n = sim.flowing_count();
  const double t_now = temperature(sim);
  if (!(t_now > 0.0)) throw InputError("growth: the disks need velocities (temperature is 0)");
  sim.scale_velocities(std::sqrt(spec.temperature / t_now));
  const double rate = spec.speed * std::sqrt(spec.temperature) / mean_d;  // dr/dt / r0
  const double t_end = sim.time() + (lambda - 1.0) / rate;
  const std::uint64_t limit =
      sim.collisions() + 2000 * static_cast<std::uint64_t>(n);  // 0.80 takes ~100 per disk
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
  grow(sim, lambda, spec, mean_d, target);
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

namespace granflow::eddm {
namespace {

/// Random sequential addition of disks of radii \a radii (placed largest first, in the given
/// order otherwise) at centres in [y_lo + r, y_hi - r] x [0, L), avoiding \a fixed and each
/// other. Brute force over a coarse grid of the placed disks.
std::vector<std::array<double, 2>> place_between(const Cell& cell, double y_lo, double y_hi,
                                                 const std::vector<double>& radii,
                                                 const Particles& fixed, Rng& rng) {
  struct Placed {
    double x, y, r;
  };
  const double side = 2.0 * *std::max_element(radii.begin(), radii.end()) + 1.0;
  const int nx = std::max(1, static_cast<int>(cell.length / side));
  const double y0 = y_lo - 2.0 * side;
  const int ny = std::max(1, static_cast<int>((y_hi - y0 + 2.0 * side) / side) + 1);
  std::vector<std::vector<Placed>> bins(static_cast<std::size_t>(nx * ny));
  auto bin_of = [&](double x, double y) {
    const int cx = std::min(nx - 1, std::max(0, static_cast<int>(x / (cell.length / nx))));
    const int cy = std::min(ny - 1, std::max(0, static_cast<int>((y - y0) / side)));
    return std::pair{cx, cy};
  };
  auto add = [&](const Placed& d) {
    const auto [cx, cy] = bin_of(d.x, d.y);
    bins[static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(cx)]
        .push_back(d);
  };
  double r_fixed = 0.0;
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    add({cell.wrap_x(fixed.x[i]), fixed.y[i], fixed.radius[i]});
    r_fixed = std::max(r_fixed, fixed.radius[i]);
  }
  if (2.0 * r_fixed > side) throw InputError("grow_wall_cell: wall disks larger than the flowing");
  auto free = [&](const Placed& d) {
    const auto [cx, cy] = bin_of(d.x, d.y);
    for (int oy = -1; oy <= 1; ++oy) {
      const int ry = cy + oy;
      if (ry < 0 || ry >= ny) continue;
      for (int ox = -1; ox <= 1; ++ox) {
        const int rx = (cx + ox + nx) % nx;
        for (const Placed& o : bins[static_cast<std::size_t>(ry) * static_cast<std::size_t>(nx) +
                                    static_cast<std::size_t>(rx)]) {
          const double dx = cell.min_image_x(d.x - o.x), dy = d.y - o.y;
          if (dx * dx + dy * dy < (d.r + o.r) * (d.r + o.r)) return false;
        }
      }
    }
    return true;
  };
  std::vector<std::size_t> order(radii.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });
  std::vector<std::array<double, 2>> out(radii.size());
  for (std::size_t k : order) {
    const double r = radii[k];
    for (int tries = 0;; ++tries) {
      if (tries == 200000)
        throw InputError("grow_wall_cell: random placement found no room for a disk");
      const Placed d{cell.length * uniform01(rng),
                     y_lo + r + (y_hi - y_lo - 2.0 * r) * uniform01(rng), r};
      if (!free(d)) continue;
      add(d);
      out[k] = {d.x, d.y};
      break;
    }
  }
  return out;
}

}  // namespace

Configuration grow_wall_cell(const WallCellSpec& cell_spec, double packing_fraction,
                             const GrowthSpec& spec) {
  if (!(packing_fraction > 0.4 && packing_fraction < 0.86))
    throw InputError("phi_G: target " + std::to_string(packing_fraction) +
                     " must lie in (0.4, 0.86)");
  if (!(spec.speed > 0.0) || !(spec.temperature > 0.0) || !(spec.rescale_every >= 1.0))
    throw InputError("growth: speed and temperature must be positive, rescale_every >= 1");
  if (cell_spec.flowing == 0) throw InputError("N (flowing disks) must be at least 1");
  // 1. The walls of make_wall_cell at a provisional height, then H from phi_G.
  WallCellSpec walls_spec = cell_spec;
  walls_spec.flowing = 1;
  walls_spec.height = 4.0 * cell_spec.diameters.max_diameter();
  Configuration c = make_wall_cell(walls_spec);
  Rng rng = rng_from_string(c.rng_state);
  std::vector<double> radii(cell_spec.flowing);
  double area = 0.0;
  for (double& r : radii) {
    r = 0.5 * cell_spec.diameters.draw(rng);
    area += kPi * r * r;
  }
  Particles walls;
  const Particles& p = c.particles;
  const double yb = c.cell.wall_bottom;
  double inside = 0.0;  // wall area reaching into the flowing region
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] == Body::kFlowing) continue;
    const bool top = p.body[i] == Body::kTopWall;
    inside += top ? disk_strip_area(p.y[i], p.radius[i], -1e300, c.cell.wall_top)
                  : disk_strip_area(p.y[i], p.radius[i], yb, 1e300);
  }
  const double H = (area + inside) / (packing_fraction * c.cell.length);
  const double shift = yb + H - c.cell.wall_top;
  c.cell.wall_top += shift;
  std::uint32_t next_id = static_cast<std::uint32_t>(cell_spec.flowing);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] == Body::kFlowing) continue;
    const double y = p.body[i] == Body::kTopWall ? p.y[i] + shift : p.y[i];
    walls.add(next_id++, p.body[i], p.x[i], y, p.radius[i], c.density);
  }
  // 2. Everything shrunk by lambda, the flowing disks placed at random between the walls.
  const double lambda = std::sqrt(packing_fraction / 0.4);
  Particles shrunk = walls;
  for (double& r : shrunk.radius) r /= lambda;
  std::vector<double> small(radii);
  for (double& r : small) r /= lambda;
  const auto at = place_between(c.cell, yb, c.cell.wall_top, small, shrunk, rng);
  Particles all;
  for (std::size_t k = 0; k < radii.size(); ++k) {
    all.add(static_cast<std::uint32_t>(k), Body::kFlowing, c.cell.wrap_x(at[k][0]), at[k][1],
            radii[k], c.density);  // mass and inertia of the drawn radius
    all.radius.back() = small[k];
  }
  for (std::size_t i = 0; i < shrunk.size(); ++i) {
    all.add(shrunk.id[i], shrunk.body[i], c.cell.wrap_x(shrunk.x[i]), shrunk.y[i], walls.radius[i],
            c.density);
    all.radius.back() = shrunk.radius[i];
  }
  for (std::size_t i = 0; i < radii.size(); ++i) {
    all.vx[i] = 2.0 * uniform01(rng) - 1.0;
    all.vy[i] = 2.0 * uniform01(rng) - 1.0;
  }
  c.particles = std::move(all);
  c.walls = WallState{};
  c.rng_state = rng_to_string(rng);
  // 3. Growth back to the drawn radii (a hair beyond, so setting them exactly leaves gaps).
  const double grow_by = lambda * (1.0 + 1e-9);
  Options options;
  options.reach_factor = grow_by;
  Simulation sim(c, CollisionModel{}, options);
  double mean_d = 0.0;
  for (double r : radii) mean_d += 2.0 * r / static_cast<double>(radii.size());
  grow(sim, grow_by, spec, mean_d, packing_fraction);
  sim.set_growth_rate(0.0);
  sim.synchronize();
  sim.scale_velocities(std::sqrt(spec.temperature / temperature(sim)));
  Configuration out = sim.configuration();
  std::unordered_map<std::uint32_t, double> drawn;
  for (std::size_t k = 0; k < radii.size(); ++k) drawn[static_cast<std::uint32_t>(k)] = radii[k];
  for (std::size_t i = 0; i < walls.size(); ++i) drawn[walls.id[i]] = walls.radius[i];
  Particles& q = out.particles;
  double px = 0.0, py = 0.0, m = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    q.radius[i] = drawn.at(q.id[i]);
    if (q.body[i] != Body::kFlowing) continue;
    px += q.mass[i] * q.vx[i];
    py += q.mass[i] * q.vy[i];
    m += q.mass[i];
  }
  for (std::size_t i = 0; i < q.size(); ++i)
    if (q.body[i] == Body::kFlowing) {
      q.vx[i] -= px / m;
      q.vy[i] -= py / m;
    }
  out.time = 0.0;
  out.step = 0;
  for (auto it = out.properties.begin(); it != out.properties.end();)
    it = it->first.rfind("eddm.", 0) == 0 ? out.properties.erase(it) : it + 1;
  out.set_property("made_by", "grow_wall_cell");
  return out;
}

}  // namespace granflow::eddm
