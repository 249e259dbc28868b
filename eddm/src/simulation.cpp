#include "granflow/eddm/simulation.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"

namespace granflow::eddm {
namespace {

double parse_number(const std::string& text, const std::string& what) {
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size())
    throw InputError("configuration property " + what + ": '" + text + "' is not a number");
  return v;
}

constexpr double kLongAgo = -std::numeric_limits<double>::infinity();

/// The TC memory of a configuration (property eddm.tc_recent: "id:t,id:t,...", t the local
/// time of the disk's last collision, <= 0), as one time per disk in index order.
std::vector<double> parse_tc_memory(const std::string& text, const Particles& p) {
  std::vector<double> last(p.size(), kLongAgo);
  if (text.empty()) return last;
  std::unordered_map<std::uint32_t, std::size_t> index;
  for (std::size_t i = 0; i < p.size(); ++i) index[p.id[i]] = i;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string entry = text.substr(at, comma - at);
    const std::size_t colon = entry.find(':');
    if (colon == std::string::npos)
      throw InputError("configuration property eddm.tc_recent: bad entry '" + entry + "'");
    const double id = parse_number(entry.substr(0, colon), "eddm.tc_recent");
    const auto found = index.find(static_cast<std::uint32_t>(id));
    if (found == index.end())
      throw InputError("configuration property eddm.tc_recent: no disk id '" + entry + "'");
    last[found->second] = parse_number(entry.substr(colon + 1), "eddm.tc_recent");
    at = comma + 1;
  }
  return last;
}

}  // namespace

Simulation::Simulation(Configuration config, const CollisionModel& model, const Options& options)
    : cell_(config.cell),
      diameters_(config.diameters),
      density_(config.density),
      walls_(config.walls),
      model_(model),
      options_(options),
      rng_state_(config.rng_state),
      epoch_(config.time) {
  config.validate("configuration");
  model_.validate();
  if (!(options_.reach_factor >= 1.0)) throw InputError("eddm: reach_factor must be >= 1");
  // Restart bookkeeping travels as properties; they are written afresh by configuration().
  std::string tc_recent;
  for (const auto& [key, value] : config.properties) {
    if (key == "eddm.growth_rate")
      growth_ = parse_number(value, key);
    else if (key == "eddm.tc_recent")
      tc_recent = value;
    else if (key.rfind("eddm.", 0) != 0)
      properties_.emplace_back(key, value);
  }
  totals_.collisions = config.step;
  Particles& p = config.particles;
  double r_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_max = std::max(r_max, p.radius[i]);
    if (p.body[i] == Body::kFlowing) continue;
    // Walls move rigidly in x at their imposed speed (no pressure control in eddm).
    p.vx[i] = p.body[i] == Body::kTopWall ? walls_.top_vx : walls_.bottom_vx;
    p.vy[i] = 0.0;
    p.omega[i] = 0.0;
  }
  walls_.top_vy = 0.0;
  reach_ = 2.0 * r_max * options_.reach_factor;
  if (!(cell_.length > 2.0 * reach_) || (cell_.periodic_y && !(cell_.box_height > 2.0 * reach_)))
    throw InputError(
        "eddm: the cell must be longer (and a periodic box higher) than two "
        "largest contact distances, " +
        exact_text(2.0 * reach_) + " d");
  if (!(options_.max_collision_rate >= 0.0))
    throw InputError("eddm: max_collision_rate must be >= 0 (0: off)");
  std::vector<double> last = parse_tc_memory(tc_recent, p);
  rebuild(std::move(p), std::move(last));
  guard_time_ = time();
  guard_next_ = totals_.collisions + std::max<std::uint64_t>(1000, 10 * flowing_);
}

void Simulation::check_collapse() {
  const std::uint64_t window = std::max<std::uint64_t>(1000, 10 * flowing_);
  const double elapsed = time() - guard_time_;
  const double rate = static_cast<double>(window) /
                      (static_cast<double>(std::max<std::size_t>(flowing_, 1)) * elapsed);
  if (!(elapsed > 0.0) || (options_.max_collision_rate > 0.0 && rate > options_.max_collision_rate))
    fail("inelastic collapse: " + std::to_string(window) + " collisions in " + exact_text(elapsed) +
         " (" + exact_text(rate) + " per disk per unit time, limit " +
         exact_text(options_.max_collision_rate) + ") despite the TC model (t_c = " +
         exact_text(model_.tc) + "); raise e_n or t_c, or lower the density");
  guard_time_ = time();
  guard_next_ = totals_.collisions + window;
}

void Simulation::set_stress_strips(std::vector<double> edges) {
  for (std::size_t k = 1; k < edges.size(); ++k)
    if (!(edges[k] > edges[k - 1])) throw InputError("eddm: stress strip edges must increase");
  strip_edges_ = std::move(edges);
  const std::size_t n = strip_edges_.empty() ? 0 : strip_edges_.size() - 1;
  for (auto* v : {&totals_.strip_xx, &totals_.strip_xy, &totals_.strip_yx, &totals_.strip_yy})
    v->assign(n, 0.0);
}

Particles Simulation::bring_to_clock() {
  integrate_kinetic();
  const double elapsed = disks_.synchronize();
  epoch_ += elapsed;
  for (std::size_t i = 0; i < disks_.size(); ++i) disks_.tail(i).last_collision -= elapsed;
  kinetic_time_ = 0.0;
  Particles p = disks_.extract();
  if (growth_ != 0.0) {
    // Radii rebased to their current values; the absolute growth speed stays the same.
    const double grow = 1.0 + growth_ * elapsed;
    for (double& r : p.radius) r *= grow;
    growth_ /= grow;
  }
  return p;
}

std::vector<double> Simulation::tc_memory() const {
  std::vector<double> last(disks_.size());
  for (std::size_t i = 0; i < last.size(); ++i) last[i] = disks_.tail(i).last_collision;
  return last;
}

Event Simulation::best_collision(std::uint32_t i) const {
  const DiskRecord& r = disks_.records()[i];
  return {r.best.time, r.best.partner, r.best.partner_events, r.best_kind};
}

void Simulation::set_best_collision(std::uint32_t i, const Event& e) {
  DiskRecord& r = disks_.records()[i];
  r.best = {e.time, e.partner, e.partner_events};
  r.best_kind = e.kind;
}

void Simulation::rebuild(Particles p, std::vector<double> last) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = cell_.wrap_x(p.x[i]);
    p.y[i] = cell_.wrap_y(p.y[i]);
  }
  disks_.reset(std::move(p));
  use_cells_ = options_.scheduler == SchedulerKind::kCells && cells_.build(cell_, disks_, reach_);
  if (use_cells_) {
    // Disks in grid order for locality (a stable order, so a restart repeats it).
    const std::vector<std::uint32_t> order = cells_.bin_order(disks_);
    p = disks_.extract();
    p.permute(order);
    disks_.reset(std::move(p));
    std::vector<double> permuted(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) permuted[k] = last[order[k]];
    last.swap(permuted);
    cells_.build(cell_, disks_, reach_);
  } else {
    all_pairs_.build(cell_, disks_, reach_);
  }
  flowing_ = 0;
  for (std::size_t i = 0; i < disks_.size(); ++i) {
    const bool flowing = disks_.body(i) == Body::kFlowing;
    flowing_ += flowing;
    disks_.records()[i].inv_mass = flowing ? 1.0 / disks_.mass(i) : 0.0;
    DiskTail& t = disks_.tail(i);
    t.inv_inertia = flowing ? 1.0 / disks_.inertia(i) : 0.0;
    t.mass = flowing ? disks_.mass(i) : 0.0;
    t.last_collision = last[i];
  }
  recompute_kinetic();
  predict_all();
}

void Simulation::recompute_kinetic() {
  sxx_ = sxy_ = syy_ = spx_ = spy_ = 0.0;
  for (std::uint32_t i = 0; i < disks_.size(); ++i) kinetic_add(i, 1.0);
}

void Simulation::synchronize() {
  Particles p = bring_to_clock();
  rebuild(std::move(p), tc_memory());
}

void Simulation::set_wall_speed(double top_vx) {
  Particles p = bring_to_clock();
  walls_.top_vx = top_vx;
  walls_.bottom_vx = -top_vx;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] != Body::kFlowing) p.vx[i] = p.body[i] == Body::kTopWall ? top_vx : -top_vx;
  rebuild(std::move(p), tc_memory());
}

void Simulation::set_growth_rate(double rate) {
  if (!std::isfinite(rate) || rate < 0.0) throw InputError("eddm: growth rate must be >= 0");
  Particles p = bring_to_clock();
  growth_ = rate;
  rebuild(std::move(p), tc_memory());
}

void Simulation::scale_velocities(double factor) {
  Particles p = bring_to_clock();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == Body::kFlowing) {
      p.vx[i] *= factor;
      p.vy[i] *= factor;
      p.omega[i] *= factor;
    }
  rebuild(std::move(p), tc_memory());
}

void Simulation::set_model(const CollisionModel& model) {
  model.validate();
  model_ = model;
}

void Simulation::advance_to(double t) {
  const double stop = t - epoch_;
  run(stop, UINT64_MAX);
  if (stop > disks_.now()) disks_.set_now(stop);
}

void Simulation::run_collisions(std::uint64_t n) { run(kNever, n); }

void Simulation::schedule(const SystemEvent& e) {
  const auto at = std::upper_bound(system_.begin(), system_.end(), e.time,
                                   [](double t, const SystemEvent& s) { return t < s.time; });
  system_.insert(at, e);
}

SystemEvent Simulation::next_system_event() {
  if (system_.empty()) throw std::logic_error("eddm: no system event scheduled");
  const SystemEvent e = system_.front();
  system_.erase(system_.begin());
  advance_to(e.time);
  if (e.kind == SystemKind::kShearReversal) set_wall_speed(-walls_.top_vx);
  if (e.kind == SystemKind::kCheckpoint) synchronize();
  return e;
}

CollisionTotals Simulation::totals() const {
  CollisionTotals t = totals_;
  const double dt = disks_.now() - kinetic_time_;
  t.kinetic_xx += sxx_ * dt;
  t.kinetic_xy += sxy_ * dt;
  t.kinetic_yy += syy_ * dt;
  t.momentum_x += spx_ * dt;
  t.momentum_y += spy_ * dt;
  t.time = time();
  return t;
}

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < disks_.size(); ++i) {
    if (disks_.body(i) != Body::kFlowing) continue;
    const double vx = disks_.vx(i), vy = disks_.vy(i), w = disks_.omega(i);
    e += 0.5 * disks_.mass(i) * (vx * vx + vy * vy) + 0.5 * disks_.inertia(i) * w * w;
  }
  return e;
}

double Simulation::momentum_x() const {
  double p = 0.0;
  for (std::size_t i = 0; i < disks_.size(); ++i)
    if (disks_.body(i) == Body::kFlowing) p += disks_.mass(i) * disks_.vx(i);
  return p;
}

double Simulation::momentum_y() const {
  double p = 0.0;
  for (std::size_t i = 0; i < disks_.size(); ++i)
    if (disks_.body(i) == Body::kFlowing) p += disks_.mass(i) * disks_.vy(i);
  return p;
}

double Simulation::max_overlap() const {
  double worst = 0.0;
  auto scan = [&](const auto& sched) {
    const DiskRecord* rec = disks_.records();
    for (std::uint32_t i = 0; i < disks_.size(); ++i)
      sched.for_each_neighbour(i, disks_, [&](std::uint32_t j, double sx, double sy) {
        if (rec[i].inv_mass == 0.0 && rec[j].inv_mass == 0.0) return;
        const double dx = x(i) - x(j) + sx, dy = y(i) - y(j) + sy;
        worst = std::max(worst, radius(i) + radius(j) - std::sqrt(dx * dx + dy * dy));
      });
  };
  if (use_cells_)
    scan(cells_);
  else
    scan(all_pairs_);
  return worst;
}

Configuration Simulation::configuration() const {
  Configuration c;
  c.cell = cell_;
  c.diameters = diameters_;
  c.density = density_;
  c.walls = walls_;
  c.time = time();
  c.step = totals_.collisions;
  c.rng_state = rng_state_;
  c.properties = properties_;
  c.set_property("eddm.restitution", exact_text(model_.restitution));
  c.set_property("eddm.friction", exact_text(model_.friction));
  c.set_property("eddm.tangential_restitution", exact_text(model_.tangential_restitution));
  c.set_property("eddm.tc", exact_text(model_.tc));
  c.set_property("eddm.tc_friction", model_.tc_friction ? "1" : "0");
  if (growth_ != 0.0) c.set_property("eddm.growth_rate", exact_text(growth_));
  std::string recent;
  Particles& q = c.particles;
  for (std::size_t i = 0; i < disks_.size(); ++i) {
    q.x.push_back(cell_.wrap_x(x(i)));
    q.y.push_back(cell_.wrap_y(y(i)));
    q.vx.push_back(vx(i));
    q.vy.push_back(vy(i));
    q.omega.push_back(omega(i));
    q.angle.push_back(disks_.angle(i));
    q.radius.push_back(radius(i));
    q.mass.push_back(mass(i));
    q.inertia.push_back(disks_.inertia(i));
    q.id.push_back(id(i));
    q.body.push_back(body(i));
    // TC memory: only collisions recent enough to matter from the clock on.
    const double last = disks_.tail(i).last_collision;
    if (model_.tc > 0.0 && disks_.now() - last < model_.tc) {
      if (!recent.empty()) recent.push_back(',');
      recent.append(std::to_string(id(i))).push_back(':');
      recent.append(exact_text(last - disks_.now()));
    }
  }
  if (!recent.empty()) c.set_property("eddm.tc_recent", recent);
  return c;
}

void Simulation::fail(const std::string& cause) const {
  throw RunError(cause + " at t = " + exact_text(time()) + " after " +
                 std::to_string(totals_.collisions) + " collisions");
}

CollisionModel stored_collision_model(const Configuration& config, const CollisionModel& fallback) {
  CollisionModel m = fallback;
  const std::pair<const char*, double*> keys[] = {
      {"eddm.restitution", &m.restitution},
      {"eddm.friction", &m.friction},
      {"eddm.tangential_restitution", &m.tangential_restitution},
      {"eddm.tc", &m.tc}};
  for (const auto& [key, value] : keys) {
    const std::string text = config.property(key);
    if (!text.empty()) *value = parse_number(text, key);
  }
  const std::string tc_friction = config.property("eddm.tc_friction");
  if (!tc_friction.empty()) m.tc_friction = parse_number(tc_friction, "eddm.tc_friction") != 0.0;
  return m;
}

}  // namespace granflow::eddm
