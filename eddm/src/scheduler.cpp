#include "granflow/eddm/scheduler.hpp"

#include <algorithm>
#include <cmath>

namespace granflow::eddm {

bool CellScheduler::build(const Cell& cell, DiskStreams& disks, double reach) {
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
  head_.assign(static_cast<std::size_t>(nx_) * ny_, kNil);
  DiskRecord* rec = disks.records();
  for (std::size_t i = 0; i < n; ++i) {
    CellLink& l = rec[i].cell;
    l.next = kNil;
    l.ux = std::clamp(static_cast<std::int32_t>(std::floor(disks.x(i) / side_x_)), 0, nx_ - 1);
    l.uy =
        std::clamp(static_cast<std::int32_t>(std::floor((disks.y(i) - y0_) / side_y_)), 0, ny_ - 1);
  }
  // Pushed to the front, so inserting from the last disk leaves each list increasing.
  for (std::size_t k = n; k-- > 0;) insert(rec, static_cast<std::uint32_t>(k));
  return true;
}

std::vector<std::uint32_t> CellScheduler::bin_order(const DiskStreams& disks) const {
  const DiskRecord* rec = disks.records();
  std::vector<std::uint32_t> order;
  order.reserve(disks.size());
  for (const std::uint32_t first : head_)
    for (std::uint32_t j = first; j != kNil; j = rec[j].cell.next) order.push_back(j);
  return order;
}

void CellScheduler::insert(DiskRecord* rec, std::uint32_t i) {
  std::uint32_t& head = head_[bin_of(rec[i].cell)];
  rec[i].cell.next = head;
  head = i;
}

void CellScheduler::remove(DiskRecord* rec, std::uint32_t i) {
  // The list order of the others stays (it is the order in which a scan meets them).
  std::uint32_t* at = &head_[bin_of(rec[i].cell)];
  while (*at != i) at = &rec[*at].cell.next;
  *at = rec[i].cell.next;
}

Event CellScheduler::next_crossing(std::uint32_t i, const DiskStreams& disks) const {
  const double t0 = disks.stamp(i);
  const double x = disks.x_at(i, t0), y = disks.y_at(i, t0);
  const double vx = disks.vx(i), vy = disks.vy(i);
  const std::int32_t ux = disks.records()[i].cell.ux, uy = disks.records()[i].cell.uy;
  const double tx = time_to_leave(x, vx, ux * side_x_, (ux + 1) * side_x_);
  const double ty = time_to_leave(y, vy, y0_ + uy * side_y_, y0_ + (uy + 1) * side_y_);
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

bool CellScheduler::cross(std::uint32_t i, Direction d, DiskStreams& disks) {
  const std::int32_t step = (d == kPlusX || d == kPlusY) ? 1 : -1;
  DiskRecord* rec = disks.records();
  CellLink& l = rec[i].cell;
  if (d == kPlusY || d == kMinusY) {
    const std::int32_t r = row(l.uy + step);
    if (r < 0 || r >= ny_) return false;
  }
  remove(rec, i);
  (d == kPlusX || d == kMinusX ? l.ux : l.uy) += step;
  insert(rec, i);
  return true;
}

void CellScheduler::wrap(std::uint32_t i, Direction d, DiskStreams& disks) const {
  // The bin stays: only the unwrapped coordinate moves by one period.
  CellLink& l = disks.records()[i].cell;
  if (d == kPlusX) l.ux -= nx_;
  if (d == kMinusX) l.ux += nx_;
  if (d == kPlusY) l.uy -= ny_;
  if (d == kMinusY) l.uy += ny_;
}

}  // namespace granflow::eddm
