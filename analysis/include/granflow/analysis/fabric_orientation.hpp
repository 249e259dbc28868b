#pragma once
/// \file fabric_orientation.hpp
/// The principal axes of the central band's contact fabric through a relaxation: the
/// anisotropy a and the direction theta_a of the major axis (geometry/fabric.hpp, Eigen's
/// eigen-decomposition) of the half-period-mean fabric at every sample time, rebuilt from
/// its components along the drive, a_s = -4 s F_xy and a_n = 2 (F_xx - F_yy), as
/// F = 1/2 + [[a_n, -a_s], [-a_s, -a_n]] / 4 (trace 1; the frame folded so that the new drive
/// is positive). In steady shear along +x with du/dy > 0 the normals gather along the
/// compression axis, theta_a = -45 degrees (135); just after a reversal the old structure
/// has theta_a = +45. Between the two the major axis turns by 90 degrees and the anisotropy
/// dips: the microscopic signature of a reversal that the paper does not show.
#include <vector>

#include "granflow/analysis/fit_result.hpp"

namespace granflow::analysis {

struct FabricOrientation {
  std::vector<double> anisotropy;  ///< a(t) per sample time, in [0, 2]
  /// theta_a(t) in degrees, unwrapped along t (each sample within 90 degrees of the one
  /// before, the first in (-90, 90]), so a turn shows its sense: +45 -> -45 through 0, or
  /// +45 -> 135 through 90.
  std::vector<double> direction;
  /// At the first sample; theta_a in (-90, 90].
  double first_anisotropy = kNaN, first_direction = kNaN;
  double min_anisotropy = kNaN, min_time = kNaN;  ///< the dip and its sample time
  /// Means over t >= plateau_from; theta_a folded into (-90, 90] (the axis is a line).
  double relaxed_anisotropy = kNaN, relaxed_direction = kNaN;
  /// The half turn: the first time a_s changes sign (linear between samples), where the
  /// major axis passes 0 degrees (a_n > 0 there: horizontal) or 90 (a_n < 0: vertical) on
  /// its way from +45 to -45; NaN when a_s keeps its sign.
  double half_turn_time = kNaN;
  double half_turn_normal = kNaN;  ///< a_n at the half turn (= +-a there)
};

/// From the half-period means of a_s and a_n at the sample times \a t (equal lengths), the
/// relaxed values over the samples with t >= \a plateau_from (the last sample alone when none
/// is). Empty series give an empty result.
FabricOrientation fabric_orientation(const std::vector<double>& t, const std::vector<double>& shear,
                                     const std::vector<double>& normal, double plateau_from);

}  // namespace granflow::analysis
