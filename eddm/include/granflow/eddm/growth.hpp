#pragma once
/// \file growth.hpp
/// Dense hard-disk starts by Lubachevsky-Stillinger growth (Lubachevsky & Stillinger,
/// J. Stat. Phys. 60, 561 (1990)): the disks grow in a fixed box during an event-driven run,
/// with the velocities rescaled now and then to hold the temperature, until the area
/// fraction is reached; then all lengths are scaled back so the diameters are the drawn ones.
#include "granflow/geometry/configuration.hpp"
#include "granflow/geometry/packing.hpp"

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

/// The paper's walled cell (periodic x, rough walls of layers W, make_wall_cell's wall
/// construction) at a global area fraction phi_G beyond random placement, without overlaps:
///  1. the walls of make_wall_cell(cell) (cell.height, cell.packing_fraction ignored); the
///     height H chosen so that the N drawn flowing disks plus the walls' parts inside the
///     flowing region fill phi_G of L H (the measured phi_G differs by the flowing disks'
///     parts that reach into the wall layers: a few 1e-3);
///  2. every disk, wall disks included, shrunk about its centre by lambda =
///     sqrt(phi_G / 0.4), the flowing ones placed by random sequential addition (largest
///     first) at centres inside the flowing region;
///  3. Lubachevsky-Stillinger growth of every radius by lambda in an elastic smooth eddm run
///     with static walls (wall disks grow in place; pairs of wall disks never interact), the
///     temperature held at spec.temperature; radii then set to the drawn ones exactly.
/// Result: walls at rest (walls.top_vx = 0), flowing velocities at spec.temperature with zero
/// momentum, min_surface_gap >= 0. Throws InputError if growth stalls (jamming: beyond
/// phi_G ~ 0.81 for the paper's disks) or placement fails.
Configuration grow_wall_cell(const WallCellSpec& cell, double packing_fraction,
                             const GrowthSpec& spec = {});

}  // namespace granflow::eddm
