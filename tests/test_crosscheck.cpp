// The stiff-limit crosscheck in miniature: the soft engine (elastic, frictionless) on the
// same start as eddm approaches the hard-disk Z as the stiffness grows.
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>

#include "granflow/crosscheck/cell_result.hpp"
#include "granflow/crosscheck/crosscheck.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/field_rule.hpp"

using namespace granflow;

TEST_CASE("soft disks approach the hard-disk pressure as k_n grows", "[eddm][crosscheck]") {
  crosscheck::CrosscheckSpec spec;
  spec.count = 200;
  spec.packing_fractions = {0.5};
  spec.stiffness = {1e3, 3e3, 1e4, 3e4};
  spec.hard_collisions = 1000.0;
  spec.duration = 15.0;
  const nlohmann::json r = crosscheck::run_crosscheck(spec);
  const auto& part = r["parts"][0];
  const double z_hard = part["Z_hard"]["mean"].get<double>();
  double previous = 0.0;
  for (const auto& rung : part["ladder"]) {
    const double z = rung["Z"]["mean"].get<double>();
    INFO("S = " << rung["S"].get<double>() << ": Z = " << z << ", hard " << z_hard);
    CHECK(z < z_hard);    // soft disks overlap: a smaller effective diameter
    CHECK(z > previous);  // and less so as they stiffen
    previous = z;
  }
  REQUIRE(part.contains("fit"));
  CHECK(std::abs(part["fit"]["deviation_sigma"].get<double>()) < 4.0);
  CHECK(part["fit"]["a"].get<double>() < 0.0);
  CHECK(crosscheck::crosscheck_markdown(r).find("## phi = 0.5") != std::string::npos);
}

TEST_CASE("a cross-check field's error names it as the library, the manifest and the CLI do",
          "[crosscheck][validation]") {
  // Before the validation tables the library threw CLI options, one of which ("--cell-phi")
  // does not exist, even for runs from a manifest.
  const crosscheck::CrosscheckSpec gas;
  crosscheck::ShearedCrosscheckSpec cell;
  cell.packing_fractions = {0.45};
  CHECK_THROWS_WITH(crosscheck::run_crosscheck_part(2, gas, cell),
                    Catch::Contains("packing_fractions (manifest /crosscheck/cell/phi_binary/* "
                                    "or /crosscheck/cell/phi_dense/*, option --part2-phi or "
                                    "--part3-phi): 0.45 is out of range; allowed: 0.5 <= phi_G "
                                    "<= 0.8"));
  cell = {};
  cell.length = 5.5;
  CHECK_THROWS_WITH(crosscheck::run_crosscheck_part(2, gas, cell),
                    Catch::Contains("length (manifest /crosscheck/cell/L, option --cell-length)"));
  crosscheck::CrosscheckSpec short_ladder;
  short_ladder.stiffness = {1e3, 1e4};
  CHECK_THROWS_WITH(crosscheck::run_crosscheck_part(1, short_ladder, {}),
                    Catch::Contains("stiffness (manifest /crosscheck/gas/stiffness/*, option "
                                    "--stiffness): needs at least 3 values, got 2"));
  CHECK_THROWS_WITH(crosscheck::run_crosscheck_part(4, gas, cell),
                    Catch::Contains("part (manifest /crosscheck/parts/*, option --part)"));
}

TEST_CASE("FieldRule: closed and open ends, NaN, lists", "[geometry][validation]") {
  const FieldRule open{"x", "/x", "--x", 0.0, 1.0, true, "0 < x <= 1"};
  CHECK_FALSE(open.admits(0.0));
  CHECK(open.admits(1e-300));
  CHECK(open.admits(1.0));
  CHECK_FALSE(open.admits(std::nextafter(1.0, 2.0)));
  CHECK_FALSE(open.admits(std::nan("")));
  const FieldRule closed{"y", "", "", 0.0, 1.0, false, "0 <= y <= 1"};
  CHECK(closed.admits(0.0));
  CHECK(closed.name() == "y");
  CHECK(open.name() == "x (manifest /x, option --x)");
  CHECK_THROWS_WITH(open.check(2.0),
                    "x (manifest /x, option --x): 2 is out of range; allowed: "
                    "0 < x <= 1");
  CHECK_THROWS_AS(open.check(std::vector<double>{}), InputError);
  CHECK_NOTHROW(open.check(std::vector<double>{0.5, 1.0}));
  CHECK_THROWS_AS(rule_of({open}, "z"), std::logic_error);
}

TEST_CASE("the cross-check's Markdown keeps lines of any length", "[crosscheck][report]") {
  // The report was printf'd into a 1024-byte buffer: a longer line (here a collapsed
  // reference's message) came out cut.
  const std::string message(3000, 'm');
  crosscheck::CellPart part;
  part.title = "t";
  part.spec.N = 10;
  part.spec.L = 6.0;
  part.spec.W = 1.5;
  part.spec.diameters = "mono";
  part.spec.restitution = 0.5;
  part.spec.kt_ratio = 0.5;
  part.spec.tangential_restitution = 0.9;
  part.spec.tc_friction = true;
  part.spec.equilibrate = 1.0;
  part.spec.strain = 1.0;
  crosscheck::CrosscheckCase c;
  c.phi_target = 0.7;
  c.friction = 0.4;
  c.start.phi_G = 0.7;
  c.start.H = 10.0;
  c.tc = 1e-3;
  c.hard.message = message;  // no result: collapsed
  part.cases.push_back(c);
  const std::string md =
      crosscheck::crosscheck_markdown_parts(nlohmann::json::array({crosscheck::to_json(part)}));
  CHECK(md.find(message + "); no hard limit, no ladder.") != std::string::npos);
}
