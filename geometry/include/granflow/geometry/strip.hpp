#pragma once

namespace granflow {

/// Area of the part of a disk (centre height yc, radius r) below height h, in d^2. Exact:
/// h sqrt(r^2 - h'^2) + r^2 asin(h'/r) + pi r^2 / 2 with h' = h - yc clamped to [-r, r].
double disk_area_below(double yc, double r, double h);

/// Exact area of a disk inside the horizontal strip y0 <= y < y1, in d^2.
inline double disk_strip_area(double yc, double r, double y0, double y1) {
  return disk_area_below(yc, r, y1) - disk_area_below(yc, r, y0);
}

/// Fraction of a segment between heights ya and yb that lies in [y0, y1): the share of a
/// contact's branch vector attributed to a strip when the contact stress is resolved in y.
/// A horizontal segment counts wholly in the strip that holds it.
double segment_strip_fraction(double ya, double yb, double y0, double y1);

}  // namespace granflow
