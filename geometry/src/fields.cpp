#include "granflow/geometry/fields.hpp"

namespace granflow {

std::vector<double> flow_bins(const Cell& cell, std::size_t bins) {
  std::vector<double> edges(bins + 1);
  const double y0 = cell.periodic_y ? 0.0 : cell.wall_bottom, h = cell.flow_height();
  for (std::size_t k = 0; k <= bins; ++k)
    edges[k] = y0 + h * static_cast<double>(k) / static_cast<double>(bins);
  return edges;
}

std::vector<double> central_band(const Cell& cell) {
  const double yc = cell.centre_y(), half = cell.flow_height() / 6.0;
  return {yc - half, yc + half};
}

double shear_sign(const WallState& walls) { return walls.top_vx >= walls.bottom_vx ? 1.0 : -1.0; }

}  // namespace granflow
