#pragma once
/// \file snapshot_io.hpp
/// Visualisation snapshots of a configuration, for OVITO and ParaView. Both are text,
/// every double with 17 significant digits, in granflow units (units.hpp: lengths in d,
/// velocities in d gamma_w, angular velocities in gamma_w). A file of many frames is the
/// concatenation of the frames (LAMMPS dump) or one file per frame (VTK).
#include <cstdint>
#include <string>

#include "granflow/geometry/configuration.hpp"
#include "granflow/geometry/lammps_io.hpp"

namespace granflow {

/// One frame of a LAMMPS text dump:
///   ITEM: TIMESTEP / ITEM: NUMBER OF ATOMS / ITEM: BOX BOUNDS pp ff pp (pp pp pp for a
///   periodic box, the box of lammps_box) / ITEM: ATOMS id type x y z radius vx vy omegaz.
/// `id` is the LAMMPS id (granflow id + 1, as in lammps_io.hpp), `type` the LAMMPS type of
/// the body, z = 0. `timestep` is written as the frame's TIMESTEP (e.g. Configuration::step).
/// Throws InputError for a bad type mapping.
std::string format_lammps_dump(const Configuration& config, const LammpsTypes& types,
                               std::uint64_t timestep);

/// A legacy VTK file (ASCII POLYDATA): one point per disk centre (z = 0), one vertex cell
/// per point so that the points render without a filter, and POINT_DATA: the scalars
/// `radius` (in d), the vectors `velocity` (vx, vy, 0, in d gamma_w), and a FIELD block of
/// `body` (0 flowing, 1 bottom wall, 2 top wall), `id` (the granflow id) and `omega` (in
/// gamma_w): VTK's reader keeps only the first SCALARS block by default but every FIELD
/// array. In ParaView, glyph the points with spheres scaled by `radius` (scale factor 2,
/// as a sphere glyph has unit diameter).
std::string format_vtk(const Configuration& config);

}  // namespace granflow
