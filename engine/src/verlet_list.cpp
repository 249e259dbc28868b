// The Verlet list: a rebuild (wrap, reorder the disks by grid cell, list the candidate
// pairs with their image shifts) and the contact history carried across it by the pair of
// disk ids.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "granflow/engine/simulation.hpp"
#include "pair_key.hpp"

namespace granflow {
namespace {

template <typename T>
void permute_vector(std::vector<T>& v, const std::vector<std::uint32_t>& order,
                    std::vector<T>& tmp) {
  tmp.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
  v.swap(tmp);
}

}  // namespace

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

}  // namespace granflow
