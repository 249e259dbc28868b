#pragma once
/// \file lammps_io.hpp
/// LAMMPS data files (`atom_style sphere`, 2D) to and from granflow configurations.
///
/// Conventions of the exchange
///   - ids: LAMMPS ids start at 1, granflow ids at 0. Export writes `id + 1`, import reads
///     `id - 1`; the dump of snapshot_io.hpp uses the same LAMMPS id.
///   - lengths, velocities and angular velocities are taken over unchanged (granflow units,
///     units.hpp; use `units lj` in LAMMPS). The disk spins about z: omega is wz.
///   - mass: LAMMPS stores a `density` per atom and sets mass = density * 4/3 pi r^3, the
///     volume of a SPHERE, also with `dimension 2` (checked with LAMMPS 29 Sep 2021). Export
///     writes density = m / (4/3 pi r^3) so LAMMPS's mass is granflow's disk mass
///     m = rho pi r^2; import computes m = lammps_mass(diameter, density), bit for bit what
///     LAMMPS computes. Where that product cannot give back the exact double m (about one
///     disk in ten: not every double is a multiple of 4/3 pi r^3 in floating point), export
///     appends `# mass=M` to the Atoms line (LAMMPS ignores comments; its own mass is then
///     one ulp off) and import uses M when it agrees with the density to 1e-12.
///   - inertia: LAMMPS gives a sphere 2/5 m r^2; a LAMMPS input must use the disk
///     conventions (`fix nve/sphere disc`, `set ... density/disc`) to get granflow's
///     m r^2 / 2. bench/lammps inputs handle that; the data file cannot.
///   - box: x in [0, L); y over the full wall layers, [y_b - W, y_t + W] (boundary `p f p`),
///     or [0, box_height] for a periodic box (`p p p`); z in [-0.5, 0.5].
///   - a granflow-written file keeps the cell metadata LAMMPS has no place for (walls,
///     diameter distribution, rho, time, step, wall velocities, Configuration::properties)
///     in `# granflow ...` comment lines of the header. Orientation angles, forces, contact history
///     and the RNG state are not carried (LAMMPS `atom_style sphere` has no orientation): import
///     sets them to zero/empty.
#include <string>

#include "granflow/geometry/configuration.hpp"

namespace granflow {

/// LAMMPS atom type of each granflow body. The three types must be positive and distinct.
struct LammpsTypes {
  int flowing = 1, bottom_wall = 2, top_wall = 3;
};

/// Throws InputError if the types are not positive and distinct (names the mapping).
void check_lammps_types(const LammpsTypes& types);
/// The LAMMPS atom type of a body.
int lammps_type(Body body, const LammpsTypes& types);
/// The mapping as text, `flowing=1 bottom_wall=2 top_wall=3`, for messages.
std::string describe_lammps_types(const LammpsTypes& types);

/// The LAMMPS box of a cell (see the file comment), in d.
struct LammpsBox {
  double xlo = 0.0, xhi = 0.0;   ///< in d
  double ylo = 0.0, yhi = 0.0;   ///< in d
  double zlo = -0.5, zhi = 0.5;  ///< in d
};
LammpsBox lammps_box(const Cell& cell);

/// 4/3 pi as LAMMPS 29 Sep 2021 computes it, 4.0 * MY_PI / 3.0 (= 4.1887902047863905; the
/// correctly rounded constant MY_4PI3 of later LAMMPS versions is one ulp larger). That
/// LAMMPS sets the mass of a sphere atom to (kLammps4Pi3 * r * r * r) * density, in this
/// order of operations (found by comparing its masses bit for bit, see lammps_mass).
inline constexpr double kLammps4Pi3 = 4.0 * kPi / 3.0;

/// The mass LAMMPS 29 Sep 2021 gives an atom_style sphere atom read from a data file, bit
/// for bit, in m_p: diameter in d, density the data file's (per sphere volume).
double lammps_mass(double diameter, double density);

/// A LAMMPS data file for `atom_style sphere` (Atoms: `id type diameter density x y z`,
/// Velocities: `id vx vy vz wx wy wz`), every double with 17 significant digits.
/// Throws InputError for a bad type mapping.
std::string format_lammps_data(const Configuration& config, const LammpsTypes& types = {});

/// Reads a data file written by format_lammps_data or by LAMMPS `write_data` for
/// `atom_style sphere`: the header (counts, box; triclinic is refused), the sections Atoms
/// (7 columns, or 10 with image flags, which are applied: x += ix L) and Velocities
/// (optional without the granflow header, zero velocities then, as in LAMMPS); other
/// sections are skipped. A 2D file has z = 0, vz = wx = wy = 0 (others are refused). Without the
/// granflow header lines the cell is inferred:
///   - with wall disks: y_b = max centre y of the bottom wall, y_t = min centre y of the
///     top wall, W = 1.5; wall velocities = mean vx, and top_vy = mean vy, of each wall;
///   - without wall disks: a periodic box of height yhi - ylo (a data file does not say
///     which boundaries are periodic);
///   - rho = (sum of masses) / (sum of pi r^2), in m_p / d^2; diameters uniform between the
///     smallest and largest diameter found (mono if all equal); time 0.
/// x is shifted by -xlo (and y by -ylo for a periodic box). Throws InputError naming
/// `source:line` and the problem for every malformed line, an unknown atom type (naming
/// the mapping) or a missing section; calls Configuration::validate(source).
Configuration parse_lammps_data(const std::string& text, const std::string& source,
                                const LammpsTypes& types = {});

/// Atomic save (write_file_atomic) and load of a LAMMPS data file.
void save_lammps_data(const Configuration& config, const std::string& path,
                      const LammpsTypes& types = {});
Configuration load_lammps_data(const std::string& path, const LammpsTypes& types = {});

}  // namespace granflow
