// LAMMPS data files and visualisation snapshots: round trips, hand-written LAMMPS files
// checked against values worked out by hand, malformed files, and the snapshot layouts.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "granflow/geometry/error.hpp"
#include "granflow/geometry/lammps_io.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/snapshot_io.hpp"
#include "granflow/geometry/units.hpp"

using namespace granflow;
using Catch::Matchers::Contains;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

/// 1-based number of the first line of `text` that starts with `start`, 0 if none.
int line_starting(const std::string& text, const std::string& start) {
  const auto lines = lines_of(text);
  for (std::size_t k = 0; k < lines.size(); ++k)
    if (lines[k].rfind(start, 0) == 0) return static_cast<int>(k) + 1;
  return 0;
}

/// The words of the first line of `text` that contains `part`, empty if none.
std::vector<std::string> words_of_line_with(const std::string& text, const std::string& part) {
  for (const auto& l : lines_of(text))
    if (l.find(part) != std::string::npos) return words(l);
  return {};
}

/// A small wall cell with distinct, full-precision velocities, spins and wall motion.
Configuration moving_wall_cell() {
  WallCellSpec spec;
  spec.flowing = 60;
  spec.length = 12.0;
  spec.packing_fraction = 0.4;
  spec.seed = 7;
  Configuration c = make_wall_cell(spec);
  Particles& p = c.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = std::sin(1.0 + static_cast<double>(i));
    p.vy[i] = std::cos(2.0 + 0.5 * static_cast<double>(i)) / 3.0;
    p.omega[i] = -std::sin(0.3 * static_cast<double>(i)) * 7.0;
  }
  c.walls.top_vx = 0.1 / 3.0;
  c.walls.bottom_vx = -0.1 / 3.0;
  c.walls.top_vy = 1e-7 / 7.0;
  c.time = 12.0 / 7.0;
  c.step = 123456789012ULL;
  c.set_property("material", "kn=1e5:e=0.7");
  return c;
}

std::size_t index_of_id(const Particles& p, std::uint32_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  FAIL("id " << id << " missing");
  return 0;
}

/// Mass of a LAMMPS sphere atom, written out independently of the library.
double sphere_mass(double diameter, double density) {
  return density * 4.0 / 3.0 * kPi * std::pow(diameter / 2.0, 3);
}

/// A file in the layout of LAMMPS write_data for atom_style sphere: no granflow lines,
/// no Masses, image flags, atoms out of id order, a box not starting at 0.
const char* const kWriteData =
    R"(LAMMPS data file via write_data, version 29 Sep 2021, timestep = 1000

5 atoms
3 atom types

-1 9 xlo xhi
-3 7 ylo yhi
-0.5 0.5 zlo zhi

Atoms # sphere

3 1 1 1.5 2.5 1 0 1 0 0
1 2 0.5 1.5 0 -2 0 0 0 0
2 3 0.75 3 8.5 6 0 -1 0 0
5 1 1.25 1.5 4 2 0 0 0 0
4 2 1.5 1.5 3 -1.5 0 0 0 0

Velocities

1 -0.5 0 0 0 0 0
2 0.5 0.25 0 0 0 0
3 0.125 -0.25 0 0 0 2
4 -0.5 0 0 0 0 0
5 0 1 0 0 0 -3
)";

}  // namespace

TEST_CASE("lammps_mass gives the masses LAMMPS 29 Sep 2021 computed, bit for bit", "[lammps]") {
  // Diameter and density of Atoms lines and the mass LAMMPS 29 Sep 2021 reported for them
  // (compute property/atom mass, dumped with %.17g). The correctly rounded 4/3 pi of later
  // LAMMPS versions gives the first three one ulp off.
  struct Observed {
    double diameter, density, mass;
  };
  const Observed observed[] = {
      {1.4989916354227029, 1.1760886587228079, 2.0741316212928274},
      {1.4961306378024353, 1.1783376514035353, 2.066221740342574},
      {1.4959577188119253, 1.1784738564276467, 2.0657441505904424},
      {1.0, 1.9098593171027443, 1.0},
      {0.5, 1.9098593171027443, 0.125},
  };
  for (const Observed& o : observed) CHECK(lammps_mass(o.diameter, o.density) == o.mass);
}

TEST_CASE("granflow -> LAMMPS data -> granflow keeps every disk bit for bit", "[lammps]") {
  const Configuration c = moving_wall_cell();
  const std::string text = format_lammps_data(c, LammpsTypes{});
  const Configuration back = parse_lammps_data(text, "roundtrip.data", LammpsTypes{});
  const Particles& p = c.particles;
  const Particles& q = back.particles;
  REQUIRE(q.size() == p.size());
  REQUIRE(p.count(Body::kBottomWall) > 0);
  REQUIRE(p.count(Body::kTopWall) > 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t j = index_of_id(q, p.id[i]);
    CHECK(q.body[j] == p.body[i]);
    CHECK(q.x[j] == p.x[i]);
    CHECK(q.y[j] == p.y[i]);
    CHECK(q.vx[j] == p.vx[i]);
    CHECK(q.vy[j] == p.vy[i]);
    CHECK(q.omega[j] == p.omega[i]);
    CHECK(q.radius[j] == p.radius[i]);
    CHECK(q.mass[j] == p.mass[i]);
    CHECK(q.inertia[j] == 0.5 * p.mass[i] * p.radius[i] * p.radius[i]);
    CHECK(q.angle[j] == 0.0);
  }
  CHECK(back.cell.length == c.cell.length);
  CHECK(back.cell.periodic_y == c.cell.periodic_y);
  CHECK(back.cell.wall_bottom == c.cell.wall_bottom);
  CHECK(back.cell.wall_top == c.cell.wall_top);
  CHECK(back.cell.wall_thickness == c.cell.wall_thickness);
  CHECK(back.diameters.to_string() == c.diameters.to_string());
  CHECK(back.density == c.density);
  CHECK(back.time == c.time);
  CHECK(back.step == c.step);
  CHECK(back.walls.top_vx == c.walls.top_vx);
  CHECK(back.walls.bottom_vx == c.walls.bottom_vx);
  CHECK(back.walls.top_vy == c.walls.top_vy);
  CHECK(back.property("material") == "kn=1e5:e=0.7");
}

TEST_CASE("the exported data file has the LAMMPS sphere layout", "[lammps]") {
  const Configuration c = moving_wall_cell();
  const LammpsTypes types{4, 1, 7};
  const std::string text = format_lammps_data(c, types);
  const auto lines = lines_of(text);
  CHECK(lines[0].rfind("LAMMPS data file written by granflow", 0) == 0);
  for (const auto& l : lines) CHECK(l.size() < 256);  // old LAMMPS line buffers
  CHECK(line_starting(text, std::to_string(c.particles.size()) + " atoms") > 0);
  CHECK(line_starting(text, "7 atom types") > 0);
  CHECK(line_starting(text, "0 12 xlo xhi") > 0);
  const auto y = words_of_line_with(text, "ylo yhi");
  REQUIRE(y.size() == 4);
  CHECK(std::stod(y[0]) == c.cell.wall_bottom - 1.5);
  CHECK(std::stod(y[1]) == c.cell.wall_top + 1.5);
  CHECK(line_starting(text, "-0.5 0.5 zlo zhi") > 0);
  const int atoms = line_starting(text, "Atoms # sphere");
  const int velocities = line_starting(text, "Velocities");
  REQUIRE(atoms > 0);
  REQUIRE(velocities > atoms);
  const Particles& p = c.particles;
  std::size_t with_comment = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Atoms: id type diameter density x y z; the disk at index i is on line atoms + 2 + i.
    auto f = words(lines[static_cast<std::size_t>(atoms) + 1 + i]);
    if (f.size() == 9) {
      ++with_comment;
      CHECK(f[7] == "#");
      CHECK(f[8].rfind("mass=", 0) == 0);
      CHECK(std::stod(f[8].substr(5)) == p.mass[i]);
      f.resize(7);
    }
    REQUIRE(f.size() == 7);
    CHECK(std::stoul(f[0]) == p.id[i] + 1);
    const int type = p.body[i] == Body::kFlowing ? 4 : p.body[i] == Body::kBottomWall ? 1 : 7;
    CHECK(std::stoi(f[1]) == type);
    CHECK(std::stod(f[2]) == 2.0 * p.radius[i]);
    CHECK(sphere_mass(std::stod(f[2]), std::stod(f[3])) == Approx(p.mass[i]).epsilon(1e-14));
    CHECK(std::stod(f[4]) == p.x[i]);
    CHECK(std::stod(f[5]) == p.y[i]);
    CHECK(f[6] == "0");
    // Velocities: id vx vy vz wx wy wz, omega in wz.
    const auto v = words(lines[static_cast<std::size_t>(velocities) + 1 + i]);
    REQUIRE(v.size() == 7);
    CHECK(std::stoul(v[0]) == p.id[i] + 1);
    CHECK(std::stod(v[1]) == p.vx[i]);
    CHECK(std::stod(v[2]) == p.vy[i]);
    CHECK(std::stod(v[6]) == p.omega[i]);
  }
  // Some masses need the exact-mass comment, most do not (LAMMPS's product reaches them).
  CHECK(with_comment > 0);
  CHECK(with_comment < p.size() / 2);
  // Read back with the same mapping; the default mapping does not know type 7.
  CHECK(parse_lammps_data(text, "mapped", types).particles.count(Body::kTopWall) ==
        p.count(Body::kTopWall));
  CHECK_THROWS_AS(parse_lammps_data(text, "mapped", LammpsTypes{}), InputError);
}

TEST_CASE("without the mass comments the masses come back to within rounding", "[lammps]") {
  const Configuration c = moving_wall_cell();
  std::string text;
  for (auto l : lines_of(format_lammps_data(c, {}))) {
    const auto hash = l.find("# mass=");
    if (hash != std::string::npos) l.resize(hash);
    text += l + "\n";
  }
  const Configuration back = parse_lammps_data(text, "stripped", {});
  std::size_t exact = 0;
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const std::size_t j = index_of_id(back.particles, c.particles.id[i]);
    CHECK(back.particles.mass[j] == Approx(c.particles.mass[i]).epsilon(4e-16));
    exact += back.particles.mass[j] == c.particles.mass[i];
  }
  CHECK(exact < c.particles.size());  // why the comments exist
}

TEST_CASE("a LAMMPS write_data file is read with the cell inferred", "[lammps]") {
  const Configuration c = parse_lammps_data(kWriteData, "write_data.data", {});
  const Particles& p = c.particles;
  REQUIRE(p.size() == 5);
  CHECK(c.cell.length == 10.0);
  CHECK_FALSE(c.cell.periodic_y);
  CHECK(c.cell.wall_bottom == -1.5);  // highest bottom-wall centre (type 2)
  CHECK(c.cell.wall_top == 6.0);      // lowest top-wall centre (type 3)
  CHECK(c.cell.wall_thickness == 1.5);
  CHECK(c.diameters.kind == DiameterDistribution::Kind::kUniform);
  CHECK(c.diameters.lo == 0.5);
  CHECK(c.diameters.hi == 1.5);
  CHECK(c.time == 0.0);
  // LAMMPS id 3: x = 2.5 - xlo + ix L = 2.5 + 1 + 10; id 2: 8.5 + 1 - 10.
  struct Expect {
    std::uint32_t id;
    Body body;
    double diameter, density, x, y, vx, vy, omega;
  };
  const Expect expect[] = {
      {0, Body::kBottomWall, 0.5, 1.5, 1.0, -2.0, -0.5, 0.0, 0.0},
      {1, Body::kTopWall, 0.75, 3.0, -0.5, 6.0, 0.5, 0.25, 0.0},
      {2, Body::kFlowing, 1.0, 1.5, 13.5, 1.0, 0.125, -0.25, 2.0},
      {3, Body::kBottomWall, 1.5, 1.5, 4.0, -1.5, -0.5, 0.0, 0.0},
      {4, Body::kFlowing, 1.25, 1.5, 5.0, 2.0, 0.0, 1.0, -3.0},
  };
  double mass = 0.0, area = 0.0;
  for (const Expect& e : expect) {
    const std::size_t i = index_of_id(p, e.id);
    CHECK(p.body[i] == e.body);
    CHECK(p.radius[i] == e.diameter / 2.0);
    CHECK(p.mass[i] == Approx(sphere_mass(e.diameter, e.density)).epsilon(1e-15));
    CHECK(p.x[i] == e.x);
    CHECK(p.y[i] == e.y);
    CHECK(p.vx[i] == e.vx);
    CHECK(p.vy[i] == e.vy);
    CHECK(p.omega[i] == e.omega);
    mass += sphere_mass(e.diameter, e.density);
    area += kPi * e.diameter * e.diameter / 4.0;
  }
  CHECK(c.density == Approx(mass / area).epsilon(1e-14));
  CHECK(c.walls.bottom_vx == -0.5);
  CHECK(c.walls.top_vx == 0.5);
  CHECK(c.walls.top_vy == 0.25);
}

TEST_CASE("other sections are skipped and a wall-less file is a periodic box", "[lammps]") {
  const std::string gas = R"(LAMMPS data file

2 atoms
1 atom types
0 4 xlo xhi
2 6 ylo yhi

Masses

1 1.0

Pair Coeffs # granular

1 hooke 1000 0.5 tangential linear_history 0 1 0.5

Atoms # sphere

1 1 1 1.5 1 3 0
2 1 1 1.5 3 5.5 0
)";
  const Configuration c = parse_lammps_data(gas, "gas.data", {});
  REQUIRE(c.particles.size() == 2);
  CHECK(c.cell.periodic_y);
  CHECK(c.cell.box_height == 4.0);
  CHECK(c.diameters.kind == DiameterDistribution::Kind::kMono);
  CHECK(c.particles.y[index_of_id(c.particles, 0)] == 1.0);  // shifted by -ylo
  CHECK(c.particles.y[index_of_id(c.particles, 1)] == 3.5);
  CHECK(c.particles.vx[0] == 0.0);  // no Velocities section: at rest, as in LAMMPS
}

TEST_CASE("a periodic box round-trips through a LAMMPS data file", "[lammps]") {
  BoxSpec spec;
  spec.count = 40;
  spec.packing_fraction = 0.3;
  Configuration c = make_periodic_box(spec);
  for (std::size_t i = 0; i < c.particles.size(); ++i)
    c.particles.vx[i] = 0.1 * static_cast<double>(i) - 1.0 / 3.0;
  const std::string text = format_lammps_data(c, {});
  const auto y = words_of_line_with(text, "ylo yhi");
  REQUIRE(y.size() == 4);
  CHECK(std::stod(y[0]) == 0.0);
  CHECK(std::stod(y[1]) == c.cell.box_height);
  const Configuration back = parse_lammps_data(text, "box", {});
  CHECK(back.cell.periodic_y);
  CHECK(back.cell.box_height == c.cell.box_height);
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    CHECK(back.particles.y[i] == c.particles.y[i]);
    CHECK(back.particles.vx[i] == c.particles.vx[i]);
    CHECK(back.particles.mass[i] == c.particles.mass[i]);
  }
}

TEST_CASE("malformed LAMMPS data files are refused with the line", "[lammps]") {
  const std::string good = kWriteData;
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  auto line = [&](const std::string& start) {
    return "bad.data:" + std::to_string(line_starting(good, start)) + ":";
  };
  SECTION("missing Atoms section") {
    const std::string t = good.substr(0, good.find("Atoms # sphere"));
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains("bad.data:") && Contains("without an Atoms section"));
  }
  SECTION("wrong column count") {
    const std::string t = replace("5 1 1.25 1.5 4 2 0 0 0 0", "5 1 1.25 1.5 4 2 0 0 0");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("5 1 1.25")) && Contains("9 columns, expected 10"));
  }
  SECTION("wrong column count in Velocities") {
    const std::string t = replace("3 0.125 -0.25 0 0 0 2", "3 0.125 -0.25 0 0 2");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("3 0.125")) && Contains("6 columns, expected 7"));
  }
  SECTION("unknown atom type") {
    const std::string t = replace("2 3 0.75", "2 5 0.75");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("2 3 0.75")) && Contains("atom type 5") &&
                          Contains("flowing=1 bottom_wall=2 top_wall=3"));
  }
  SECTION("truncated in the Atoms section") {
    const std::string t = good.substr(0, good.find("5 1 1.25"));
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("2 3 0.75")) && Contains("truncated") && Contains("3 of 5"));
  }
  SECTION("truncated in the Velocities section") {
    const std::string t = good.substr(0, good.find("4 -0.5 0 0"));
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("3 0.125")) && Contains("Velocities") && Contains("truncated"));
  }
  SECTION("not a number") {
    const std::string t = replace("1 2 0.5 1.5 0 -2", "1 2 0.5 1.5x 0 -2");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("1 2 0.5")) && Contains("density '1.5x'"));
  }
  SECTION("fewer atoms in the header than in the section") {
    const std::string t = replace("5 atoms", "4 atoms");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("4 2 1.5")) && Contains("expected a section keyword"));
  }
  SECTION("duplicate id") {
    const std::string t = replace("5 1 1.25", "3 1 1.25");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("5 1 1.25")) && Contains("appears twice"));
  }
  SECTION("another atom style") {
    const std::string t = replace("Atoms # sphere", "Atoms # atomic");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("Atoms")) && Contains("atom_style 'atomic'"));
  }
  SECTION("triclinic box") {
    const std::string t = replace("-0.5 0.5 zlo zhi", "-0.5 0.5 zlo zhi\n0 0 0 xy xz yz");
    const int xy = line_starting(good, "-0.5 0.5 zlo") + 1;
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains("bad.data:" + std::to_string(xy) + ":") && Contains("triclinic"));
  }
  SECTION("a box line with three values") {
    const std::string t = replace("-1 9 xlo xhi", "-1 9 3 xlo xhi");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}),
                      Contains(line("-1 9 xlo")) && Contains("needs 2 values, has 3"));
  }
  SECTION("not a 2D file") {
    const std::string z = replace("5 1 1.25 1.5 4 2 0 0 0 0", "5 1 1.25 1.5 4 2 0.5 0 0 0");
    CHECK_THROWS_WITH(parse_lammps_data(z, "bad.data", {}),
                      Contains(line("5 1 1.25")) && Contains("z = 0.5"));
    const std::string wx = replace("3 0.125 -0.25 0 0 0 2", "3 0.125 -0.25 0 1 0 2");
    CHECK_THROWS_WITH(parse_lammps_data(wx, "bad.data", {}),
                      Contains(line("3 0.125")) && Contains("wx and wy must be 0"));
  }
  SECTION("no atom count") {
    const std::string t = replace("5 atoms\n", "");
    CHECK_THROWS_WITH(parse_lammps_data(t, "bad.data", {}), Contains("'N atoms'"));
  }
}

TEST_CASE("a truncated granflow export is refused", "[lammps]") {
  const std::string text = format_lammps_data(moving_wall_cell(), {});
  const std::string cut = text.substr(0, text.find("\nVelocities"));
  CHECK_THROWS_WITH(parse_lammps_data(cut, "cut.data", {}),
                    Contains("cut.data:") && Contains("without a Velocities section"));
  const std::string half = text.substr(0, text.size() / 2);
  CHECK_THROWS_AS(parse_lammps_data(half, "half.data", {}), InputError);
  const std::string bad_meta =
      text.substr(0, text.find(" rho=")) + " rhoo=1" + text.substr(text.find(" rho=") + 5);
  CHECK_THROWS_WITH(parse_lammps_data(bad_meta, "meta.data", {}),
                    Contains("meta.data:3:") && Contains("rhoo"));
}

TEST_CASE("LAMMPS data files save and load atomically", "[lammps]") {
  const Configuration c = moving_wall_cell();
  const std::string path = "test_lammps_io_roundtrip.data";
  save_lammps_data(c, path, {});
  const Configuration back = load_lammps_data(path, {});
  std::remove(path.c_str());
  REQUIRE(back.particles.size() == c.particles.size());
  CHECK(back.particles.mass == c.particles.mass);
  CHECK_THROWS_WITH(load_lammps_data("no/such/file.data", {}), Contains("no/such/file.data"));
}

TEST_CASE("a LAMMPS dump frame has one line per disk", "[snapshot]") {
  const Configuration c = moving_wall_cell();
  const std::size_t n = c.particles.size();
  const auto lines = lines_of(format_lammps_dump(c, {}, 42));
  REQUIRE(lines.size() == 9 + n);
  CHECK(lines[0] == "ITEM: TIMESTEP");
  CHECK(lines[1] == "42");
  CHECK(lines[2] == "ITEM: NUMBER OF ATOMS");
  CHECK(lines[3] == std::to_string(n));
  CHECK(lines[4] == "ITEM: BOX BOUNDS pp ff pp");
  CHECK(lines[5] == "0 12");
  CHECK(lines[8] == "ITEM: ATOMS id type x y z radius vx vy omegaz");
  for (std::size_t i = 0; i < n; ++i) {
    const auto f = words(lines[9 + i]);
    REQUIRE(f.size() == 9);
    CHECK(std::stoul(f[0]) == c.particles.id[i] + 1);
    CHECK(std::stod(f[2]) == c.particles.x[i]);
    CHECK(std::stod(f[5]) == c.particles.radius[i]);
    CHECK(std::stod(f[8]) == c.particles.omega[i]);
  }
  BoxSpec spec;
  spec.count = 10;
  CHECK(lines_of(format_lammps_dump(make_periodic_box(spec), {}, 0))[4] ==
        "ITEM: BOX BOUNDS pp pp pp");
}

TEST_CASE("a VTK snapshot has one point and one value per disk in every block", "[snapshot]") {
  const Configuration c = moving_wall_cell();
  const std::size_t n = c.particles.size();
  const auto lines = lines_of(format_vtk(c));
  CHECK(lines[0] == "# vtk DataFile Version 3.0");
  CHECK(lines[2] == "ASCII");
  CHECK(lines[3] == "DATASET POLYDATA");
  // Walk the blocks: each header is followed by exactly n lines of `width` numbers.
  std::size_t k = 4;
  auto block = [&](const std::string& header, std::size_t width) {
    REQUIRE(k < lines.size());
    CHECK(lines[k] == header);
    ++k;
    if (header.rfind("SCALARS", 0) == 0) CHECK(lines[k++] == "LOOKUP_TABLE default");
    for (std::size_t i = 0; i < n; ++i, ++k) {
      REQUIRE(k < lines.size());
      CHECK(words(lines[k]).size() == width);
    }
  };
  const std::string ns = std::to_string(n);
  block("POINTS " + ns + " double", 3);
  block("VERTICES " + ns + " " + std::to_string(2 * n), 2);
  REQUIRE(lines[k++] == "POINT_DATA " + ns);
  const std::size_t radius_at = k + 2;
  block("SCALARS radius double 1", 1);
  REQUIRE(lines[k++] == "FIELD granflow 3");
  const std::size_t body_at = k + 1;
  block("body 1 " + ns + " int", 1);
  const std::size_t id_at = k + 1;
  block("id 1 " + ns + " unsigned_int", 1);
  const std::size_t omega_at = k + 1;
  block("omega 1 " + ns + " double", 1);
  block("VECTORS velocity double", 3);
  CHECK(k == lines.size());
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(std::stod(lines[radius_at + i]) == c.particles.radius[i]);
    CHECK(std::stod(lines[omega_at + i]) == c.particles.omega[i]);
    CHECK(std::stoi(lines[body_at + i]) == static_cast<int>(c.particles.body[i]));
    CHECK(std::stoul(lines[id_at + i]) == c.particles.id[i]);
  }
}
