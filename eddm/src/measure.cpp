#include "granflow/eddm/measure.hpp"

#include <algorithm>

#include "granflow/geometry/strip.hpp"

namespace granflow::eddm {

StressTensor IntervalAverages::stress() const {
  return {kinetic.xx + collisional.xx, kinetic.xy + collisional.xy, kinetic.yx + collisional.yx,
          kinetic.yy + collisional.yy};
}

double IntervalAverages::compressibility(double area, std::size_t n) const {
  return stress().pressure() * area / (static_cast<double>(n) * temperature);
}

IntervalAverages interval_averages(const Simulation& sim, const CollisionTotals& a,
                                   const CollisionTotals& b) {
  IntervalAverages out;
  const double dt = b.time - a.time;
  const double area = sim.cell().flow_area();
  const std::size_t n = sim.flowing_count();
  double mass = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i)
    if (sim.body(i) == Body::kFlowing) mass += sim.mass(i);
  out.duration = dt;
  out.collisions = b.collisions - a.collisions;
  if (!(dt > 0.0) || n == 0) return out;
  out.collision_rate = static_cast<double>(out.collisions) / (dt * static_cast<double>(n));
  if (out.collisions)
    out.tc_elastic_fraction =
        static_cast<double>(b.tc_elastic - a.tc_elastic) / static_cast<double>(out.collisions);
  // Kinetic part: <sum m v v> - M u u, u = <sum m v> / M, all averaged over the interval.
  const double ux = (b.momentum_x - a.momentum_x) / (dt * mass);
  const double uy = (b.momentum_y - a.momentum_y) / (dt * mass);
  const double kxx = (b.kinetic_xx - a.kinetic_xx) / dt - mass * ux * ux;
  const double kxy = (b.kinetic_xy - a.kinetic_xy) / dt - mass * ux * uy;
  const double kyy = (b.kinetic_yy - a.kinetic_yy) / dt - mass * uy * uy;
  out.kinetic = {kxx / area, kxy / area, kxy / area, kyy / area};
  out.temperature = 0.5 * (kxx + kyy) / static_cast<double>(n);
  const double norm = 1.0 / (area * dt);
  out.collisional = {(b.virial_xx - a.virial_xx) * norm, (b.virial_xy - a.virial_xy) * norm,
                     (b.virial_yx - a.virial_yx) * norm, (b.virial_yy - a.virial_yy) * norm};
  // Walls (units.hpp): P = (F_top,y - F_bottom,y) / 2L, tau = s (F_bottom,x - F_top,x) / 2L.
  const double L = sim.cell().length, s = shear_sign(sim.walls());
  out.walls.pressure = 0.5 * ((b.top_y - a.top_y) - (b.bottom_y - a.bottom_y)) / (L * dt);
  out.walls.shear = 0.5 * s * ((b.bottom_x - a.bottom_x) - (b.top_x - a.top_x)) / (L * dt);
  return out;
}

double temperature(const Simulation& sim) {
  double m = 0.0, px = 0.0, py = 0.0, e = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    if (sim.body(i) != Body::kFlowing) continue;
    m += sim.mass(i);
    px += sim.mass(i) * sim.vx(i);
    py += sim.mass(i) * sim.vy(i);
    e += 0.5 * sim.mass(i) * (sim.vx(i) * sim.vx(i) + sim.vy(i) * sim.vy(i));
  }
  if (sim.flowing_count() == 0) return 0.0;
  return (e - 0.5 * (px * px + py * py) / m) / static_cast<double>(sim.flowing_count());
}

namespace {

/// Calls f(strip k, share of the disk's area) for every strip a disk (centre y, radius r)
/// reaches, periodic images included in a periodic box.
template <class F>
void for_each_strip(const Cell& cell, const std::vector<double>& edges, double y, double r, F f) {
  const double area = kPi * r * r;
  const double h = cell.periodic_y ? cell.box_height : 0.0;
  for (int image = cell.periodic_y ? -1 : 0; image <= (cell.periodic_y ? 1 : 0); ++image) {
    const double yc = y + image * h;
    const auto lo = std::upper_bound(edges.begin(), edges.end(), yc - r) - edges.begin();
    const auto hi = std::lower_bound(edges.begin(), edges.end(), yc + r) - edges.begin();
    for (auto k = std::max<std::ptrdiff_t>(lo - 1, 0);
         k < std::min<std::ptrdiff_t>(hi, static_cast<std::ptrdiff_t>(edges.size()) - 1); ++k) {
      const auto s = static_cast<std::size_t>(k);
      const double part = disk_strip_area(yc, r, edges[s], edges[s + 1]);
      if (part > 0.0) f(s, part / area);
    }
  }
}

}  // namespace

StripFields measure_strips(const Simulation& sim, const std::vector<double>& edges) {
  const Cell& cell = sim.cell();
  const std::size_t ns = edges.size() - 1;
  StripFields f;
  f.edges = edges;
  for (auto* v : {&f.phi, &f.u, &f.v, &f.temperature, &f.coordination, &f.kinetic_xx, &f.kinetic_xy,
                  &f.kinetic_yy, &f.contact_xx, &f.contact_xy, &f.contact_yx, &f.contact_yy})
    v->assign(ns, 0.0);
  std::vector<double> mass(ns, 0.0), weight(ns, 0.0);
  std::vector<double> ys(sim.size());
  for (std::size_t i = 0; i < sim.size(); ++i) ys[i] = cell.wrap_y(sim.y(i));
  for (std::size_t i = 0; i < sim.size(); ++i) {
    const double r = sim.radius(i), m = sim.mass(i);
    const bool flowing = sim.body(i) == Body::kFlowing;
    for_each_strip(cell, edges, ys[i], r, [&](std::size_t k, double w) {
      f.phi[k] += w * kPi * r * r;
      if (!flowing) return;
      mass[k] += w * m;
      weight[k] += w;
      f.u[k] += w * m * sim.vx(i);
      f.v[k] += w * m * sim.vy(i);
    });
  }
  for (std::size_t k = 0; k < ns; ++k) {
    f.u[k] = mass[k] > 0.0 ? f.u[k] / mass[k] : 0.0;
    f.v[k] = mass[k] > 0.0 ? f.v[k] / mass[k] : 0.0;
  }
  for (std::size_t i = 0; i < sim.size(); ++i) {
    if (sim.body(i) != Body::kFlowing) continue;
    const double m = sim.mass(i);
    for_each_strip(cell, edges, ys[i], sim.radius(i), [&](std::size_t k, double w) {
      const double cx = sim.vx(i) - f.u[k], cy = sim.vy(i) - f.v[k];
      f.kinetic_xx[k] += w * m * cx * cx;
      f.kinetic_xy[k] += w * m * cx * cy;
      f.kinetic_yy[k] += w * m * cy * cy;
      f.temperature[k] += 0.5 * w * m * (cx * cx + cy * cy);
    });
  }
  for (std::size_t k = 0; k < ns; ++k) {
    const double area = cell.length * (edges[k + 1] - edges[k]);
    f.phi[k] /= area;
    f.kinetic_xx[k] /= area;
    f.kinetic_xy[k] /= area;
    f.kinetic_yy[k] /= area;
    f.temperature[k] = weight[k] > 0.0 ? f.temperature[k] / weight[k] : 0.0;
  }
  return f;
}

}  // namespace granflow::eddm
