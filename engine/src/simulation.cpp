#include "granflow/engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "granflow/engine/contact_law.hpp"
#include "granflow/geometry/error.hpp"
#include "pair_kernel.hpp"

namespace granflow {
namespace {

inline std::uint64_t pair_key(std::uint32_t lo, std::uint32_t hi) {
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

bool by_key(const ContactHistory& a, const ContactHistory& b) {
  return pair_key(a.lo, a.hi) < pair_key(b.lo, b.hi);
}

template <typename T>
void permute_vector(std::vector<T>& v, const std::vector<std::uint32_t>& order,
                    std::vector<T>& tmp) {
  tmp.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
  v.swap(tmp);
}

/// First half kick and drift of every disk; zeroes the forces for their next sum. Returns
/// true if a disk has moved farther than sqrt(limit) from its list position (or is NaN).
/// Separate arrays (restrict) so the loop vectorises.
bool kick_drift(std::size_t n, double half, double dt, double limit, double* __restrict x,
                double* __restrict y, double* __restrict vx, double* __restrict vy,
                double* __restrict w, double* __restrict angle, double* __restrict fx,
                double* __restrict fy, double* __restrict tq, const double* __restrict im,
                const double* __restrict ii, const double* __restrict lx,
                const double* __restrict ly) {
  int stale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += half * fx[i] * im[i];
    vy[i] += half * fy[i] * im[i];
    w[i] += half * tq[i] * ii[i];
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    angle[i] += dt * w[i];
    fx[i] = 0.0;
    fy[i] = 0.0;
    tq[i] = 0.0;
    const double ex = x[i] - lx[i], ey = y[i] - ly[i];
    stale |= !(ex * ex + ey * ey <= limit);  // also true for NaN
  }
  return stale != 0;
}

/// Second half kick of every disk.
void kick(std::size_t n, double half, double* __restrict vx, double* __restrict vy,
          double* __restrict w, const double* __restrict fx, const double* __restrict fy,
          const double* __restrict tq, const double* __restrict im, const double* __restrict ii) {
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += half * fx[i] * im[i];
    vy[i] += half * fy[i] * im[i];
    w[i] += half * tq[i] * ii[i];
  }
}

}  // namespace

SimulationOptions::PairKernel parse_pair_kernel(const std::string& text, const std::string& key) {
  using K = SimulationOptions::PairKernel;
  if (text == "auto") return K::kAuto;
  if (text == "scalar") return K::kScalar;
  if (text == "split") return K::kSplit;
  if (text == "avx2") return K::kAvx2;
  throw InputError(key + ": '" + text +
                   "' is not a pair kernel; allowed: auto, scalar, split, avx2");
}

bool avx2_available() { return kernel::avx2_available(); }

Simulation::Simulation(Configuration config, const ContactModel& model,
                       const SimulationOptions& options)
    : model_(model), options_(options) {
  config.validate("configuration");
  model_.material.validate();
  kernel_ = options_.pair_kernel;
  // Measured (granflow bench engine, the kernel table): on the AMD EPYC this was tuned on
  // the scalar loop is the fastest, the split loop 0.63-0.78x and its AVX2 form 0.79-0.98x
  // of it; auto is the scalar loop until a processor says otherwise.
  if (kernel_ == SimulationOptions::PairKernel::kAuto)
    kernel_ = SimulationOptions::PairKernel::kScalar;
  if (kernel_ == SimulationOptions::PairKernel::kAvx2 && !kernel::avx2_available())
    throw InputError(
        "pair kernel avx2: this processor (or build) has no AVX2; use auto, "
        "split or scalar");
  if (!(options_.skin > 0.0))
    throw InputError("skin must be positive, got " + std::to_string(options_.skin));
  cell_ = config.cell;
  diameters_ = config.diameters;
  density_ = config.density;
  p_ = std::move(config.particles);
  walls_ = config.walls;
  time_ = config.time;
  step_ = config.step;
  rng_state_ = config.rng_state;
  properties_ = config.properties;
  const std::size_t n = p_.size();
  flowing_ = p_.count(Body::kFlowing);
  inv_mass_.resize(n);
  inv_inertia_.resize(n);
  double m_min = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool free = p_.body[i] == Body::kFlowing;
    inv_mass_[i] = free ? 1.0 / p_.mass[i] : 0.0;
    inv_inertia_[i] = free ? 1.0 / p_.inertia[i] : 0.0;
    if (!free) p_.omega[i] = 0.0;
    if (free) m_min = m_min == 0.0 ? p_.mass[i] : std::min(m_min, p_.mass[i]);
  }
  // The lightest pair must still be resolved: its collision must last at least 5 steps.
  if (m_min > 0.0) {
    const double t_min = model_.pair_collision_time(0.5 * m_min);
    if (model_.dt > 0.2 * t_min) {
      std::ostringstream msg;
      msg << rule_of(material_rules(), "dt_fraction").name() << ": the time step " << model_.dt
          << " is too large for the stiffness: a collision of the two lightest grains lasts "
          << t_min << " and needs dt <= " << 0.2 * t_min << "; lower dt_fraction or k_n";
      throw InputError(msg.str());
    }
  }
  const bool restart = !config.fx.empty();
  fx_ = restart ? config.fx : std::vector<double>(n, 0.0);
  fy_ = restart ? config.fy : std::vector<double>(n, 0.0);
  torque_ = restart ? config.torque : std::vector<double>(n, 0.0);
  index_walls();
  apply_wall_velocities();
  std::sort(config.history.begin(), config.history.end(), by_key);
  if (options_.reference) {
    for (const ContactHistory& h : config.history) reference_history_[pair_key(h.lo, h.hi)] = h.xi;
    list_x_ = p_.x;  // unused by the reference path, which never rebuilds
    list_y_ = p_.y;
  } else if (!config.list_x.empty()) {
    // Restart: rebuild exactly the list of the interrupted run, from its build positions.
    list_x_ = config.list_x;
    list_y_ = config.list_y;
    build_pair_list(list_x_, list_y_, config.history);
  } else {
    rebuild_with(config.history);
  }
  // A new configuration needs the forces of its initial state; like LAMMPS's setup, this
  // evaluation does not advance the tangential springs.
  if (!restart) compute_forces(0.0);
  if (record_) contacts_step_ = step_;
}

void Simulation::index_walls() {
  bottom_.clear();
  top_.clear();
  top_mass_ = 0.0;
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    if (p_.body[i] == Body::kBottomWall) bottom_.push_back(i);
    if (p_.body[i] == Body::kTopWall) {
      top_.push_back(i);
      top_mass_ += p_.mass[i];
    }
  }
}

void Simulation::apply_wall_velocities() {
  for (std::uint32_t i : bottom_) {
    p_.vx[i] = walls_.bottom_vx;
    p_.vy[i] = 0.0;
  }
  // The top wall moves in y only under pressure control; its velocity stays in the state
  // either way, so a restarted compression continues exactly.
  const double top_vy = pressure_control_ || gap_control_ ? walls_.top_vy : 0.0;
  for (std::uint32_t i : top_) {
    p_.vx[i] = walls_.top_vx;
    p_.vy[i] = top_vy;
  }
}

void Simulation::set_wall_speed(double top_vx) {
  walls_.top_vx = top_vx;
  walls_.bottom_vx = -top_vx;
  apply_wall_velocities();
}

void Simulation::set_pressure_control(bool enabled, double pressure, double speed_limit) {
  pressure_control_ = enabled;
  pressure_ = pressure;
  wall_speed_limit_ = speed_limit;
  if (!enabled) walls_.top_vy = 0.0;  // frozen: from here on the volume is constant
  apply_wall_velocities();
}

void Simulation::set_gap_control(bool enabled, double wall_top, double speed) {
  if (enabled && pressure_control_) set_pressure_control(false);
  gap_control_ = enabled;
  gap_target_ = wall_top;
  gap_speed_ = speed;
  if (!enabled) walls_.top_vy = 0.0;
  apply_wall_velocities();
}

void Simulation::kick_top_wall(double half_dt) {
  if (top_mass_ <= 0.0) return;
  // The grains push the wall up with top_fy; the imposed stress pushes it down with P_e L.
  double v = walls_.top_vy + half_dt * (walls_.top_fy - pressure_ * cell_.length) / top_mass_;
  walls_.top_vy = std::max(-wall_speed_limit_, std::min(wall_speed_limit_, v));
  for (std::uint32_t i : top_) p_.vy[i] = walls_.top_vy;
}

void Simulation::set_shear_rate_follow(double shear_rate) { follow_rate_ = shear_rate; }

void Simulation::set_gravity(double gx, double gy) {
  gravity_x_ = gx;
  gravity_y_ = gy;
}

double Simulation::reduced_mass(std::uint32_t i, std::uint32_t j) const {
  const bool wi = p_.body[i] != Body::kFlowing, wj = p_.body[j] != Body::kFlowing;
  // Restitution convention: a wall has infinite mass, so a wall contact bounces with e_n.
  // LAMMPS convention: the wall disk's own mass, as LAMMPS uses for a disk moved by fix move.
  if (model_.material.damping == DampingConvention::kRestitution) {
    if (wi) return p_.mass[j];
    if (wj) return p_.mass[i];
  }
  return p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]);
}

void Simulation::fail(const std::string& cause) const {
  std::ostringstream msg;
  msg << cause << " at step " << step_ << " (time " << time_ << ")";
  throw RunError(msg.str());
}

std::vector<ContactHistory> Simulation::history() const {
  std::vector<ContactHistory> out;
  collect_history(out);
  return out;
}

void Simulation::collect_history(std::vector<ContactHistory>& out) const {
  out.clear();
  if (options_.reference) {
    for (const auto& [key, xi] : reference_history_)
      if (xi != 0.0)
        out.push_back({static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key), xi});
  } else {
    for (std::size_t k = 0; k < pair_i_.size(); ++k)
      if (pair_xi_[k] != 0.0) out.push_back({p_.id[pair_i_[k]], p_.id[pair_j_[k]], pair_xi_[k]});
  }
  std::sort(out.begin(), out.end(), by_key);
}

void Simulation::rebuild() {
  collect_history(history_scratch_);
  rebuild_with(history_scratch_);
}

void Simulation::reorder(const std::vector<std::uint32_t>& order) {
  for (auto* v : {&p_.x, &p_.y, &p_.vx, &p_.vy, &p_.omega, &p_.angle, &p_.radius, &p_.mass,
                  &p_.inertia, &fx_, &fy_, &torque_, &inv_mass_, &inv_inertia_})
    permute_vector(*v, order, scratch_double_);
  permute_vector(p_.id, order, scratch_u32_);
  permute_vector(p_.body, order, scratch_body_);
}

void Simulation::rebuild_with(const std::vector<ContactHistory>& old_history) {
  const double y_lo = cell_.wall_bottom - cell_.wall_thickness;
  const double y_hi = cell_.wall_top + cell_.wall_thickness;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.y[i]) || !std::isfinite(p_.vx[i]) ||
        !std::isfinite(p_.vy[i]))
      fail("disk id " + std::to_string(p_.id[i]) + " has a non-finite position or velocity (NaN)");
    if (!cell_.periodic_y && p_.body[i] == Body::kFlowing && (p_.y[i] < y_lo || p_.y[i] > y_hi)) {
      std::ostringstream msg;
      msg << "disk id " << p_.id[i] << " left the cell through a wall (y = " << p_.y[i]
          << ", walls span " << y_lo << " to " << y_hi << ")";
      fail(msg.str());
    }
    p_.x[i] = cell_.wrap_x(p_.x[i]);
    p_.y[i] = cell_.wrap_y(p_.y[i]);
  }
  // Reorder the disks by grid cell, so that neighbours sit close in memory.
  PairQuery q{&cell_,         p_.x.data(), p_.y.data(),  p_.radius.data(),
              p_.body.data(), p_.size(),   options_.skin};
  grid_.build(q);
  order_ = grid_.cell_order();
  reorder(order_);
  index_walls();
  list_x_ = p_.x;
  list_y_ = p_.y;
  build_pair_list(list_x_, list_y_, old_history);
}

void Simulation::build_pair_list(const std::vector<double>& xs, const std::vector<double>& ys,
                                 const std::vector<ContactHistory>& old_history) {
  ++rebuilds_;
  PairQuery q{&cell_,         xs.data(), ys.data(),    p_.radius.data(),
              p_.body.data(), p_.size(), options_.skin};
  grid_.build(q);
  grid_.find_pairs(q, candidates_);
  const std::size_t m = candidates_.size();
  pair_i_.resize(m);
  pair_j_.resize(m);
  shift_x_.resize(m);
  shift_y_.resize(m);
  pair_damping_.resize(m);
  pair_xi_.resize(m);
  touching_.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    PairCandidate c = candidates_[k];
    if (p_.id[c.i] > p_.id[c.j]) c = {c.j, c.i, -c.shift_x, -c.shift_y};
    pair_i_[k] = c.i;
    pair_j_[k] = c.j;
    shift_x_[k] = c.shift_x;
    shift_y_[k] = c.shift_y;
    pair_damping_[k] = model_.normal_damping(reduced_mass(c.i, c.j));
    // Contact history follows the pair of ids across rebuilds.
    const ContactHistory probe{p_.id[c.i], p_.id[c.j], 0.0};
    const auto it = std::lower_bound(old_history.begin(), old_history.end(), probe, by_key);
    pair_xi_[k] =
        (it != old_history.end() && it->lo == probe.lo && it->hi == probe.hi) ? it->xi : 0.0;
  }
}

void Simulation::pair_loop(double spring_dt) {
  const kernel::Pairs pairs{pair_i_.data(),       pair_j_.data(),  shift_x_.data(), shift_y_.data(),
                            pair_damping_.data(), pair_xi_.data(), pair_i_.size()};
  const kernel::Disks disks{p_.x.data(),  p_.y.data(),     p_.vx.data(),
                            p_.vy.data(), p_.omega.data(), p_.radius.data(),
                            fx_.data(),   fy_.data(),      torque_.data()};
  const kernel::Law law{
      model_.material.stiffness, model_.material.stiffness * model_.material.stiffness_ratio,
      model_.material.friction,  model_.material.tangential_damping,
      options_.max_overlap,      spring_dt};
  bool too_deep = false;
  if (record_) {  // a measurement step: the scalar loop, which also records every contact
    too_deep = kernel::pair_forces_recorded(pairs, disks, law, contacts_);
  } else {
    switch (kernel_) {
      case SimulationOptions::PairKernel::kScalar:
        too_deep = kernel::pair_forces_scalar(pairs, disks, law);
        break;
      case SimulationOptions::PairKernel::kAvx2:
        too_deep = kernel::pair_forces_avx2(pairs, disks, law, touching_.data());
        break;
      default:
        too_deep = kernel::pair_forces_split(pairs, disks, law, touching_.data());
    }
  }
  if (too_deep) name_too_deep_pair();
}

void Simulation::name_too_deep_pair() const {
  const double* x = p_.x.data();
  const double* y = p_.y.data();
  const double* rad = p_.radius.data();
  const double guard = options_.max_overlap;
  for (std::size_t k = 0; k < pair_i_.size(); ++k) {  // name the offending pair (rare path)
    const std::uint32_t i = pair_i_[k], j = pair_j_[k];
    const double dx = x[i] - x[j] + shift_x_[k], dy = y[i] - y[j] + shift_y_[k];
    const double reach = rad[i] + rad[j], overlap = reach - std::sqrt(dx * dx + dy * dy);
    if (overlap > guard * reach) {
      std::ostringstream msg;
      msg << "overlap of disks " << p_.id[i] << " and " << p_.id[j] << " is " << overlap / reach
          << " of their radii sum, beyond the guard " << guard
          << " (the stiffness is too low for the load, or the time step too large)";
      fail(msg.str());
    }
  }
  fail("an overlap beyond the guard " + std::to_string(guard));
}

void Simulation::compute_forces_reference(double spring_dt) {
  const double kn = model_.material.stiffness;
  const double kt = kn * model_.material.stiffness_ratio;
  std::map<std::uint64_t, double> next;
  for (std::uint32_t a = 0; a < p_.size(); ++a) {
    for (std::uint32_t b = a + 1; b < p_.size(); ++b) {
      if (p_.body[a] != Body::kFlowing && p_.body[b] != Body::kFlowing) continue;
      const std::uint32_t i = p_.id[a] < p_.id[b] ? a : b, j = i == a ? b : a;
      const double dx = cell_.min_image_x(p_.x[i] - p_.x[j]);
      const double dy = cell_.min_image_y(p_.y[i] - p_.y[j]);
      const double r = std::sqrt(dx * dx + dy * dy);
      const double overlap = p_.radius[i] + p_.radius[j] - r;
      if (overlap <= 0.0) continue;
      if (overlap > options_.max_overlap * (p_.radius[i] + p_.radius[j]))
        fail("overlap of disks " + std::to_string(p_.id[i]) + " and " + std::to_string(p_.id[j]) +
             " beyond the guard");
      const double nx = dx / r, ny = dy / r;
      const double dvx = p_.vx[i] - p_.vx[j], dvy = p_.vy[i] - p_.vy[j];
      const double eta = model_.normal_damping(reduced_mass(i, j));
      const double fn = contact::normal_force(overlap, dvx * nx + dvy * ny, kn, eta);
      const double vt = contact::tangential_velocity(dvx, dvy, -ny, nx, p_.omega[i], p_.radius[i],
                                                     p_.omega[j], p_.radius[j]);
      const std::uint64_t key = pair_key(p_.id[i], p_.id[j]);
      const auto it = reference_history_.find(key);
      double xi = it == reference_history_.end() ? 0.0 : it->second;
      const double ft =
          contact::tangential_force(xi, vt, fn, kt, model_.material.tangential_damping * eta,
                                    model_.material.friction, spring_dt);
      next[key] = xi;
      const double fcx = fn * nx - ft * ny, fcy = fn * ny + ft * nx;
      fx_[i] += fcx;
      fy_[i] += fcy;
      fx_[j] -= fcx;
      fy_[j] -= fcy;
      torque_[i] += contact::torque_on(p_.radius[i], ft);
      torque_[j] += contact::torque_on(p_.radius[j], ft);
      if (record_) contacts_.push_back({i, j, dx, dy, fcx, fcy, fn, ft, overlap, xi});
    }
  }
  reference_history_.swap(next);
}

void Simulation::compute_forces(double spring_dt, bool zeroed) {
  if (!zeroed) {
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);
    std::fill(torque_.begin(), torque_.end(), 0.0);
  }
  if (record_) contacts_.clear();
  if (options_.reference)
    compute_forces_reference(spring_dt);
  else
    pair_loop(spring_dt);
  if (gravity_x_ != 0.0 || gravity_y_ != 0.0)
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.body[i] == Body::kFlowing) {
        fx_[i] += p_.mass[i] * gravity_x_;
        fy_[i] += p_.mass[i] * gravity_y_;
      }
  sum_wall_forces();
}

void Simulation::sum_wall_forces() {
  walls_.top_fx = walls_.top_fy = walls_.bottom_fx = walls_.bottom_fy = 0.0;
  for (std::uint32_t i : top_) {
    walls_.top_fx += fx_[i];
    walls_.top_fy += fy_[i];
  }
  for (std::uint32_t i : bottom_) {
    walls_.bottom_fx += fx_[i];
    walls_.bottom_fy += fy_[i];
  }
}

void Simulation::step() {
  const double dt = model_.dt, half = 0.5 * dt;
  if (follow_rate_ != 0.0) set_wall_speed(0.5 * follow_rate_ * cell_.flow_height());
  if (pressure_control_) kick_top_wall(half);
  if (gap_control_) {  // towards the target gap at the set speed, landing on it exactly
    const double rest = gap_target_ - cell_.wall_top;
    walls_.top_vy = std::max(-gap_speed_, std::min(gap_speed_, rest / dt));
    for (std::uint32_t i : top_) p_.vy[i] = walls_.top_vy;
  }
  // Kick and drift, one loop for all disks: wall disks have zero inverse mass and move
  // with their imposed velocities. The forces are zeroed on the way for their next sum.
  const double limit = 0.25 * options_.skin * options_.skin;  // (skin / 2)^2
  const std::size_t n = p_.size();
  const bool stale =
      kick_drift(n, half, dt, limit, p_.x.data(), p_.y.data(), p_.vx.data(), p_.vy.data(),
                 p_.omega.data(), p_.angle.data(), fx_.data(), fy_.data(), torque_.data(),
                 inv_mass_.data(), inv_inertia_.data(), list_x_.data(), list_y_.data());
  if (pressure_control_ || gap_control_) cell_.wall_top += dt * walls_.top_vy;
  if (options_.reference) {
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.y[i]))
        fail("a disk has a non-finite position (NaN)");
  } else if (stale) {
    rebuild();  // reorders the arrays
  }
  compute_forces(dt, /*zeroed=*/true);
  kick(n, half, p_.vx.data(), p_.vy.data(), p_.omega.data(), fx_.data(), fy_.data(), torque_.data(),
       inv_mass_.data(), inv_inertia_.data());
  if (pressure_control_) kick_top_wall(half);
  time_ += dt;
  ++step_;
  if (record_) contacts_step_ = step_;
}

void Simulation::run(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) step();
}

Configuration Simulation::configuration() const {
  Configuration c;
  c.cell = cell_;
  c.diameters = diameters_;
  c.density = density_;
  c.particles = p_;
  c.walls = walls_;
  c.history = history();
  c.time = time_;
  c.step = step_;
  c.rng_state = rng_state_;
  c.properties = properties_;
  c.fx = fx_;
  c.fy = fy_;
  c.torque = torque_;
  if (!options_.reference) {
    c.list_x = list_x_;
    c.list_y = list_y_;
  }
  return c;
}

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (p_.body[i] == Body::kFlowing)
      e += 0.5 * p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i]) +
           0.5 * p_.inertia[i] * p_.omega[i] * p_.omega[i];
  return e;
}

double Simulation::elastic_energy() const {
  const double kn = model_.material.stiffness, kt = kn * model_.material.stiffness_ratio;
  double e = 0.0;
  for (const ContactRecord& c : contacts_)
    e += 0.5 * kn * c.overlap * c.overlap + 0.5 * kt * c.xi * c.xi;
  return e;
}

}  // namespace granflow
