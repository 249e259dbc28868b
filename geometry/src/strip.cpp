#include "granflow/geometry/strip.hpp"

#include <algorithm>
#include <cmath>

#include "granflow/geometry/units.hpp"

namespace granflow {

double disk_area_below(double yc, double r, double h) {
  const double u = h - yc;
  if (u <= -r) return 0.0;
  if (u >= r) return kPi * r * r;
  // Integral of the chord length 2 sqrt(r^2 - s^2) for s from -r to u.
  return u * std::sqrt(r * r - u * u) + r * r * std::asin(u / r) + 0.5 * kPi * r * r;
}

double segment_strip_fraction(double ya, double yb, double y0, double y1) {
  const double lo = std::min(ya, yb);
  const double hi = std::max(ya, yb);
  const double extent = hi - lo;
  if (extent <= 1e-12) {
    const double mid = 0.5 * (lo + hi);
    return (mid >= y0 && mid < y1) ? 1.0 : 0.0;
  }
  const double inside = std::min(hi, y1) - std::max(lo, y0);
  return inside > 0.0 ? inside / extent : 0.0;
}

}  // namespace granflow
