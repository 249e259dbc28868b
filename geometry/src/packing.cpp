#include "granflow/geometry/packing.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "granflow/geometry/error.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/strip.hpp"

namespace granflow {
namespace {

struct Disk {
  double x, y, r;
};

/// A wall layer in "height above its outer face" coordinates (h in [0, W]).
/// A closed row of disks touching each other and the face, then deposition at random x:
/// each dropped disk comes to rest on the first disk it meets (the highest contact).
std::vector<Disk> build_wall_layer(const WallCellSpec& spec, Rng& rng) {
  const double L = spec.length, W = spec.wall_thickness;
  const Cell cell{L};
  std::vector<Disk> layer;
  // Row on the face: neighbours both resting on the face touch at dx = 2 sqrt(r1 r2).
  std::vector<double> radii;
  const double r0 = 0.5 * spec.diameters.draw(rng);
  radii.push_back(r0);
  double x = 0.0;
  std::vector<double> xs{0.0};
  for (;;) {
    const double r_next = 0.5 * spec.diameters.draw(rng);
    const double step = 2.0 * std::sqrt(radii.back() * r_next);
    if (x + step + 2.0 * std::sqrt(r_next * r0) > L) break;
    x += step;
    xs.push_back(x);
    radii.push_back(r_next);
  }
  const double closing = 2.0 * std::sqrt(radii.back() * r0);
  const double excess = L - (x + closing);  // >= 0; shared out over all gaps
  const double spread = excess / static_cast<double>(radii.size());
  for (std::size_t k = 0; k < radii.size(); ++k)
    layer.push_back({xs[k] + spread * static_cast<double>(k), radii[k], radii[k]});
  // Deposition until a run of drops finds no room with its centre inside the layer.
  int misses = 0;
  while (misses < 4000) {
    const double r = 0.5 * spec.diameters.draw(rng);
    const double xd = L * uniform01(rng);
    double h = r;  // resting on the face
    for (const Disk& d : layer) {
      const double dx = cell.min_image_x(xd - d.x);
      const double reach = r + d.r;
      if (std::abs(dx) < reach) h = std::max(h, d.y + std::sqrt(reach * reach - dx * dx));
    }
    if (h <= W) {
      layer.push_back({xd, h, r});
      misses = 0;
    } else {
      ++misses;
    }
  }
  return layer;
}

/// Bins for overlap tests during random placement (cell side >= largest diameter).
class PlacementGrid {
 public:
  PlacementGrid(const Cell& cell, double y_lo, double y_hi, double side)
      : cell_(cell), y_lo_(y_lo) {
    nx_ = std::max(1, static_cast<int>(std::floor(cell.length / side)));
    ny_ = std::max(1, static_cast<int>(std::floor((y_hi - y_lo) / side)));
    sx_ = cell.length / nx_;
    sy_ = (y_hi - y_lo) / ny_;
    bins_.resize(static_cast<std::size_t>(nx_) * ny_);
  }
  void add(const Disk& d) {
    disks_.push_back(d);
    bins_[bin(d.x, d.y)].push_back(disks_.size() - 1);
  }
  bool overlaps(const Disk& d) const {
    const int cx = col(d.x), cy = row(d.y);
    for (int oy = -1; oy <= 1; ++oy) {
      int ry = cy + oy;
      if (cell_.periodic_y) ry = (ry + ny_) % ny_;
      if (ry < 0 || ry >= ny_) continue;
      for (int ox = -1; ox <= 1; ++ox) {
        const int rx = (cx + ox + nx_) % nx_;
        for (std::size_t k : bins_[static_cast<std::size_t>(ry) * nx_ + rx]) {
          const Disk& o = disks_[k];
          const double dx = cell_.min_image_x(d.x - o.x);
          const double dy = cell_.min_image_y(d.y - o.y);
          const double reach = d.r + o.r;
          if (dx * dx + dy * dy < reach * reach) return true;
        }
      }
    }
    return false;
  }

 private:
  int col(double x) const { return std::min(nx_ - 1, std::max(0, static_cast<int>(x / sx_))); }
  int row(double y) const {
    return std::min(ny_ - 1, std::max(0, static_cast<int>((y - y_lo_) / sy_)));
  }
  std::size_t bin(double x, double y) const {
    return static_cast<std::size_t>(row(y)) * nx_ + col(x);
  }
  Cell cell_;
  double y_lo_;
  int nx_, ny_;
  double sx_, sy_;
  std::vector<std::vector<std::size_t>> bins_;
  std::vector<Disk> disks_;
};

/// Random sequential addition of the given diameters (placed largest first) at uniform
/// positions drawn by `draw_position`; throws InputError after `max_tries` misses for one disk.
std::vector<Disk> random_sequential(
    std::vector<double> diameters, PlacementGrid& grid,
    const std::function<void(double r, double&, double&)>& draw_position,
    const std::string& context) {
  std::sort(diameters.begin(), diameters.end(), std::greater<double>());
  std::vector<Disk> placed;
  const int max_tries = 200000;
  for (double dia : diameters) {
    const double r = 0.5 * dia;
    int tries = 0;
    for (;; ++tries) {
      if (tries == max_tries)
        throw InputError(context + ": random placement found no room for disk " +
                         std::to_string(placed.size() + 1) + " of " +
                         std::to_string(diameters.size()) +
                         "; lower the packing fraction (random placement jams near 0.5) or "
                         "enlarge the cell");
      Disk d{0.0, 0.0, r};
      draw_position(r, d.x, d.y);
      if (!grid.overlaps(d)) {
        grid.add(d);
        placed.push_back(d);
        break;
      }
    }
  }
  return placed;
}

}  // namespace

Configuration make_wall_cell(const WallCellSpec& spec) {
  if (spec.flowing == 0) throw InputError("N (flowing disks) must be at least 1");
  if (!(spec.length > 3.0 * spec.diameters.max_diameter()))
    throw InputError("L must exceed three largest diameters, got " + std::to_string(spec.length));
  if (!(spec.wall_thickness >= 0.5 * spec.diameters.max_diameter()))
    throw InputError("W (wall thickness) must be at least half the largest diameter");
  Rng rng(spec.seed);
  double H = spec.height;
  const double area_flowing = static_cast<double>(spec.flowing) * spec.diameters.mean_area();
  if (H <= 0.0) {
    if (!(spec.packing_fraction > 0.0 && spec.packing_fraction < 1.0))
      throw InputError("packing fraction must lie in (0, 1), got " +
                       std::to_string(spec.packing_fraction));
    H = area_flowing / (spec.packing_fraction * spec.length);
  }
  if (H < 2.0 * spec.diameters.max_diameter())
    throw InputError("H must be at least two largest diameters, got " + std::to_string(H));

  Configuration config;
  config.diameters = spec.diameters;
  config.density = spec.diameters.density();
  Cell& cell = config.cell;
  cell.length = spec.length;
  cell.wall_thickness = spec.wall_thickness;
  cell.wall_bottom = spec.wall_thickness;
  cell.wall_top = spec.wall_thickness + H;
  const double W = spec.wall_thickness;

  const std::vector<Disk> bottom = build_wall_layer(spec, rng);
  const std::vector<Disk> top = build_wall_layer(spec, rng);
  const double y_lo = 0.0, y_hi = cell.wall_top + W;
  PlacementGrid grid(cell, y_lo, y_hi, spec.diameters.max_diameter());
  std::vector<Disk> walls_bottom, walls_top;
  for (const Disk& d : bottom) walls_bottom.push_back({d.x, d.y, d.r});
  for (const Disk& d : top) walls_top.push_back({d.x, y_hi - d.y, d.r});
  for (const Disk& d : walls_bottom) grid.add(d);
  for (const Disk& d : walls_top) grid.add(d);

  std::vector<double> diameters(spec.flowing);
  for (double& dia : diameters) dia = spec.diameters.draw(rng);
  const double yb = cell.wall_bottom, yt = cell.wall_top;
  const auto flowing = random_sequential(
      diameters, grid,
      [&](double, double& x, double& y) {
        x = spec.length * uniform01(rng);
        y = yb + (yt - yb) * uniform01(rng);
      },
      "wall cell of N = " + std::to_string(spec.flowing) + ", H = " + std::to_string(H));

  std::uint32_t next_id = 0;
  for (const Disk& d : flowing)
    config.particles.add(next_id++, Body::kFlowing, cell.wrap_x(d.x), d.y, d.r, config.density);
  for (const Disk& d : walls_bottom)
    config.particles.add(next_id++, Body::kBottomWall, cell.wrap_x(d.x), d.y, d.r, config.density);
  for (const Disk& d : walls_top)
    config.particles.add(next_id++, Body::kTopWall, cell.wrap_x(d.x), d.y, d.r, config.density);
  config.rng_state = rng_to_string(rng);
  return config;
}

Configuration cut_walls(const Configuration& packing, std::size_t flowing, double wall_thickness) {
  const Particles& p = packing.particles;
  if (packing.cell.periodic_y) throw InputError("cut_walls: the packing must have walls");
  if (!(wall_thickness > 0.0)) throw InputError("cut_walls: W must be positive");
  std::vector<std::size_t> order;  // flowing disks by centre height (ties by id)
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == Body::kFlowing) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return p.y[a] != p.y[b] ? p.y[a] < p.y[b] : p.id[a] < p.id[b];
  });
  const std::size_t m = order.size();
  const std::string have = "cut_walls: the packing has " + std::to_string(m) + " flowing disks, ";
  if (flowing == 0 || m < flowing + 2)
    throw InputError(have + "too few for N = " + std::to_string(flowing) + " and two walls");
  const std::size_t k = (m - flowing) / 2;
  const double face_bottom = 0.5 * (p.y[order[k - 1]] + p.y[order[k]]);
  const double face_top = 0.5 * (p.y[order[k + flowing - 1]] + p.y[order[k + flowing]]);
  const double W = wall_thickness;
  if (face_bottom - W < packing.cell.wall_bottom || face_top + W > packing.cell.wall_top)
    throw InputError(have + "too few to cut walls of thickness W = " + std::to_string(W) +
                     " on both sides of N = " + std::to_string(flowing) +
                     " from inside its flowing region");
  // New role of each old index: 0 dropped, else the body.
  std::vector<int> role(p.size(), 0);
  for (std::size_t r = 0; r < m; ++r) {
    const std::size_t i = order[r];
    if (r >= k && r < k + flowing)
      role[i] = 1;
    else if (r < k && p.y[i] >= face_bottom - W)
      role[i] = 2;
    else if (r >= k + flowing && p.y[i] <= face_top + W)
      role[i] = 3;
  }
  Configuration out;
  out.cell = packing.cell;
  out.cell.wall_thickness = W;
  out.cell.wall_bottom = W;
  const double shift = face_bottom - W;
  out.cell.wall_top = face_top - shift;
  out.diameters = packing.diameters;
  out.density = packing.density;
  out.time = packing.time;
  out.step = packing.step;
  out.rng_state = packing.rng_state;
  out.properties = packing.properties;
  std::vector<std::int64_t> new_id(p.size(), -1);
  std::uint32_t next = 0;
  const Body bodies[] = {Body::kFlowing, Body::kBottomWall, Body::kTopWall};
  // Behind each slab a closed row: disks of the mean diameter centred on the wall's outer
  // face, n = ceil(L / d) of them L / n apart (neighbours touch or overlap), so no grain can
  // leave the cell through a channel of the slab (a cut packing has them; wall-wall pairs
  // exert no force).
  const double d_row = packing.diameters.mean();
  const auto n_row = static_cast<std::size_t>(std::ceil(packing.cell.length / d_row));
  auto add_row = [&](Body body, double y) {
    for (std::size_t j = 0; j < n_row; ++j)
      out.particles.add(next++, body,
                        packing.cell.length * static_cast<double>(j) / static_cast<double>(n_row),
                        y, 0.5 * d_row, out.density);
  };
  for (int b = 1; b <= 3; ++b) {
    if (b == 3) add_row(Body::kBottomWall, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (role[i] != b) continue;
      const bool moving = b == 1;
      Particles& q = out.particles;
      q.x.push_back(p.x[i]);
      q.y.push_back(p.y[i] - shift);
      q.vx.push_back(moving ? p.vx[i] : 0.0);
      q.vy.push_back(moving ? p.vy[i] : 0.0);
      q.omega.push_back(moving ? p.omega[i] : 0.0);
      q.angle.push_back(p.angle[i]);
      q.radius.push_back(p.radius[i]);
      q.mass.push_back(p.mass[i]);
      q.inertia.push_back(p.inertia[i]);
      q.id.push_back(next);
      q.body.push_back(bodies[b - 1]);
      new_id[i] = next++;
    }
  }
  add_row(Body::kTopWall, out.cell.wall_top + W);
  // Springs by old id: the index of each old id, then the pairs that survive with a flowing
  // disk in them (wall-wall pairs exert no force).
  std::vector<std::size_t> index_of_id;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] >= index_of_id.size()) index_of_id.resize(p.id[i] + 1, p.size());
    index_of_id[p.id[i]] = i;
  }
  auto lookup = [&](std::uint32_t id) -> std::int64_t {
    return id < index_of_id.size() && index_of_id[id] < p.size() ? new_id[index_of_id[id]] : -1;
  };
  for (const ContactHistory& h : packing.history) {
    const std::int64_t a = lookup(h.lo), b = lookup(h.hi);
    if (a < 0 || b < 0) continue;
    const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b);
    if (ua >= flowing && ub >= flowing) continue;
    if (ua < ub)
      out.history.push_back({ua, ub, h.xi});
    else  // n = (r_lo - r_hi) / |r_lo - r_hi| flips, and with it t = (-n_y, n_x)
      out.history.push_back({ub, ua, -h.xi});
  }
  std::sort(out.history.begin(), out.history.end(),
            [](const ContactHistory& a, const ContactHistory& b) {
              return a.lo != b.lo ? a.lo < b.lo : a.hi < b.hi;
            });
  return out;
}

Configuration make_periodic_box(const BoxSpec& spec) {
  if (spec.count == 0) throw InputError("N must be at least 1");
  const double phi = spec.packing_fraction;
  if (!(phi > 0.0 && phi < 0.9))
    throw InputError("packing fraction must lie in (0, 0.9), got " + std::to_string(phi));
  Rng rng(spec.seed);
  Configuration config;
  config.diameters = spec.diameters;
  config.density = spec.diameters.density();
  std::vector<double> diameters(spec.count);
  for (double& dia : diameters) dia = spec.diameters.draw(rng);
  double area = 0.0;
  for (double dia : diameters) area += 0.25 * kPi * dia * dia;
  Cell& cell = config.cell;
  cell.periodic_y = true;
  std::vector<Disk> disks;
  const double d_max = spec.diameters.max_diameter();
  if (phi <= 0.45) {
    cell.length = std::sqrt(area / (phi * spec.aspect));
    cell.box_height = cell.length * spec.aspect;
    PlacementGrid grid(cell, 0.0, cell.box_height, d_max);
    disks = random_sequential(
        diameters, grid,
        [&](double, double& x, double& y) {
          x = cell.length * uniform01(rng);
          y = cell.box_height * uniform01(rng);
        },
        "periodic box of N = " + std::to_string(spec.count));
  } else {
    // Triangular lattice: rows of `cols` sites spaced a, rows spaced a sqrt(3)/2, an even
    // number of rows so the lattice is periodic in y; N of the sites filled at random. A
    // square box needs cols a = rows a sqrt(3)/2, so rows = sqrt(N / (sqrt(3)/2)).
    int rows =
        2 * std::max(
                1, static_cast<int>(std::round(
                       std::sqrt(static_cast<double>(spec.count) / (0.5 * std::sqrt(3.0))) / 2.0)));
    int cols = static_cast<int>(std::ceil(static_cast<double>(spec.count) / rows));
    const double a = std::sqrt(area / (phi * cols * rows * std::sqrt(3.0) / 2.0));
    if (a < d_max)
      throw InputError("packing fraction " + std::to_string(phi) +
                       " is too dense for a lattice start with largest diameter " +
                       std::to_string(d_max) + "; lower it or use a narrower size distribution");
    cell.length = cols * a;
    cell.box_height = rows * a * std::sqrt(3.0) / 2.0;
    std::vector<std::size_t> sites(static_cast<std::size_t>(rows) * cols);
    for (std::size_t k = 0; k < sites.size(); ++k) sites[k] = k;
    for (std::size_t k = sites.size(); k > 1; --k)  // Fisher-Yates with our own uniform01
      std::swap(sites[k - 1],
                sites[static_cast<std::size_t>(uniform01(rng) * static_cast<double>(k))]);
    for (std::size_t k = 0; k < spec.count; ++k) {
      const int row = static_cast<int>(sites[k] / cols), col = static_cast<int>(sites[k] % cols);
      disks.push_back({(col + 0.5 * (row % 2) + 0.25) * a, (row + 0.5) * a * std::sqrt(3.0) / 2.0,
                       0.5 * diameters[k]});
    }
  }
  std::uint32_t next_id = 0;
  for (const Disk& d : disks)
    config.particles.add(next_id++, Body::kFlowing, cell.wrap_x(d.x), cell.wrap_y(d.y), d.r,
                         config.density);
  config.rng_state = rng_to_string(rng);
  return config;
}

Configuration tile_x(const Configuration& config, int copies) {
  if (copies < 1) throw InputError("tile_x: copies must be at least 1");
  Configuration out = config;
  out.particles = Particles{};
  out.history.clear();
  out.fx.clear();
  out.fy.clear();
  out.torque.clear();
  out.list_x.clear();
  out.list_y.clear();
  out.cell.length = config.cell.length * copies;
  std::uint32_t max_id = 0;
  for (std::uint32_t id : config.particles.id) max_id = std::max(max_id, id);
  const Particles& p = config.particles;
  for (int k = 0; k < copies; ++k) {
    const std::uint32_t offset = static_cast<std::uint32_t>(k) * (max_id + 1);
    const double dx = k * config.cell.length;
    for (std::size_t i = 0; i < p.size(); ++i) {
      Particles& q = out.particles;
      q.x.push_back(config.cell.wrap_x(p.x[i]) + dx);
      q.y.push_back(p.y[i]);
      q.vx.push_back(p.vx[i]);
      q.vy.push_back(p.vy[i]);
      q.omega.push_back(p.omega[i]);
      q.angle.push_back(p.angle[i]);
      q.radius.push_back(p.radius[i]);
      q.mass.push_back(p.mass[i]);
      q.inertia.push_back(p.inertia[i]);
      q.id.push_back(p.id[i] + offset);
      q.body.push_back(p.body[i]);
      if (!config.fx.empty()) {
        out.fx.push_back(config.fx[i]);
        out.fy.push_back(config.fy[i]);
        out.torque.push_back(config.torque[i]);
      }
    }
    for (const ContactHistory& h : config.history)
      out.history.push_back({h.lo + offset, h.hi + offset, h.xi});
  }
  // A contact across the original cell's periodic boundary now joins copy k to copy k+1:
  // its spring is carried only approximately (kept on the pair inside copy k). That is fine
  // for a benchmark start; the forces are recomputed from the next step on.
  return out;
}

double global_packing_fraction(const Configuration& config) {
  const Cell& c = config.cell;
  const Particles& p = config.particles;
  double area = 0.0;
  if (c.periodic_y) {
    for (std::size_t i = 0; i < p.size(); ++i) area += kPi * p.radius[i] * p.radius[i];
  } else {
    for (std::size_t i = 0; i < p.size(); ++i)
      area += disk_strip_area(p.y[i], p.radius[i], c.wall_bottom, c.wall_top);
  }
  return area / c.flow_area();
}

double min_surface_gap(const Configuration& config) {
  const Cell& c = config.cell;
  const Particles& p = config.particles;
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = c.min_image_x(p.x[i] - p.x[j]);
      const double dy = c.min_image_y(p.y[i] - p.y[j]);
      gap = std::min(gap, std::sqrt(dx * dx + dy * dy) - p.radius[i] - p.radius[j]);
    }
  return gap;
}

}  // namespace granflow
