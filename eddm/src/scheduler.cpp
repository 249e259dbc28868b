#include "granflow/eddm/scheduler.hpp"

#include <algorithm>
#include <cmath>

namespace granflow::eddm {

bool CellScheduler::build(const Cell& cell, const DiskStreams& disks, double reach) {
  periodic_y_ = cell.periodic_y;
  length_ = cell.length;
  nx_ = static_cast<int>(std::floor(cell.length / reach));
  side_x_ = cell.length / nx_;
  if (periodic_y_) {
    height_ = cell.box_height;
    y0_ = 0.0;
    ny_ = static_cast<int>(std::floor(cell.box_height / reach));
    side_y_ = cell.box_height / ny_;
  } else {
    height_ = 0.0;
    y0_ = cell.wall_bottom - cell.wall_thickness - reach;
    const double span = cell.wall_top + cell.wall_thickness + reach - y0_;
    ny_ = std::max(1, static_cast<int>(std::floor(span / reach)));
    side_y_ = span / ny_;
  }
  if (nx_ < 3 || (periodic_y_ && ny_ < 3)) return false;
  const std::size_t n = disks.size();
  // Room for the most disks a cell can hold without overlaps (centres at least 2 r_min
  // apart, 10 % overlap allowed); grow_capacity() doubles it if that is ever exceeded.
  double r_min = reach;
  for (std::size_t i = 0; i < n; ++i) r_min = std::min(r_min, disks.radius(i));
  const double per_side = std::max(side_x_, side_y_) / (1.8 * r_min) + 1.0;
  capacity_ = static_cast<std::uint32_t>(std::ceil(per_side * per_side));
  count_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
  slots_.assign(count_.size() * capacity_, 0);
  slot_.assign(n, 0);
  ux_.resize(n);
  uy_.resize(n);
  cx_.resize(n);
  cy_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    ux_[i] = std::clamp(static_cast<std::int32_t>(std::floor(disks.x(i) / side_x_)), 0, nx_ - 1);
    uy_[i] =
        std::clamp(static_cast<std::int32_t>(std::floor((disks.y(i) - y0_) / side_y_)), 0, ny_ - 1);
    cx_[i] = ux_[i];
    cy_[i] = uy_[i];
  }
  for (std::size_t k = 0; k < n; ++k) insert(static_cast<std::uint32_t>(k));
  return true;
}

std::vector<std::uint32_t> CellScheduler::bin_order() const {
  std::vector<std::uint32_t> order;
  order.reserve(slot_.size());
  for (std::size_t b = 0; b < count_.size(); ++b)
    for (std::uint32_t k = 0; k < count_[b]; ++k) order.push_back(slots_[b * capacity_ + k]);
  return order;
}

void CellScheduler::insert(std::uint32_t i) {
  std::uint32_t b = bin(cx_[i], cy_[i]);
  if (count_[b] == capacity_) grow_capacity();
  slot_[i] = count_[b]++;
  slots_[static_cast<std::size_t>(b) * capacity_ + slot_[i]] = i;
}

void CellScheduler::remove(std::uint32_t i) {
  const std::uint32_t b = bin(cx_[i], cy_[i]);
  std::uint32_t* slots = slots_.data() + static_cast<std::size_t>(b) * capacity_;
  const std::uint32_t last = slots[--count_[b]];
  slots[slot_[i]] = last;  // the last disk of the bin takes i's place
  slot_[last] = slot_[i];
}

void CellScheduler::grow_capacity() {
  const std::uint32_t old = capacity_;
  capacity_ *= 2;
  std::vector<std::uint32_t> slots(count_.size() * capacity_, 0);
  for (std::size_t b = 0; b < count_.size(); ++b)
    for (std::uint32_t k = 0; k < count_[b]; ++k) slots[b * capacity_ + k] = slots_[b * old + k];
  slots_.swap(slots);
}

Event CellScheduler::next_crossing(std::uint32_t i, const DiskStreams& disks) const {
  const double t0 = disks.stamp(i);
  const double x = disks.x_at(i, t0), y = disks.y_at(i, t0);
  const double vx = disks.vx(i), vy = disks.vy(i);
  const double tx = time_to_leave(x, vx, ux_[i] * side_x_, (ux_[i] + 1) * side_x_);
  const double ty = time_to_leave(y, vy, y0_ + uy_[i] * side_y_, y0_ + (uy_[i] + 1) * side_y_);
  Event e;
  e.kind = EventKind::kCrossing;
  if (tx <= ty) {
    e.time = t0 + tx;
    e.partner = vx > 0.0 ? kPlusX : kMinusX;
  } else {
    e.time = t0 + ty;
    e.partner = vy > 0.0 ? kPlusY : kMinusY;
  }
  if (e.time == kNever) e.kind = EventKind::kNone;
  return e;
}

bool CellScheduler::cross(std::uint32_t i, Direction d) {
  const std::int32_t step = (d == kPlusX || d == kPlusY) ? 1 : -1;
  if (d == kPlusX || d == kMinusX) {
    remove(i);
    ux_[i] += step;
    cx_[i] += step;
    cx_[i] = cx_[i] < 0 ? cx_[i] + nx_ : (cx_[i] >= nx_ ? cx_[i] - nx_ : cx_[i]);
    insert(i);
    return true;
  }
  const std::int32_t row = cy_[i] + step;
  if (!periodic_y_ && (row < 0 || row >= ny_)) return false;
  remove(i);
  uy_[i] += step;
  cy_[i] = row < 0 ? row + ny_ : (row >= ny_ ? row - ny_ : row);
  insert(i);
  return true;
}

void CellScheduler::wrap(std::uint32_t i, Direction d) {
  if (d == kPlusX) ux_[i] -= nx_;
  if (d == kMinusX) ux_[i] += nx_;
  if (d == kPlusY) uy_[i] -= ny_;
  if (d == kMinusY) uy_[i] += ny_;
}

}  // namespace granflow::eddm
