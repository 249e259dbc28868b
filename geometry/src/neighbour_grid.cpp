#include "granflow/geometry/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

namespace granflow {
namespace {

inline bool both_walls(const PairQuery& q, std::size_t i, std::size_t j) {
  return q.body[i] != Body::kFlowing && q.body[j] != Body::kFlowing;
}

/// Tests one pair with the minimum-image shift; appends it if it is a candidate.
inline void test_pair(const PairQuery& q, std::uint32_t i, std::uint32_t j,
                      std::vector<PairCandidate>& out) {
  if (both_walls(q, i, j)) return;
  const Cell& c = *q.cell;
  const double raw_x = q.x[i] - q.x[j];
  const double raw_y = q.y[i] - q.y[j];
  const double sx = c.min_image_x(raw_x) - raw_x;
  const double sy = c.min_image_y(raw_y) - raw_y;
  const double dx = raw_x + sx, dy = raw_y + sy;
  const double reach = q.radius[i] + q.radius[j] + q.skin;
  if (dx * dx + dy * dy < reach * reach) out.push_back({i, j, sx, sy});
}

}  // namespace

void find_pairs_reference(const PairQuery& q, std::vector<PairCandidate>& out) {
  out.clear();
  for (std::uint32_t i = 0; i < q.count; ++i)
    for (std::uint32_t j = i + 1; j < q.count; ++j) test_pair(q, i, j, out);
}

void NeighbourGrid::build(const PairQuery& q) {
  const Cell& c = *q.cell;
  double r_max = 0.0;
  for (std::size_t i = 0; i < q.count; ++i) r_max = std::max(r_max, q.radius[i]);
  const double side = 2.0 * r_max + q.skin;
  nx_ = static_cast<int>(std::floor(c.length / side));
  double y_lo = 0.0, y_hi = c.box_height;
  if (!c.periodic_y) {
    y_lo = y_hi = q.count ? q.y[0] : 0.0;
    for (std::size_t i = 0; i < q.count; ++i) {
      y_lo = std::min(y_lo, q.y[i]);
      y_hi = std::max(y_hi, q.y[i]);
    }
  }
  ny_ = std::max(1, static_cast<int>(std::floor((y_hi - y_lo) / side)));
  reference_ = nx_ < 3 || (c.periodic_y && ny_ < 3);
  sorted_.resize(q.count);
  if (reference_) {
    for (std::uint32_t i = 0; i < q.count; ++i) sorted_[i] = i;
    return;
  }
  side_x_ = c.length / nx_;
  side_y_ = std::max((y_hi - y_lo) / ny_, side);
  if (c.periodic_y) side_y_ = c.box_height / ny_;
  y0_ = y_lo;
  // Counting sort of the disks by cell: stable, so the order is a function of the input.
  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_;
  cell_of_.resize(q.count);
  start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < q.count; ++i) {
    int cx = std::min(nx_ - 1, std::max(0, static_cast<int>(q.x[i] / side_x_)));
    int cy = std::min(ny_ - 1, std::max(0, static_cast<int>((q.y[i] - y0_) / side_y_)));
    cell_of_[i] = static_cast<std::uint32_t>(cy * nx_ + cx);
    ++start_[cell_of_[i] + 1];
  }
  for (std::size_t k = 0; k < ncell; ++k) start_[k + 1] += start_[k];
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::uint32_t i = 0; i < q.count; ++i) sorted_[fill_[cell_of_[i]]++] = i;
}

void NeighbourGrid::find_pairs(const PairQuery& q, std::vector<PairCandidate>& out) const {
  if (reference_) {
    find_pairs_reference(q, out);
    return;
  }
  out.clear();
  const bool wrap_y = q.cell->periodic_y;
  // Half stencil: the cell itself, then east, north-west, north, north-east.
  static constexpr int kStencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < ny_; ++cy) {
    for (int cx = 0; cx < nx_; ++cx) {
      const std::size_t home = static_cast<std::size_t>(cy) * nx_ + cx;
      for (std::uint32_t a = start_[home]; a < start_[home + 1]; ++a)
        for (std::uint32_t b = a + 1; b < start_[home + 1]; ++b)
          test_pair(q, sorted_[a], sorted_[b], out);
      for (const auto& s : kStencil) {
        int ox = cx + s[0], oy = cy + s[1];
        ox = (ox + nx_) % nx_;
        if (oy >= ny_) {
          if (!wrap_y) continue;
          oy -= ny_;
        }
        const std::size_t other = static_cast<std::size_t>(oy) * nx_ + ox;
        for (std::uint32_t a = start_[home]; a < start_[home + 1]; ++a)
          for (std::uint32_t b = start_[other]; b < start_[other + 1]; ++b)
            test_pair(q, sorted_[a], sorted_[b], out);
      }
    }
  }
}

}  // namespace granflow
