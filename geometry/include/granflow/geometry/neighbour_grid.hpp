#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/geometry/cell.hpp"
#include "granflow/geometry/units.hpp"

namespace granflow {

/// A candidate pair: centre distance below r_i + r_j + skin. The separation to use is
/// (x_i - x_j + shift_x, y_i - y_j + shift_y): the periodic image fixed at build time.
struct PairCandidate {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  double shift_x = 0.0;  ///< in d: 0 or +-L
  double shift_y = 0.0;  ///< in d: 0, or +-box height in a periodic box
};

/// What the pair finders read: positions (wrapped into the cell), radii and bodies.
/// Pairs of two wall disks are never listed (walls are rigid).
struct PairQuery {
  const Cell* cell = nullptr;
  const double* x = nullptr;
  const double* y = nullptr;
  const double* radius = nullptr;
  const Body* body = nullptr;
  std::size_t count = 0;
  double skin = 0.0;  ///< in d
};

/// The O(N^2) reference: every pair tested once. Slow and obviously correct.
void find_pairs_reference(const PairQuery& q, std::vector<PairCandidate>& out);

/// A uniform cell grid for polydisperse disks: cell side >= 2 r_max + skin, so candidates lie
/// in the 3 x 3 block around a disk's cell; a half stencil lists each pair once. Falls back to
/// the reference when the cell is too small for three grid cells across a periodic direction.
class NeighbourGrid {
 public:
  /// Bins the disks; afterwards `cell_order()` lists them cell by cell.
  void build(const PairQuery& q);
  /// Lists the candidate pairs of the last build.
  void find_pairs(const PairQuery& q, std::vector<PairCandidate>& out) const;
  /// Disk indices sorted by grid cell (row-major in y then x): a cache-friendly order.
  const std::vector<std::uint32_t>& cell_order() const { return sorted_; }
  /// True when the last build fell back to the all-pairs reference.
  bool uses_reference() const { return reference_; }

 private:
  bool reference_ = false;
  int nx_ = 1, ny_ = 1;
  double side_x_ = 1.0, side_y_ = 1.0, y0_ = 0.0;
  std::vector<std::uint32_t> cell_of_, start_, sorted_, fill_;
};

}  // namespace granflow
