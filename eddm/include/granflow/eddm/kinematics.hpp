#pragma once
/// \file kinematics.hpp
/// The geometry kernels of event-driven dynamics: when two disks in free flight touch, when a
/// disk reaches a line. Pure functions of numbers, no simulation types (DynamO's
/// magnet/intersection layer). Units as in granflow/geometry/units.hpp.
#include <cmath>
#include <limits>

namespace granflow::eddm {

/// "No event": the time of an event that never happens.
inline constexpr double kNever = std::numeric_limits<double>::infinity();

/// Time until two disks in free flight touch, from one instant: separation (dx, dy) = r_i - r_j
/// (minimum image, in d), relative velocity (dvx, dvy) = v_i - v_j (in d gamma_w), contact
/// distance sigma = r_i + r_j (in d) growing at sigma_rate (in d gamma_w; 0 without growth).
/// Returns the time in 1/gamma_w, or kNever.
///
/// Robust against round-off by deciding on the sign of the approach rate
/// b = r.v - sigma sigma_rate, never on a computed overlap alone:
///   - touching or overlapping (|r| <= sigma): 0 if approaching (b < 0), else kNever, so a pair
///     that has just collided (b > 0 after the rule) never re-collides, and an overlapping pair
///     that turns towards each other collides at once instead of tunnelling;
///   - apart: the first root of |r + v t| = sigma + sigma_rate t in the cancellation-free form
///     t = c / (-b + sqrt(b^2 - a c)) (c = |r|^2 - sigma^2 > 0, a = |v|^2 - sigma_rate^2), so a
///     grazing pair (b^2 ~ a c) gets a finite time and an almost touching one a small one.
inline double time_to_contact(double dx, double dy, double dvx, double dvy, double sigma,
                              double sigma_rate) {
  const double b = dx * dvx + dy * dvy - sigma * sigma_rate;
  if (b >= 0.0 && sigma_rate == 0.0) return kNever;  // separating (most pairs): nothing more
  const double c = dx * dx + dy * dy - sigma * sigma;
  if (c <= 0.0) return b < 0.0 ? 0.0 : kNever;
  const double a = dvx * dvx + dvy * dvy - sigma_rate * sigma_rate;
  if (b >= 0.0 && a >= 0.0) return kNever;  // apart and separating, growth cannot catch up
  const double disc = b * b - a * c;
  if (disc < 0.0) return kNever;  // passing each other (a > 0 here)
  return c / (-b + std::sqrt(disc));
}

/// Time until a coordinate x moving at speed v (in d gamma_w) leaves the interval [lo, hi]
/// (in d): 0 if it is already at or beyond the boundary it moves towards, kNever if v = 0.
inline double time_to_leave(double x, double v, double lo, double hi) {
  if (v > 0.0) return hi > x ? (hi - x) / v : 0.0;
  if (v < 0.0) return lo < x ? (lo - x) / v : 0.0;
  return kNever;
}

}  // namespace granflow::eddm
