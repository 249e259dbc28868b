#pragma once
/// \file fields.hpp
/// The measurement vocabulary both engines share (conventions in units.hpp): fields on
/// horizontal strips, stress tensors, wall stresses, the strips of the flowing region and of
/// the central band. Each engine measures them its own way (engine/measure.hpp: forces at an
/// instant; eddm/measure.hpp: impulses over an interval).
#include <cstddef>
#include <vector>

#include "granflow/geometry/cell.hpp"
#include "granflow/geometry/configuration.hpp"

namespace granflow {

/// Fields resolved on horizontal strips (y-bins or any y-band), at one instant. Conventions
/// (stress sign, temperature) in units.hpp. Strip k is [edges[k], edges[k+1]).
struct StripFields {
  std::vector<double> edges;  ///< strip boundaries, increasing, in d
  std::vector<double> phi;    ///< area fraction (exact disk-strip areas, wall disks included)
  std::vector<double>
      u;  ///< mean x velocity of the flowing disks (area- and mass-weighted), in d gamma_w
  std::vector<double> v;  ///< mean y velocity, in d gamma_w
  std::vector<double>
      temperature;  ///< T = <m |v - u|^2> / 2 per flowing disk, in m_p d^2 gamma_w^2
  std::vector<double> coordination;  ///< contacts per flowing disk with its centre in the strip
  std::vector<double> kinetic_xx, kinetic_xy, kinetic_yy;  ///< kinetic stress, in m_p gamma_w^2
  std::vector<double> contact_xx, contact_xy, contact_yx,
      contact_yy;  ///< contact stress f_a l_b / A

  std::size_t size() const { return phi.size(); }
  double sigma_xx(std::size_t k) const { return kinetic_xx[k] + contact_xx[k]; }
  double sigma_xy(std::size_t k) const { return kinetic_xy[k] + contact_xy[k]; }
  double sigma_yy(std::size_t k) const { return kinetic_yy[k] + contact_yy[k]; }
};

/// Wall stresses (units.hpp): pressure and shear stress along the drive, averaged over both
/// walls, in m_p gamma_w^2.
struct WallStress {
  double pressure = 0.0;
  double shear = 0.0;
};
/// Sign of the drive: +1 when the top wall moves in +x relative to the bottom wall, else -1.
double shear_sign(const WallState& walls);

/// A stress tensor, compression positive (units.hpp), in m_p gamma_w^2.
struct StressTensor {
  double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
  double pressure() const { return 0.5 * (xx + yy); }  ///< mean normal stress (2D)
};
/// Strip edges: \a bins equal bins over the flowing region [y_b, y_t].
std::vector<double> flow_bins(const Cell& cell, std::size_t bins);
/// The central band |y - y_c| <= H/6 as one strip.
std::vector<double> central_band(const Cell& cell);

}  // namespace granflow
