#pragma once
#include <cstddef>
#include <cstdint>

#include "granflow/geometry/configuration.hpp"
#include "granflow/geometry/diameters.hpp"

namespace granflow {

/// A sheared cell of the paper: rough walls at the bottom and top, N flowing disks between.
struct WallCellSpec {
  std::size_t flowing = 800;  ///< N, number of flowing disks
  double length = 45.0;       ///< L, in d
  double height = 0.0;        ///< initial H of the flowing region, in d (0: from phi)
  double packing_fraction =
      0.45;  ///< initial area fraction of the flowing disks, used when height == 0
  double wall_thickness = 1.5;     ///< W, in d
  DiameterDistribution diameters;  ///< flowing and wall disks alike
  std::uint64_t seed = 1;
};

/// Builds a wall cell without overlaps, reproducibly from the seed:
///  - each wall is a layer of thickness W of disks drawn like the bulk: a closed row of
///    mutually touching disks on the layer's outer face (no gap a disk can pass), then
///    disks dropped at random x onto it while their centres stay inside the layer;
///  - the flowing disks are placed by random sequential addition, largest first, between
///    the walls. Random placement jams near phi ~ 0.5: denser cells are made by `prepare`,
///    which compresses under an imposed wall stress.
/// Ids: flowing disks 0..N-1, then the bottom wall, then the top wall.
/// Throws InputError when the disks cannot be placed (names the cause and the limit).
Configuration make_wall_cell(const WallCellSpec& spec);

/// Walls cut from a packing, the literal reading of the paper's "walls made of similar
/// particles, all whose centres lie within W of the face move with the wall": of the
/// flowing disks of \a packing (typically a sheared wall cell with more disks than needed),
/// the \a flowing middle ones by centre height stay flowing; each face lies halfway between
/// the outermost flowing centre and the next disk's centre; every other flowing disk whose
/// centre lies within \a wall_thickness of a face, on the outer side, becomes a disk of that
/// wall; everything else (the old walls included) is dropped. Behind each slab a closed row
/// of disks of the mean diameter, ceil(L / <D>) of them evenly spaced with their centres on
/// the wall's outer face, closes the channels a cut slab has. y is shifted so the new
/// bottom wall's outer face is at 0. Positions and velocities of the flowing disks, and
/// the tangential springs of the contacts that remain, are kept (a spring whose pair
/// changes order under the new ids changes sign with the tangent); wall disks are at rest;
/// forces and the neighbour-list positions are cleared. Ids: flowing 0..N-1 in their old
/// order, then the bottom wall (its slab, then its row), then the top wall (slab, row). Throws
/// InputError when the packing has too few flowing disks for N plus a layer of thickness W on each
/// side.
Configuration cut_walls(const Configuration& packing, std::size_t flowing, double wall_thickness);

/// A periodic box of flowing disks (no walls), for gas tests.
struct BoxSpec {
  std::size_t count = 1024;       ///< N
  double packing_fraction = 0.3;  ///< area fraction
  double aspect = 1.0;            ///< box height / box length (random placement only)
  DiameterDistribution diameters;
  std::uint64_t seed = 1;
};

/// Builds a periodic box at the requested area fraction: random sequential addition up to
/// phi = 0.45, a triangular lattice with random vacancies above (spacing at least the largest
/// diameter, so the box is near square; InputError if that cannot reach phi).
Configuration make_periodic_box(const BoxSpec& spec);

/// \a copies periodic copies of a configuration side by side in x (a cell \a copies times
/// longer, same height): disk ids and contact histories are offset per copy, velocities,
/// forces and springs copied, so the wider cell starts in the same state as the original.
Configuration tile_x(const Configuration& config, int copies);

/// Area fraction of all disks in the flowing region (exact strip areas; wall disks that
/// reach into the region count with their inside part), or of the periodic box.
double global_packing_fraction(const Configuration& config);

/// Smallest distance between disk surfaces over all pairs (negative = overlap), in d. O(N^2).
double min_surface_gap(const Configuration& config);

}  // namespace granflow
