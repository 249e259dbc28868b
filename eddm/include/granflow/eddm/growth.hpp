#pragma once
/// \file growth.hpp
/// Dense hard-disk starts by Lubachevsky-Stillinger growth (Lubachevsky & Stillinger,
/// J. Stat. Phys. 60, 561 (1990)): the disks grow in a fixed box during an event-driven run,
/// with the velocities rescaled now and then to hold the temperature, until the area
/// fraction is reached; then all lengths are scaled back so the diameters are the drawn ones.
#include "granflow/geometry/configuration.hpp"

namespace granflow::eddm {

struct GrowthSpec {
  double packing_fraction = 0.7;  ///< target area fraction
  /// Growth speed of a disk of the mean diameter over the thermal speed sqrt(T/m),
  /// dimensionless: slow growth (<< 1) keeps the fluid near equilibrium.
  double speed = 0.05;
  double temperature = 1.0;  ///< held during growth, in m_p d^2 gamma_w^2
  /// Time between velocity rescalings, in mean free flights at the start (>= 1).
  double rescale_every = 2.0;
};

/// Grows the disks of a periodic box (no walls) from their current area fraction to
/// spec.packing_fraction and returns the compressed configuration: same disks and diameters,
/// a smaller box, velocities at spec.temperature, no overlaps beyond round-off. Throws
/// InputError if the target is below the current fraction or beyond jamming (the growth
/// stalls: ~0.82 for polydisperse disks).
Configuration grow_packing(const Configuration& start, const GrowthSpec& spec);

}  // namespace granflow::eddm
