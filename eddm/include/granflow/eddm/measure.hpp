#pragma once
/// \file measure.hpp
/// Measurements on the event-driven engine, with the soft engine's conventions (units.hpp,
/// engine/measure.hpp): compression-positive stress
///   sigma_ab = (1/A) [ <sum_i m_i v'_a v'_b> + sum_collisions J_a l_b / dt ],
/// the collisional part being the impulse analogue of sum f_a l_b (J on disk i, l = r_i - r_j
/// at contact); wall stresses as impulse on the walls per time per length.
#include <cstddef>
#include <vector>

#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/fields.hpp"

namespace granflow::eddm {

/// Time averages over the interval between two totals of one simulation.
struct IntervalAverages {
  double duration = 0.0;             ///< in 1/gamma_w
  std::uint64_t collisions = 0;      ///< in the interval, walls included
  double collision_rate = 0.0;       ///< collisions per unit time per flowing disk, in gamma_w
  double tc_elastic_fraction = 0.0;  ///< share of the collisions made elastic by the TC model
  StressTensor kinetic;              ///< about the interval's mean velocity, in m_p gamma_w^2
  StressTensor collisional;          ///< in m_p gamma_w^2
  /// <sum m |v'|^2 / 2> / N over the flowing disks (translation), in m_p d^2 gamma_w^2.
  double temperature = 0.0;
  WallStress walls;  ///< pressure and shear stress along the drive, averaged over both walls

  StressTensor stress() const;  ///< kinetic + collisional
  /// Z = P A / (N T) with P = (sigma_xx + sigma_yy) / 2 of the whole stress.
  double compressibility(double area, std::size_t n) const;
};

/// Averages between totals \a a and \a b (b later) of \a sim, over its flowing area.
IntervalAverages interval_averages(const Simulation& sim, const CollisionTotals& a,
                                   const CollisionTotals& b);

/// Granular temperature at the clock: sum m |v - u|^2 / (2 N) over the flowing disks, u their
/// mean velocity (translation only), in m_p d^2 gamma_w^2.
double temperature(const Simulation& sim);

/// Area fraction, mean velocity (u, v), temperature and kinetic stress on horizontal strips
/// at the clock, as engine's measure_strips (exact disk-strip areas, periodic images in a
/// periodic box); contact_* and coordination are left zero (collisional stress is a time
/// average here, see interval_averages).
StripFields measure_strips(const Simulation& sim, const std::vector<double>& edges);

}  // namespace granflow::eddm
