#pragma once
/// \file scheduler.hpp
/// Which pairs of disks to test for collisions: a cell grid (fast) and all pairs (the
/// reference, DynamO's SDumb). Both hand each candidate partner over with the periodic image
/// to use: the separation is (x_i - x_j + shift_x, y_i - y_j + shift_y).
#include <cstdint>
#include <vector>

#include "granflow/eddm/event_queue.hpp"
#include "granflow/eddm/streaming.hpp"
#include "granflow/geometry/cell.hpp"

namespace granflow::eddm {

/// A uniform grid of cells at least one contact distance wide (the largest r_i + r_j, so
/// polydisperse disks are handled by the cell size), so a disk can touch only disks in the
/// 3 x 3 block around its cell. Each disk carries unwrapped cell coordinates (ux, uy), moved
/// by one at each crossing event and by one period at each wrap; its bin is (ux mod nx,
/// uy mod ny). Nothing is re-binned from a coordinate between builds, so round-off cannot put
/// a disk in the wrong bin, and the periodic image of a partner follows exactly from the
/// coordinates. With walls the grid spans both wall layers plus one cell in y.
///
/// Storage: the grid keeps the bins' heads; each disk's place (CellLink: the next disk of its
/// bin's list and its unwrapped cell) is in the scan line of its record (disk_record.hpp),
/// beside its flight, so a bin scan reads a bin head and then one cache line per disk. The
/// lists are singly linked: a crossing unlinks its disk by walking its old bin from the head
/// (a few disks), and a disk is pushed to the front of its new bin without touching the old
/// front disk. Every call takes the streams (the owner of the records). (Before, one 16-byte
/// doubly-linked record per disk in an array of its own: a second line per disk visited;
/// before that, a slot array per bin with room for the fullest bin, plus five per-disk arrays,
/// took 2.6 times the memory per disk at phi = 0.5, mostly empty slots, and missed the cache
/// 1.8 times as often per scan at N = 65536.)
class CellScheduler {
 public:
  /// Bins the disks (positions at the clock, wrapped into the cell) on cells of side >=
  /// \a reach (in d). Returns false, leaving the grid unusable, if a periodic direction has
  /// fewer than 3 cells (the caller falls back to AllPairsScheduler).
  bool build(const Cell& cell, DiskStreams& disks, double reach);

  /// Calls f(j, shift_x, shift_y) for every other disk j in the 3 x 3 block around disk i.
  template <class F>
  void for_each_neighbour(std::uint32_t i, const DiskStreams& disks, F&& f) const;

  /// Calls f(j, shift_x, shift_y) for the disks in the three cells that entered disk i's
  /// 3 x 3 block when it crossed into its cell in direction d.
  template <class F>
  void for_each_new_neighbour(std::uint32_t i, Direction d, const DiskStreams& disks, F&& f) const;

  /// The first time disk i reaches a face of its cell, as an event (local time, kNever if
  /// at rest). Computed from the disk's stored state alone, so it does not depend on when
  /// it is asked.
  Event next_crossing(std::uint32_t i, const DiskStreams& disks) const;
  /// Moves disk i into the neighbouring cell in direction d. False if that leaves the grid
  /// (a grain escaping through a wall).
  bool cross(std::uint32_t i, Direction d, DiskStreams& disks);
  /// Follows a periodic wrap: disk i left the cell in direction d (kPlusX: through x = L)
  /// and was moved back by one period.
  void wrap(std::uint32_t i, Direction d, DiskStreams& disks) const;

  /// Disk indices bin by bin (row-major), in list order within a bin: a cache-friendly
  /// order (right after build(), increasing within a bin).
  std::vector<std::uint32_t> bin_order(const DiskStreams& disks) const;

  int columns() const { return nx_; }
  int rows() const { return ny_; }

 private:
  static constexpr std::uint32_t kNil = 0xffffffffu;
  std::uint32_t bin(std::int32_t cx, std::int32_t cy) const {
    return static_cast<std::uint32_t>(cy * nx_ + cx);
  }
  /// The binned column and row of an unwrapped coordinate: within one period of the grid.
  std::int32_t column(std::int32_t ux) const {
    return ux < 0 ? ux + nx_ : (ux >= nx_ ? ux - nx_ : ux);
  }
  std::int32_t row(std::int32_t uy) const {
    return periodic_y_ ? (uy < 0 ? uy + ny_ : (uy >= ny_ ? uy - ny_ : uy)) : uy;
  }
  std::uint32_t bin_of(const CellLink& l) const { return bin(column(l.ux), row(l.uy)); }
  template <class F>
  void visit_cell(const DiskRecord* rec, std::uint32_t i, std::int32_t ox, std::int32_t oy,
                  F& f) const;
  template <class F>
  void visit_bin(const DiskRecord* rec, std::uint32_t i, std::uint32_t b, std::int32_t ux,
                 std::int32_t uy, F& f) const;
  void insert(DiskRecord* rec, std::uint32_t i);
  void remove(DiskRecord* rec, std::uint32_t i);

  int nx_ = 0, ny_ = 0;
  bool periodic_y_ = false;
  double length_ = 0.0, height_ = 0.0;  // periods, in d
  double side_x_ = 1.0, side_y_ = 1.0, y0_ = 0.0;
  std::vector<std::uint32_t> head_;  // first disk of each bin's list, kNil if empty
};

/// The reference scheduler: every other disk, in each of its periodic images next to the
/// cell (x: -L, 0, +L; y likewise in a periodic box). Positions stay within the cell (wrap
/// events), so the images cover every contact before the next wrap. O(N) per prediction;
/// slow and obviously correct.
class AllPairsScheduler {
 public:
  bool build(const Cell& cell, const DiskStreams& disks, double) {
    count_ = static_cast<std::uint32_t>(disks.size());
    length_ = cell.length;
    height_ = cell.periodic_y ? cell.box_height : 0.0;
    return true;
  }
  template <class F>
  void for_each_neighbour(std::uint32_t i, const DiskStreams&, F&& f) const {
    const int ky = height_ > 0.0 ? 1 : 0;
    for (std::uint32_t j = 0; j < count_; ++j) {
      if (j == i) continue;
      for (int oy = -ky; oy <= ky; ++oy)
        for (int ox = -1; ox <= 1; ++ox) f(j, ox * length_, oy * height_);
    }
  }
  template <class F>  // never crosses
  void for_each_new_neighbour(std::uint32_t, Direction, const DiskStreams&, F&&) const {}
  Event next_crossing(std::uint32_t, const DiskStreams&) const { return {}; }
  bool cross(std::uint32_t, Direction, DiskStreams&) { return true; }
  void wrap(std::uint32_t, Direction, DiskStreams&) const {}

 private:
  std::uint32_t count_ = 0;
  double length_ = 0.0, height_ = 0.0;
};

template <class F>
void CellScheduler::visit_bin(const DiskRecord* rec, std::uint32_t i, std::uint32_t b,
                              std::int32_t ux, std::int32_t uy, F& f) const {
  for (std::uint32_t j = head_[b]; j != kNil;) {
    const CellLink& l = rec[j].cell;
    if (j != i) {
      // The image of j next to i: ux_j + k nx = ux exactly, k an integer, and k is -1, 0 or
      // 1 since wraps keep every unwrapped coordinate within one cell of the grid.
      const std::int32_t dx = ux - l.ux, dy = uy - l.uy;
      f(j, dx == 0 ? 0.0 : (dx > 0 ? -length_ : length_),
        dy == 0 ? 0.0 : (dy > 0 ? -height_ : height_));
    }
    j = l.next;
  }
}

template <class F>
void CellScheduler::visit_cell(const DiskRecord* rec, std::uint32_t i, std::int32_t ox,
                               std::int32_t oy, F& f) const {
  const CellLink& l = rec[i].cell;
  const std::int32_t r = row(l.uy + oy);
  if (r < 0 || r >= ny_) return;  // beyond a wall layer (periodic rows are always inside)
  visit_bin(rec, i, bin(column(l.ux + ox), r), l.ux + ox, l.uy + oy, f);
}

template <class F>
void CellScheduler::for_each_neighbour(std::uint32_t i, const DiskStreams& disks, F&& f) const {
  // The three columns once (wrapped), then each row of the block.
  const DiskRecord* rec = disks.records();
  const std::int32_t ux = rec[i].cell.ux, uy = rec[i].cell.uy, cx = column(ux);
  const std::int32_t cols[3] = {cx == 0 ? nx_ - 1 : cx - 1, cx, cx == nx_ - 1 ? 0 : cx + 1};
  for (std::int32_t oy = -1; oy <= 1; ++oy) {
    const std::int32_t r = row(uy + oy);
    if (r < 0 || r >= ny_) continue;
    const std::uint32_t base = static_cast<std::uint32_t>(r * nx_);
    for (std::int32_t ox = 0; ox < 3; ++ox)
      visit_bin(rec, i, base + static_cast<std::uint32_t>(cols[ox]), ux + ox - 1, uy + oy, f);
  }
}

template <class F>
void CellScheduler::for_each_new_neighbour(std::uint32_t i, Direction d, const DiskStreams& disks,
                                           F&& f) const {
  const DiskRecord* rec = disks.records();
  const bool along_x = d == kPlusX || d == kMinusX;
  const std::int32_t far = (d == kPlusX || d == kPlusY) ? 1 : -1;
  for (std::int32_t k = -1; k <= 1; ++k) {
    if (along_x)
      visit_cell(rec, i, far, k, f);
    else
      visit_cell(rec, i, k, far, f);
  }
}

}  // namespace granflow::eddm
