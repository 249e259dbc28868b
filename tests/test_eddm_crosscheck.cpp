// The stiff-limit crosscheck in miniature: the soft engine (elastic, frictionless) on the
// same start as eddm approaches the hard-disk Z as the stiffness grows.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/eddm/crosscheck.hpp"

using namespace granflow;

TEST_CASE("soft disks approach the hard-disk pressure as k_n grows", "[eddm][crosscheck]") {
  eddm::CrosscheckSpec spec;
  spec.count = 200;
  spec.packing_fractions = {0.5};
  spec.stiffness = {1e3, 3e3, 1e4, 3e4};
  spec.hard_collisions = 1000.0;
  spec.duration = 15.0;
  const nlohmann::json r = eddm::run_crosscheck(spec);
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
  CHECK(eddm::crosscheck_markdown(r).find("## phi = 0.5") != std::string::npos);
}
