#include "granflow/engine/measure.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "granflow/geometry/strip.hpp"

namespace granflow {
namespace {

/// Index range of strips [first, last) that a y-interval [lo, hi] can touch.
std::pair<std::size_t, std::size_t> strip_range(const std::vector<double>& edges, double lo,
                                                double hi) {
  const auto first = std::upper_bound(edges.begin(), edges.end(), lo) - edges.begin();
  const auto last = std::lower_bound(edges.begin(), edges.end(), hi) - edges.begin();
  const std::size_t nstrip = edges.size() - 1;
  std::size_t a = first == 0 ? 0 : static_cast<std::size_t>(first - 1);
  std::size_t b = std::min(nstrip, static_cast<std::size_t>(last));
  return {a, std::max(a, b)};
}

/// The strip holding height y, or edges.size() if none.
std::size_t strip_of(const std::vector<double>& edges, double y) {
  if (y < edges.front() || y >= edges.back()) return edges.size();
  return static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), y) - edges.begin()) -
         1;
}

/// Vertical offsets of the periodic images of an object spanning [lo, hi] that can meet the
/// strips: just {0} in a walled cell.
std::vector<double> images(const Cell& cell, double lo, double hi,
                           const std::vector<double>& edges) {
  std::vector<double> out{0.0};
  if (!cell.periodic_y) return out;
  const double h = cell.box_height;
  if (lo - h < edges.back() && hi - h > edges.front()) out.push_back(-h);
  if (lo + h < edges.back() && hi + h > edges.front()) out.push_back(h);
  return out;
}

}  // namespace

WallStress wall_stress(const Simulation& sim) {
  const WallState& w = sim.walls();
  const double L = sim.cell().length, s = shear_sign(w);
  WallStress out;
  out.pressure = 0.5 * (w.top_fy - w.bottom_fy) / L;
  out.shear = 0.5 * (-s * w.top_fx + s * w.bottom_fx) / L;
  return out;
}

StressTensor global_stress(const Simulation& sim) {
  const Particles& p = sim.particles();
  StressTensor s;
  double px = 0.0, py = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == Body::kFlowing) {
      px += p.mass[i] * p.vx[i];
      py += p.mass[i] * p.vy[i];
      mass += p.mass[i];
    }
  const double ux = mass > 0.0 ? px / mass : 0.0, uy = mass > 0.0 ? py / mass : 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == Body::kFlowing) {
      const double cx = p.vx[i] - ux, cy = p.vy[i] - uy;
      s.xx += p.mass[i] * cx * cx;
      s.xy += p.mass[i] * cx * cy;
      s.yx += p.mass[i] * cx * cy;
      s.yy += p.mass[i] * cy * cy;
    }
  for (const ContactRecord& c : sim.contacts()) {
    s.xx += c.fx * c.lx;
    s.xy += c.fx * c.ly;
    s.yx += c.fy * c.lx;
    s.yy += c.fy * c.ly;
  }
  const double area = sim.cell().flow_area();
  s.xx /= area;
  s.xy /= area;
  s.yx /= area;
  s.yy /= area;
  return s;
}

std::vector<Fabric> strip_fabrics(const Simulation& sim, const std::vector<double>& edges) {
  if (sim.contacts_step() != sim.steps())
    throw std::logic_error("contact_fabric: the contacts of the last step were not recorded");
  if (edges.size() < 2) throw std::logic_error("strip_fabrics: fewer than two edges");
  const Particles& p = sim.particles();
  std::vector<FabricSum> sums(edges.size() - 1);
  for (const ContactRecord& c : sim.contacts()) {
    // Midpoint of the branch vector r_i - r_j, from disk j (minimum image), in the box.
    double y = p.y[c.j] + 0.5 * c.ly;
    if (sim.cell().periodic_y) y -= sim.cell().box_height * std::floor(y / sim.cell().box_height);
    const auto above = std::upper_bound(edges.begin(), edges.end(), y);  // first edge > y
    if (above == edges.begin() || above == edges.end()) continue;        // outside [e0, e_n)
    sums[static_cast<std::size_t>(above - edges.begin()) - 1].add(c.lx, c.ly);
  }
  std::vector<Fabric> out;
  out.reserve(sums.size());
  for (const FabricSum& f : sums) out.push_back(f.result());
  return out;
}

Fabric contact_fabric(const Simulation& sim, double y0, double y1) {
  return strip_fabrics(sim, {y0, y1})[0];
}

double mean_coordination(const Simulation& sim) {
  const Particles& p = sim.particles();
  double ends = 0.0;
  for (const ContactRecord& c : sim.contacts()) {
    ends += p.body[c.i] == Body::kFlowing;
    ends += p.body[c.j] == Body::kFlowing;
  }
  return sim.flowing_count() ? ends / static_cast<double>(sim.flowing_count()) : 0.0;
}

double shear_rate_in(const std::vector<double>& centres, const std::vector<double>& u, double lo,
                     double hi) {
  std::vector<double> ys, us;
  for (std::size_t k = 0; k < centres.size(); ++k)
    if (centres[k] >= lo && centres[k] <= hi) {
      ys.push_back(centres[k]);
      us.push_back(u[k]);
    }
  if (ys.size() < 2) return 0.0;
  double c0, c1, cov00, cov01, cov11, sumsq;
  gsl_fit_linear(ys.data(), 1, us.data(), 1, ys.size(), &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  return c1;
}

StripFields measure_strips(const Simulation& sim, const std::vector<double>& edges) {
  if (sim.contacts_step() != sim.steps())
    throw std::logic_error("measure_strips needs the contacts of the last step (record_contacts)");
  const Particles& p = sim.particles();
  const Cell& cell = sim.cell();
  const std::size_t ns = edges.size() - 1;
  StripFields f;
  f.edges = edges;
  for (auto* v : {&f.phi, &f.u, &f.v, &f.temperature, &f.coordination, &f.kinetic_xx, &f.kinetic_xy,
                  &f.kinetic_yy, &f.contact_xx, &f.contact_xy, &f.contact_yx, &f.contact_yy})
    v->assign(ns, 0.0);
  std::vector<double> mass(ns, 0.0), weight(ns, 0.0), centres(ns, 0.0);
  // Pass 1: area, mass-weighted mean velocity.
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i], area = kPi * r * r;
    for (double shift : images(cell, p.y[i] - r, p.y[i] + r, edges)) {
      const double yc = p.y[i] + shift;
      const auto [a, b] = strip_range(edges, yc - r, yc + r);
      for (std::size_t k = a; k < b; ++k) {
        const double part = disk_strip_area(yc, r, edges[k], edges[k + 1]);
        f.phi[k] += part;
        if (p.body[i] != Body::kFlowing) continue;
        const double w = part / area;
        mass[k] += w * p.mass[i];
        weight[k] += w;
        f.u[k] += w * p.mass[i] * p.vx[i];
        f.v[k] += w * p.mass[i] * p.vy[i];
      }
    }
  }
  for (std::size_t k = 0; k < ns; ++k) {
    f.u[k] = mass[k] > 0.0 ? f.u[k] / mass[k] : 0.0;
    f.v[k] = mass[k] > 0.0 ? f.v[k] / mass[k] : 0.0;
  }
  // Pass 2: fluctuations about the strip's mean flow.
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] != Body::kFlowing) continue;
    const double r = p.radius[i], area = kPi * r * r;
    for (double shift : images(cell, p.y[i] - r, p.y[i] + r, edges)) {
      const double yc = p.y[i] + shift;
      const auto [a, b] = strip_range(edges, yc - r, yc + r);
      for (std::size_t k = a; k < b; ++k) {
        const double w = disk_strip_area(yc, r, edges[k], edges[k + 1]) / area;
        const double cx = p.vx[i] - f.u[k], cy = p.vy[i] - f.v[k];
        f.kinetic_xx[k] += w * p.mass[i] * cx * cx;
        f.kinetic_xy[k] += w * p.mass[i] * cx * cy;
        f.kinetic_yy[k] += w * p.mass[i] * cy * cy;
        f.temperature[k] += 0.5 * w * p.mass[i] * (cx * cx + cy * cy);
      }
    }
    const std::size_t home = strip_of(edges, p.y[i]);
    if (home < ns) centres[home] += 1.0;
  }
  // Contacts: stress along the branch vector, coordination by centre.
  for (const ContactRecord& c : sim.contacts()) {
    const double lo = std::min(p.y[c.i], p.y[c.i] - c.ly), hi = std::max(p.y[c.i], p.y[c.i] - c.ly);
    for (double shift : images(cell, lo, hi, edges)) {
      const double yi = p.y[c.i] + shift, yj = yi - c.ly;
      const auto [a, b] = strip_range(edges, std::min(yi, yj), std::max(yi, yj));
      for (std::size_t k = a; k < b; ++k) {
        const double share = segment_strip_fraction(yj, yi, edges[k], edges[k + 1]);
        f.contact_xx[k] += share * c.fx * c.lx;
        f.contact_xy[k] += share * c.fx * c.ly;
        f.contact_yx[k] += share * c.fy * c.lx;
        f.contact_yy[k] += share * c.fy * c.ly;
      }
    }
    for (std::uint32_t end : {c.i, c.j}) {
      if (p.body[end] != Body::kFlowing) continue;
      const std::size_t home = strip_of(edges, p.y[end]);
      if (home < ns) f.coordination[home] += 1.0;
    }
  }
  for (std::size_t k = 0; k < ns; ++k) {
    const double area = cell.length * (edges[k + 1] - edges[k]);
    f.phi[k] /= area;
    for (auto* v : {&f.kinetic_xx, &f.kinetic_xy, &f.kinetic_yy, &f.contact_xx, &f.contact_xy,
                    &f.contact_yx, &f.contact_yy})
      (*v)[k] /= area;
    f.temperature[k] = weight[k] > 0.0 ? f.temperature[k] / weight[k] : 0.0;
    f.coordination[k] = centres[k] > 0.0 ? f.coordination[k] / centres[k] : 0.0;
  }
  return f;
}

}  // namespace granflow
