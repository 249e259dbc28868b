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

void compare_grid_with_reference(const Configuration& c, double skin) {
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
}

}  // namespace

TEST_CASE("the neighbour grid finds exactly the reference's pairs", "[geometry][neighbours]") {
  WallCellSpec spec;
  spec.flowing = 400;
  spec.length = 25.0;
  spec.packing_fraction = 0.45;
  for (double skin : {0.0, 0.1, 0.3, 1.0}) {
    INFO("skin " << skin);
    compare_grid_with_reference(make_wall_cell(spec), skin);
  }
  BoxSpec box;
  box.count = 500;
  box.packing_fraction = 0.6;
  box.diameters = DiameterDistribution::parse("mono", "test");
  compare_grid_with_reference(make_periodic_box(box), 0.3);
  box.count = 12;  // a box too small for three grid cells: the grid falls back to all pairs
  box.packing_fraction = 0.3;
  compare_grid_with_reference(make_periodic_box(box), 0.3);
  spec.flowing = 30;
  spec.length = 4.6;  // three grid cells exactly
  compare_grid_with_reference(make_wall_cell(spec), 0.0);
}
