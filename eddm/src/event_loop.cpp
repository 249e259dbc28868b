// The event loop of eddm::Simulation: prediction, the events and the collision itself.
// Templated on the scheduler and the sorter so the fast and the reference paths share
// every line of physics and differ only in which pairs are tested and how events are sorted.
#include <algorithm>
#include <cmath>
#include <limits>

#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/strip.hpp"

namespace granflow::eddm {

template <class F>
void Simulation::dispatch(F&& f) {
  auto with = [&](auto& sched) {
    switch (options_.sorter) {
      case SorterKind::kCalendar:
        return f(sched, calendar_);
      case SorterKind::kHeap:
        return f(sched, heap_);
      case SorterKind::kLinear:
        return f(sched, linear_);
    }
  };
  if (use_cells_)
    with(cells_);
  else
    with(all_pairs_);
}

namespace {

/// Time of contact of two disks in free flight (absolute local time, kNever if none),
/// predicted at the later of the two stamps so that the answer depends only on the stored
/// states, not on when (or by which scheduler) the pair is asked about. Symmetric in a, b
/// to the last bit (the separation changes sign exactly).
inline double contact_time(const Flight& a, const Flight& b, double sx, double sy, double growth) {
  const double t = std::max(a.stamp, b.stamp);
  const double dx = (a.x + a.vx * (t - a.stamp)) - (b.x + b.vx * (t - b.stamp)) + sx;
  const double dy = (a.y + a.vy * (t - a.stamp)) - (b.y + b.vy * (t - b.stamp)) + sy;
  const double s0 = a.radius + b.radius;
  const double rate = s0 * growth;
  return t + time_to_contact(dx, dy, a.vx - b.vx, a.vy - b.vy, s0 + rate * t, rate);
}

}  // namespace

Event Simulation::next_wrap(std::uint32_t i) const {
  const double t0 = disks_.stamp(i);
  const double vx = disks_.vx(i), vy = disks_.vy(i);
  const double tx = time_to_leave(disks_.x_at(i, t0), vx, 0.0, cell_.length);
  const double ty =
      cell_.periodic_y ? time_to_leave(disks_.y_at(i, t0), vy, 0.0, cell_.box_height) : kNever;
  Event e;
  if (tx == kNever && ty == kNever) return e;
  e.kind = EventKind::kWrap;
  if (tx <= ty) {
    e.time = t0 + tx;
    e.partner = vx > 0.0 ? kPlusX : kMinusX;
  } else {
    e.time = t0 + ty;
    e.partner = vy > 0.0 ? kPlusY : kMinusY;
  }
  return e;
}

template <class List>
void Simulation::consider(const List& list, const Flight& fi, bool wall_i, std::uint32_t j,
                          double sx, double sy, Event& best) const {
  const DiskRecord& rj = disks_.records()[j];  // (all in its scan line but the inverse mass)
  if (wall_i && rj.inv_mass == 0.0) return;    // walls are rigid: no wall-wall contacts
  const double t = contact_time(fi, rj.flight, sx, sy, growth_);
  if (t < best.time) {
    best.time = t;
    best.partner = j;
    best.partner_events = list.count(disks_.records(), j);
    best.kind = EventKind::kCollision;
  }
}

template <class Sched, class List>
void Simulation::schedule(Sched& sched, List& list, std::uint32_t i) {
  Event best = best_collision(i);
  if (const Event c = sched.next_crossing(i, disks_); c.time < best.time) best = c;
  if (const Event w = next_wrap(i); w.time < best.time) best = w;
  best.time = std::max(best.time, disks_.now());  // never schedule into the past
  list.schedule(disks_.records(), i, best);
}

template <class Sched, class List>
void Simulation::predict(Sched& sched, List& list, std::uint32_t i) {
  Event best;
  const Flight fi = disks_.flight(i);
  const bool wall = disks_.records()[i].inv_mass == 0.0;
  sched.for_each_neighbour(i, disks_, [&](std::uint32_t j, double sx, double sy) {
    consider(list, fi, wall, j, sx, sy, best);
  });
  set_best_collision(i, best);
  schedule(sched, list, i);
}

template <class Sched, class List>
void Simulation::predict_after_crossing(Sched& sched, List& list, std::uint32_t i, Direction d) {
  // Disk i has not changed since its last prediction. If its best collision is still fresh it
  // is still the earliest over the old block (partners that changed since have predicted
  // their pair with i themselves); only the three new cells need testing.
  Event best = best_collision(i);
  if (list.stale(disks_.records(), best)) return predict(sched, list, i);
  const Flight fi = disks_.flight(i);
  const bool wall = disks_.records()[i].inv_mass == 0.0;
  sched.for_each_new_neighbour(i, d, disks_, [&](std::uint32_t j, double sx, double sy) {
    consider(list, fi, wall, j, sx, sy, best);
  });
  set_best_collision(i, best);
  schedule(sched, list, i);
}

void Simulation::predict_all() {
  dispatch([&](auto& sched, auto& list) {
    list.reset(disks_.records(), disks_.size());
    for (std::uint32_t i = 0; i < disks_.size(); ++i) set_best_collision(i, Event{});
    for (std::uint32_t i = 0; i < disks_.size(); ++i) predict(sched, list, i);
  });
}

template <class Sched, class List>
void Simulation::handle(Sched& sched, List& list, std::uint32_t i, const Event& e) {
  switch (e.kind) {
    case EventKind::kCollision: {
      if (list.stale(disks_.records(), e)) break;
      const std::uint32_t j = e.partner;
      collide(i, j);
      list.invalidate(disks_.records(), i);
      list.invalidate(disks_.records(), j);
      predict(sched, list, j);
      break;
    }
    case EventKind::kCrossing:
      if (!sched.cross(i, static_cast<Direction>(e.partner), disks_))
        fail("disk id " + std::to_string(disks_.id(i)) + " left the cell through a wall");
      return predict_after_crossing(sched, list, i, static_cast<Direction>(e.partner));
    case EventKind::kWrap: {
      const double dx = e.partner == kPlusX    ? -cell_.length
                        : e.partner == kMinusX ? cell_.length
                                               : 0;
      const double dy = e.partner == kPlusY    ? -cell_.box_height
                        : e.partner == kMinusY ? cell_.box_height
                                               : 0;
      disks_.shift(i, dx, dy);
      sched.wrap(i, static_cast<Direction>(e.partner), disks_);
      // The stored state changed (same trajectory, new stamp): events with i are predicted
      // afresh, so every path computes them from the same stored states.
      list.invalidate(disks_.records(), i);
      break;
    }
    case EventKind::kNone:
      break;
  }
  predict(sched, list, i);  // the owner's event was used up (or stale): predict afresh
}

template <class Sched, class List>
void Simulation::run_loop(Sched& sched, List& list, double stop, std::uint64_t max_collisions) {
  const std::uint64_t target = max_collisions > UINT64_MAX - totals_.collisions
                                   ? UINT64_MAX
                                   : totals_.collisions + max_collisions;
  while (totals_.collisions < target) {
    const std::uint32_t i = list.next(disks_.records());
    const Event e = list.event(disks_.records(), i);
    if (!(e.time < stop) || e.kind == EventKind::kNone) break;
    disks_.set_now(e.time);
    ++events_;
    handle(sched, list, i, e);
    if (totals_.collisions >= guard_next_) check_collapse();
  }
}

void Simulation::run(double stop_local, std::uint64_t max_collisions) {
  if (disks_.size() == 0) return;
  dispatch([&](auto& sched, auto& list) { run_loop(sched, list, stop_local, max_collisions); });
}

bool Simulation::collide(std::uint32_t i, std::uint32_t j) {
  integrate_kinetic();
  const double now = disks_.now();
  // The separation at the clock; after the velocity update below both disks are stored at
  // the clock, and the next prediction of this pair recomputes exactly these numbers.
  const double dx = cell_.min_image_x(disks_.x(i) - disks_.x(j));
  const double dy = cell_.min_image_y(disks_.y(i) - disks_.y(j));
  const double vxi = disks_.vx(i), vyi = disks_.vy(i), wi = disks_.omega(i);
  const double vxj = disks_.vx(j), vyj = disks_.vy(j), wj = disks_.omega(j);
  const double dvx = vxi - vxj, dvy = vyi - vyj;
  const double s0 = disks_.radius(i) + disks_.radius(j), rate = s0 * growth_;
  // The same approach rate as time_to_contact's: the decision "approaching" is taken on
  // identical numbers, so a pair judged not approaching is never predicted at once again.
  const double b = dx * dvx + dy * dvy - (s0 + rate * now) * rate;
  if (!(b < 0.0)) {
    ++totals_.grazing;
    disks_.set_velocity(i, vxi, vyi, wi);
    disks_.set_velocity(j, vxj, vyj, wj);
    return false;
  }
  const double inv_mass_i = disks_.records()[i].inv_mass;
  const double inv_mass_j = disks_.records()[j].inv_mass;
  DiskTail& qi = disks_.tail(i);  // inverse inertia, mass, TC memory
  DiskTail& qj = disks_.tail(j);
  const double dist = std::sqrt(dx * dx + dy * dy);
  const double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
  const double grow = 1.0 + growth_ * now;
  const double ri = disks_.radius(i) * grow, rj = disks_.radius(j) * grow;
  const bool flowing_i = inv_mass_i > 0.0, flowing_j = inv_mass_j > 0.0;
  const bool tc_elastic = model_.tc > 0.0 && ((flowing_i && now - qi.last_collision < model_.tc) ||
                                              (flowing_j && now - qj.last_collision < model_.tc));
  ContactKinematics k;
  k.gn = b / dist;  // approach rate of the surfaces (growth included)
  k.gt = dvx * tx + dvy * ty - (ri * wi + rj * wj);
  k.inv_mass = inv_mass_i + inv_mass_j;
  k.inv_rotation = ri * ri * qi.inv_inertia + rj * rj * qj.inv_inertia;
  // TC (Luding & McNamara 1998): the normal restitution becomes 1; Walton's tangential rule
  // keeps mu_p and beta_0 unless tc_friction is off (collision_rule.hpp, docs/crosscheck.md).
  const bool smooth = tc_elastic && !model_.tc_friction;
  const Impulse J =
      collision_impulse(k, tc_elastic ? 1.0 : model_.restitution, smooth ? 0.0 : model_.friction,
                        smooth ? -1.0 : model_.tangential_restitution);
  const double jx = J.normal * nx + J.tangential * tx, jy = J.normal * ny + J.tangential * ty;
  kinetic_add(i, -1.0);
  kinetic_add(j, -1.0);
  disks_.set_velocity(i, vxi + jx * inv_mass_i, vyi + jy * inv_mass_i,
                      wi - ri * J.tangential * qi.inv_inertia);
  disks_.set_velocity(j, vxj - jx * inv_mass_j, vyj - jy * inv_mass_j,
                      wj - rj * J.tangential * qj.inv_inertia);
  kinetic_add(i, 1.0);
  kinetic_add(j, 1.0);
  if (flowing_i) qi.last_collision = now;
  if (flowing_j) qj.last_collision = now;
  record_collision(i, j, jx, jy, dx, dy, tc_elastic, J.sliding);
  return true;
}

void Simulation::record_collision(std::uint32_t i, std::uint32_t j, double jx, double jy, double lx,
                                  double ly, bool tc_elastic, bool sliding) {
  CollisionTotals& t = totals_;
  ++t.collisions;
  t.tc_elastic += tc_elastic;
  t.sliding += sliding;
  t.virial_xx += jx * lx;
  t.virial_xy += jx * ly;
  t.virial_yx += jy * lx;
  t.virial_yy += jy * ly;
  if (!strip_edges_.empty()) {
    // Along the branch vector from j (at y_i - l_y) to i, as engine's measure_strips.
    const double yi = cell_.wrap_y(disks_.y(i)), yj = yi - ly;
    const double lo = std::min(yi, yj), hi = std::max(yi, yj);
    const auto first = std::upper_bound(strip_edges_.begin(), strip_edges_.end(), lo);
    const auto last = std::lower_bound(strip_edges_.begin(), strip_edges_.end(), hi);
    const std::size_t ns = strip_edges_.size() - 1;
    const std::size_t a = first == strip_edges_.begin()
                              ? 0
                              : static_cast<std::size_t>(first - strip_edges_.begin() - 1);
    const std::size_t b = std::min(ns, static_cast<std::size_t>(last - strip_edges_.begin()));
    for (std::size_t k = a; k < b; ++k) {
      const double share = segment_strip_fraction(yj, yi, strip_edges_[k], strip_edges_[k + 1]);
      t.strip_xx[k] += share * jx * lx;
      t.strip_xy[k] += share * jx * ly;
      t.strip_yx[k] += share * jy * lx;
      t.strip_yy[k] += share * jy * ly;
    }
  }
  // Impulse of the grain on a wall disk: -J if j is the wall, +J if i is.
  for (const auto& [w, sign] : {std::pair{j, -1.0}, std::pair{i, 1.0}}) {
    if (disks_.records()[w].inv_mass != 0.0) continue;  // a grain (body is read for walls only)
    const Body b = disks_.body(w);
    ++t.wall_collisions;
    (b == Body::kTopWall ? t.top_x : t.bottom_x) += sign * jx;
    (b == Body::kTopWall ? t.top_y : t.bottom_y) += sign * jy;
  }
  if (log_) {
    const std::uint32_t a = disks_.id(i), c = disks_.id(j);
    log_->push_back({time(), std::min(a, c), std::max(a, c)});
  }
}

void Simulation::kinetic_add(std::uint32_t i, double sign) {
  const double m = sign * disks_.tail(i).mass;
  if (m == 0.0) return;  // a wall
  const double vx = disks_.vx(i), vy = disks_.vy(i);
  sxx_ += m * vx * vx;
  sxy_ += m * vx * vy;
  syy_ += m * vy * vy;
  spx_ += m * vx;
  spy_ += m * vy;
}

void Simulation::integrate_kinetic() {
  const double dt = disks_.now() - kinetic_time_;
  totals_.kinetic_xx += sxx_ * dt;
  totals_.kinetic_xy += sxy_ * dt;
  totals_.kinetic_yy += syy_ * dt;
  totals_.momentum_x += spx_ * dt;
  totals_.momentum_y += spy_ * dt;
  kinetic_time_ = disks_.now();
}

}  // namespace granflow::eddm
