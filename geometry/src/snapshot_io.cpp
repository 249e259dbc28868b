#include "granflow/geometry/snapshot_io.hpp"

#include <cstdio>
#include <initializer_list>

#include "granflow/geometry/exact_text.hpp"

namespace granflow {
namespace {

/// Appends `values` separated by spaces, then a newline.
void row(std::string& out, std::initializer_list<double> values) {
  bool first = true;
  for (double v : values) {
    if (!first) out += ' ';
    append_exact(out, v);
    first = false;
  }
  out += '\n';
}

}  // namespace

std::string format_lammps_dump(const Configuration& c, const LammpsTypes& types,
                               std::uint64_t timestep) {
  check_lammps_types(types);
  const Particles& p = c.particles;
  const LammpsBox b = lammps_box(c.cell);
  std::string out = "ITEM: TIMESTEP\n" + std::to_string(timestep) + "\n";
  out += "ITEM: NUMBER OF ATOMS\n" + std::to_string(p.size()) + "\n";
  out += c.cell.periodic_y ? "ITEM: BOX BOUNDS pp pp pp\n" : "ITEM: BOX BOUNDS pp ff pp\n";
  row(out, {b.xlo, b.xhi});
  row(out, {b.ylo, b.yhi});
  row(out, {b.zlo, b.zhi});
  out += "ITEM: ATOMS id type x y z radius vx vy omegaz\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    out += std::to_string(std::uint64_t{p.id[i]} + 1) + ' ' +
           std::to_string(lammps_type(p.body[i], types)) + ' ';
    row(out, {p.x[i], p.y[i], 0.0, p.radius[i], p.vx[i], p.vy[i], p.omega[i]});
  }
  return out;
}

std::string format_vtk(const Configuration& c) {
  const Particles& p = c.particles;
  const std::string n = std::to_string(p.size());
  std::string out = "# vtk DataFile Version 3.0\ngranflow configuration, time ";
  append_exact(out, c.time);
  out += " (1/gamma_w), step " + std::to_string(c.step) + "\nASCII\nDATASET POLYDATA\n";
  out += "POINTS " + n + " double\n";
  for (std::size_t i = 0; i < p.size(); ++i) row(out, {p.x[i], p.y[i], 0.0});
  out += "VERTICES " + n + " " + std::to_string(2 * p.size()) + "\n";
  for (std::size_t i = 0; i < p.size(); ++i) out += "1 " + std::to_string(i) + "\n";
  out += "POINT_DATA " + n + "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < p.size(); ++i) row(out, {p.radius[i]});
  // The other scalars as a FIELD block: a VTK reader keeps only the first SCALARS block
  // unless told to read them all, but always reads every FIELD array.
  out += "FIELD granflow 3\nbody 1 " + n + " int\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out += std::to_string(static_cast<int>(p.body[i])) + "\n";
  out += "id 1 " + n + " unsigned_int\n";
  for (std::size_t i = 0; i < p.size(); ++i) out += std::to_string(p.id[i]) + "\n";
  out += "omega 1 " + n + " double\n";
  for (std::size_t i = 0; i < p.size(); ++i) row(out, {p.omega[i]});
  out += "VECTORS velocity double\n";
  for (std::size_t i = 0; i < p.size(); ++i) row(out, {p.vx[i], p.vy[i], 0.0});
  return out;
}

}  // namespace granflow
