#pragma once
#include <cmath>

namespace granflow {

/// The simulation cell: periodic in x; in y bounded by two rough walls or periodic.
/// See units.hpp for the coordinate convention.
struct Cell {
  double length = 45.0;         ///< L, the period in x, in d
  bool periodic_y = false;      ///< true for gas tests: no walls, period `box_height` in y
  double box_height = 0.0;      ///< period in y when periodic_y, in d
  double wall_bottom = 0.0;     ///< y_b, inner boundary of the bottom wall layer, in d
  double wall_top = 0.0;        ///< y_t, inner boundary of the top wall layer, in d
  double wall_thickness = 1.5;  ///< W, thickness of each wall layer, in d

  /// H, height of the flowing region between the walls, in d (box height if periodic).
  double flow_height() const { return periodic_y ? box_height : wall_top - wall_bottom; }
  /// y_c, centre of the flowing region, in d.
  double centre_y() const { return periodic_y ? 0.5 * box_height : 0.5 * (wall_bottom + wall_top); }
  /// Area of the flowing region (or of the periodic box), in d^2.
  double flow_area() const { return length * flow_height(); }

  /// Minimum image of a separation in x, in d.
  double min_image_x(double dx) const { return dx - length * std::nearbyint(dx / length); }
  /// Minimum image of a separation in y (identity with walls), in d.
  double min_image_y(double dy) const {
    return periodic_y ? dy - box_height * std::nearbyint(dy / box_height) : dy;
  }
  /// x wrapped into [0, L), in d.
  double wrap_x(double x) const {
    double w = x - length * std::floor(x / length);
    return w >= length ? w - length : w;
  }
  /// y wrapped into [0, box_height) when periodic, identity otherwise, in d.
  double wrap_y(double y) const {
    if (!periodic_y) return y;
    double w = y - box_height * std::floor(y / box_height);
    return w >= box_height ? w - box_height : w;
  }
};

}  // namespace granflow
