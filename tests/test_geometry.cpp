// Geometry layer: exact strip areas, diameter laws, packings, neighbour grid vs O(N^2).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <tuple>

#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/diameters.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/neighbour_grid.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/strip.hpp"

using namespace granflow;

TEST_CASE("disk-strip areas match a direct quadrature and add up to the disk", "[geometry]") {
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const double r = 0.2 + uniform01(rng), yc = 4.0 * uniform01(rng) - 2.0;
    const double y0 = 4.0 * uniform01(rng) - 2.0, y1 = y0 + 2.0 * uniform01(rng);
    // Midpoint rule on the chord length 2 sqrt(r^2 - (y - yc)^2): the slow reference.
    double quad = 0.0;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
      const double y = y0 + (y1 - y0) * (k + 0.5) / n, u = y - yc;
      if (std::abs(u) < r) quad += 2.0 * std::sqrt(r * r - u * u) * (y1 - y0) / n;
    }
    CHECK(disk_strip_area(yc, r, y0, y1) == Approx(quad).margin(1e-6));
  }
  double total = 0.0;
  for (int k = -10; k < 10; ++k) total += disk_strip_area(0.123, 0.7, 0.1 * k, 0.1 * (k + 1));
  CHECK(total == Approx(kPi * 0.49).epsilon(1e-13));
  CHECK(segment_strip_fraction(0.0, 1.0, 0.25, 0.5) == Approx(0.25));
  CHECK(segment_strip_fraction(1.0, 0.0, 0.75, 2.0) == Approx(0.25));
  CHECK(segment_strip_fraction(0.3, 0.3, 0.0, 0.5) == 1.0);
}

TEST_CASE("diameter distributions: moments, density, parsing", "[geometry]") {
  const auto paper = DiameterDistribution::parse("uniform:0.5:1.5", "test");
  CHECK(paper.mean() == Approx(1.0));
  CHECK(paper.mean_square() == Approx(13.0 / 12.0));
  CHECK(paper.density() == Approx(1.0 / (kPi / 4.0 * 13.0 / 12.0)));
  const auto bin = DiameterDistribution::parse("binary:1:1.4:0.5", "test");
  CHECK(bin.mean_square() == Approx(0.5 * 1.0 + 0.5 * 1.96));
  CHECK(DiameterDistribution::parse(bin.to_string(), "again").hi == 1.4);
  CHECK_THROWS_AS(DiameterDistribution::parse("uniform:1.5:0.5", "--diameters"), InputError);
  CHECK_THROWS_WITH(DiameterDistribution::parse("gauss:1", "--diameters"),
                    Catch::Contains("--diameters") && Catch::Contains("allowed"));
  // No grains a time step or a cell grid cannot serve (1e-200 d hung the wall deposition).
  for (const char* bad : {"uniform:1e-200:1.5", "mono:1e300", "binary:0.01:1.5:0.5"})
    CHECK_THROWS_WITH(DiameterDistribution::parse(bad, "--diameters"),
                      Catch::Contains("out of range") && Catch::Contains("100 times"));
  // Drawn diameters: mean of D^2 from many draws against the closed form.
  Rng rng(3);
  double s = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double d = paper.draw(rng);
    REQUIRE(d >= 0.5);
    REQUIRE(d <= 1.5);
    s += d * d;
  }
  CHECK(s / 200000 == Approx(13.0 / 12.0).epsilon(3e-3));
}

TEST_CASE("wall cells: no overlaps, walls in their layers, reproducible", "[geometry][packing]") {
  WallCellSpec spec;
  spec.flowing = 300;
  spec.length = 20.0;
  spec.packing_fraction = 0.45;
  spec.seed = 11;
  const Configuration c = make_wall_cell(spec);
  CHECK(c.particles.count(Body::kFlowing) == 300);
  CHECK(c.particles.count(Body::kBottomWall) > 15);
  CHECK(c.particles.count(Body::kTopWall) > 15);
  CHECK(min_surface_gap(c) >= -1e-12);  // the walls' face rows touch by construction
  const Cell& cell = c.cell;
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const double y = c.particles.y[i];
    switch (c.particles.body[i]) {
      case Body::kFlowing:
        CHECK((y > cell.wall_bottom && y < cell.wall_top));
        break;
      case Body::kBottomWall:
        CHECK((y >= cell.wall_bottom - cell.wall_thickness && y <= cell.wall_bottom));
        break;
      case Body::kTopWall:
        CHECK((y >= cell.wall_top && y <= cell.wall_top + cell.wall_thickness));
        break;
    }
  }
  // The flowing disks fill the requested fraction of L x H exactly.
  CHECK(c.particles.area(Body::kFlowing) / cell.flow_area() == Approx(0.45).epsilon(0.05));
  CHECK(format_configuration(make_wall_cell(spec)) == format_configuration(c));
  spec.seed = 12;
  CHECK(format_configuration(make_wall_cell(spec)) != format_configuration(c));
  spec.packing_fraction = 0.75;  // beyond random placement
  CHECK_THROWS_WITH(make_wall_cell(spec), Catch::Contains("lower the packing fraction"));
}

TEST_CASE("periodic boxes at the requested packing fraction", "[geometry][packing]") {
  for (double phi : {0.3, 0.5, 0.65}) {
    BoxSpec spec;
    spec.count = 400;
    spec.packing_fraction = phi;
    spec.diameters = DiameterDistribution::parse("mono", "test");
    const Configuration c = make_periodic_box(spec);
    CHECK(global_packing_fraction(c) == Approx(phi).epsilon(1e-12));
    CHECK(min_surface_gap(c) >= 0.0);
    CHECK(c.cell.box_height / c.cell.length == Approx(1.0).margin(0.1));  // near square
  }
}

namespace {

std::set<std::tuple<std::uint32_t, std::uint32_t, double, double>> pair_set(
    const std::vector<PairCandidate>& pairs) {
  std::set<std::tuple<std::uint32_t, std::uint32_t, double, double>> s;
  for (const auto& p : pairs) {
    if (p.i < p.j)
      s.insert({p.i, p.j, p.shift_x, p.shift_y});
    else
      s.insert({p.j, p.i, -p.shift_x, -p.shift_y});
  }
  return s;
}

/// Compares the grid's pairs with the reference's; returns whether the grid fell back to all
/// pairs (uses_reference).
bool compare_grid_with_reference(const Configuration& c, double skin) {
  const Particles& p = c.particles;
  PairQuery q{&c.cell, p.x.data(), p.y.data(), p.radius.data(), p.body.data(), p.size(), skin};
  std::vector<PairCandidate> fast, slow;
  NeighbourGrid grid;
  grid.build(q);
  grid.find_pairs(q, fast);
  find_pairs_reference(q, slow);
  CHECK(fast.size() == slow.size());
  CHECK(pair_set(fast) == pair_set(slow));
  CHECK(pair_set(fast).size() == fast.size());  // no pair twice
  return grid.uses_reference();
}

}  // namespace

TEST_CASE("the neighbour grid finds exactly the reference's pairs", "[geometry][neighbours]") {
  WallCellSpec spec;
  spec.flowing = 400;
  spec.length = 25.0;
  spec.packing_fraction = 0.45;
  for (double skin : {0.0, 0.1, 0.3, 1.0}) {
    INFO("skin " << skin);
    CHECK_FALSE(compare_grid_with_reference(make_wall_cell(spec), skin));
  }
  BoxSpec box;
  box.count = 500;
  box.packing_fraction = 0.6;
  box.diameters = DiameterDistribution::parse("mono", "test");
  CHECK_FALSE(compare_grid_with_reference(make_periodic_box(box), 0.3));
  // A box too small for three grid cells falls back to all pairs: 4 disks at 0.3 make a
  // box of side 3.24 d, two cells of 1.3 d. (12 disks, as this test had, make 5.6 d: four
  // cells, so the fallback was never exercised.)
  box.count = 4;
  box.packing_fraction = 0.3;
  CHECK(compare_grid_with_reference(make_periodic_box(box), 0.3));
  spec.flowing = 30;
  spec.length = 4.6;  // three grid cells exactly: still the grid
  CHECK_FALSE(compare_grid_with_reference(make_wall_cell(spec), 0.0));
  // With a skin of 0.3 d a cell is 1.8 d wide: two across 4.6 d, so all pairs.
  CHECK(compare_grid_with_reference(make_wall_cell(spec), 0.3));
}

TEST_CASE("walls cut from a packing: N flowing in the middle, every centre within W of a face",
          "[geometry][walls]") {
  // A synthetic packing with known centres: 40 rows of 10 disks, row j at y = 0.25 + 0.5 j
  // (+ 0.001 i along the row, so the height order is row by row), id = 10 j + i. The
  // expected cut follows by hand: N = 200 leaves k = 100 below, the faces lie halfway
  // between rows 9 and 10 (5.0045) and rows 29 and 30 (15.0045); W = 1.5 takes rows 7-9 and
  // 30-32 (row 6 at 3.25 + 0.001 i and row 33 at 16.75 lie outside).
  Configuration c;
  c.cell.length = 10.0;
  c.cell.wall_bottom = 0.0;
  c.cell.wall_top = 20.0;
  c.cell.wall_thickness = 1.5;
  c.diameters = DiameterDistribution::parse("mono:0.4", "test");
  c.density = c.diameters.density();
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 10; ++i) {
      c.particles.add(static_cast<std::uint32_t>(10 * j + i), Body::kFlowing, 0.5 + i,
                      0.25 + 0.5 * j + 0.001 * i, 0.2, c.density);
      c.particles.vx.back() = 0.01 * j;
    }
  c.particles.add(400, Body::kBottomWall, 0.5, -0.5, 0.2, c.density);  // an old wall disk
  c.history = {{150, 151, 0.01},   // flowing-flowing: same order, same sign
               {95, 105, 0.02},    // becomes (flowing 5, bottom wall 225): order and sign flip
               {90, 91, 0.03},     // wall-wall: no force, dropped
               {0, 1, 0.04},       // both dropped
               {105, 400, 0.05}};  // with an old wall disk: dropped
  const Configuration cut = cut_walls(c, 200, 1.5);
  const Particles& p = cut.particles;
  CHECK(p.count(Body::kFlowing) == 200);
  // Each wall: its slab of 30 (three rows of 10 within W of the face), then its closed row of
  // ceil(L / <D>) = ceil(10 / 0.4) = 25 on the outer face.
  CHECK(p.count(Body::kBottomWall) == 30 + 25);
  CHECK(p.count(Body::kTopWall) == 30 + 25);
  for (const Body wall : {Body::kBottomWall, Body::kTopWall}) {
    const double outer = wall == Body::kBottomWall ? 0.0 : cut.cell.wall_top + 1.5;
    std::vector<double> xs;
    for (std::size_t n = 0; n < p.size(); ++n)
      if (p.body[n] == wall && p.y[n] == outer) {
        CHECK(p.radius[n] == 0.2);
        xs.push_back(p.x[n]);
      }
    REQUIRE(xs.size() == 25);
    // Closed: every neighbour (the last and the first across x = L too) within one diameter,
    // so the centre of no disk can pass between them.
    std::sort(xs.begin(), xs.end());
    xs.push_back(xs.front() + 10.0);
    for (std::size_t k = 0; k + 1 < xs.size(); ++k) CHECK(xs[k + 1] - xs[k] <= 0.4 + 1e-12);
  }
  CHECK(cut.cell.wall_bottom == 1.5);
  CHECK(cut.cell.wall_top - cut.cell.wall_bottom == Approx(10.0).epsilon(1e-12));
  const double shift = 5.0045 - 1.5;
  for (std::size_t n = 0; n < p.size(); ++n) {
    const std::uint32_t id = p.id[n];
    CHECK(id == n);  // flowing 0..199 in the old order, then bottom, then top
    if (p.body[n] == Body::kFlowing) {
      const int j = 10 + static_cast<int>(id) / 10, i = static_cast<int>(id) % 10;
      CHECK(p.y[n] == Approx(0.25 + 0.5 * j + 0.001 * i - shift).epsilon(1e-12));
      CHECK(p.vx[n] == Approx(0.01 * j));
    } else {
      CHECK(p.vx[n] == 0.0);
      const double face = p.body[n] == Body::kBottomWall ? cut.cell.wall_bottom : cut.cell.wall_top;
      CHECK(std::abs(p.y[n] - face) <= 1.5 + 1e-12);
    }
  }
  REQUIRE(cut.history.size() == 2);
  CHECK(cut.history[0].lo == 5);
  CHECK(cut.history[0].hi == 225);  // old 95: row 9, the third bottom row, after rows 7 and 8
  CHECK(cut.history[0].xi == -0.02);
  CHECK(cut.history[1].lo == 50);
  CHECK(cut.history[1].hi == 51);
  CHECK(cut.history[1].xi == 0.01);
  cut.validate("cut");
  // Too few disks beside N for a layer of W on both sides inside the flowing region.
  CHECK_THROWS_WITH(cut_walls(c, 380, 1.5), Catch::Contains("too few to cut walls"));
  CHECK_THROWS_WITH(cut_walls(c, 399, 1.5), Catch::Contains("too few for N = 399"));
}
