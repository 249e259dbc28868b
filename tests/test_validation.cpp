// The validation tables of the protocol specs (prepare, shear, reversal) and of eddm's
// (collision model, gas, sheared cell): the library refuses a value out of range naming the
// field (with its manifest key and option), the manifest refuses the same value, and the
// boundary value the rule allows is accepted.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "granflow/crosscheck/crosscheck.hpp"
#include "granflow/eddm/gas.hpp"
#include "granflow/eddm/sheared_cell.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/engine/reversal.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/workflow/manifest.hpp"
#include "support.hpp"

using namespace granflow;
using json = nlohmann::json;

namespace {

const char* kStudy = R"({
  "schema": 1, "study": "t",
  "cells": [{ "name": "S", "N": 150, "L": 15 }],
  "state_points": { "P_e": [20, 60] },
  "material": { "stiffness_number": 10000 },
  "protocol": { "prepare_strain": 10, "steady_strain": 4, "half_period": 4, "cycles": 4, "cycles_per_chunk": 2 },
  "sampling": { "first": 0.02, "count": 16, "bins": 8 }
})";

json study() { return json::parse(kStudy); }

/// Validates a manifest (what `granflow validate` does before any task exists).
void parse(const json& j) { workflow::parse_manifest(j.dump(), "t.json"); }

/// A small wall cell, sheared at U_w = H / 2 (shear rate 1).
Simulation sheared(std::size_t n = 60) {
  WallCellSpec spec;
  spec.flowing = n;
  spec.length = 10.0;
  spec.packing_fraction = 0.45;
  Simulation sim(make_wall_cell(spec), ContactModel::make(test::material(1e5, 0.5, 0.4)));
  sim.set_wall_speed(0.5 * sim.cell().flow_height());
  return sim;
}

/// The schema row of \a pointer.
const workflow::SchemaKey& key(const std::string& pointer) {
  for (const workflow::SchemaKey& k : workflow::manifest_schema())
    if (k.pointer == pointer) return k;
  FAIL("no schema key " << pointer);
  throw;
}

}  // namespace

TEST_CASE("the manifest's protocol ranges are the protocol specs' rules",
          "[validation][manifest]") {
  // One table: each key's range is its rule's (a change to a rule changes the manifest).
  const std::pair<const char*, const FieldRule*> rows[] = {
      {"/state_points/P_e/*", &rule_of(prepare_rules(), "pressure")},
      {"/state_points/steady_only/P_e/*", &rule_of(prepare_rules(), "pressure")},
      {"/protocol/prepare_pressure", &rule_of(prepare_rules(), "pressure")},
      {"/state_points/phi_G/*", &rule_of(prepare_rules(), "target_phi")},
      {"/state_points/steady_only/phi_G/*", &rule_of(prepare_rules(), "target_phi")},
      {"/protocol/prepare_strain", &rule_of(prepare_rules(), "strain")},
      {"/protocol/wall_speed_limit", &rule_of(prepare_rules(), "wall_speed_limit")},
      {"/protocol/gap_speed", &rule_of(prepare_rules(), "gap_speed")},
      {"/protocol/phi_G_tolerance", &rule_of(prepare_rules(), "phi_tolerance")},
      {"/protocol/steady_strain", &rule_of(shear_rules(), "strain")},
      {"/protocol/steady_only_strain", &rule_of(shear_rules(), "strain")},
      {"/sampling/bins", &rule_of(shear_rules(), "bins")},
      {"/sampling/bins", &rule_of(reversal_rules(), "bins")},
      {"/protocol/half_period", &rule_of(reversal_rules(), "half_period")},
      {"/protocol/cycles", &rule_of(reversal_rules(), "cycles")},
      {"/protocol/cycles_per_chunk", &rule_of(reversal_rules(), "cycles")},
      {"/sampling/first", &rule_of(reversal_rules(), "times")},
  };
  for (const auto& row : rows) {
    INFO(row.first);
    const workflow::SchemaKey& k = key(row.first);
    CHECK(k.min == row.second->min);
    CHECK(k.max == row.second->max);
    CHECK(k.min_exclusive == row.second->min_exclusive);
    // The rule names the key (a rule for two keys names both).
    CHECK(std::string(row.second->manifest).find(std::string(row.first).substr(0, 12)) !=
          std::string::npos);
  }
  // eddm's sheared cell has no front end of its own: the cross-check fills it, and the
  // cross-check's table (the manifest's /crosscheck/cell ranges) agrees with it.
  for (const char* field : {"strain", "sample_every", "blocks"}) {
    INFO(field);
    const FieldRule& hard = rule_of(eddm::hard_shear_rules(), field);
    const FieldRule& cell = rule_of(crosscheck::sheared_crosscheck_rules(), field);
    CHECK(hard.min == cell.min);
    CHECK(hard.max == cell.max);
    CHECK(hard.min_exclusive == cell.min_exclusive);
  }
}

TEST_CASE("prepare_rules: the library, the manifest and the boundary", "[validation][engine]") {
  // The library refuses, naming the field, its manifest key and its option. Before the
  // table a wall speed limit of 0 was accepted (the wall could not move), and a target
  // phi_G outside (0, 1) or a gap speed <= 0 was refused only after the compression.
  WallCellSpec cell;
  cell.flowing = 60;
  cell.length = 10.0;
  const Material m = test::material(1e5, 0.5, 0.4);
  PrepareSpec prep;
  prep.wall_speed_limit = 0.0;
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, prep, WallModel::kDeposit),
                    Catch::Contains("wall_speed_limit (manifest /protocol/wall_speed_limit, "
                                    "option --wall-speed-limit): 0 is out of range"));
  prep = {};
  prep.pressure = 2e12;
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, prep, WallModel::kDeposit),
                    Catch::Contains("pressure (manifest /state_points/P_e/*") &&
                        Catch::Contains("option --pressure): 2e+12 is out of range; allowed: "
                                        "0 < P_e <= 1e12"));
  prep = {};
  prep.target_phi = 0.95;
  prep.strain = 1e-9;  // (the old code ran the compression first)
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, prep, WallModel::kDeposit),
                    Catch::Contains("target_phi (manifest /state_points/phi_G/* or "
                                    "/state_points/steady_only/phi_G/*): 0.95 is out of range"));
  prep.target_phi = 0.5;
  prep.gap_speed = 0.0;
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, prep, WallModel::kDeposit),
                    Catch::Contains("gap_speed (manifest /protocol/gap_speed): 0 is out of range"));
  prep = {};
  prep.strain = -1.0;
  Simulation sim = sheared();
  CHECK_THROWS_WITH(run_prepare(sim, prep),
                    Catch::Contains("strain (manifest /protocol/prepare_strain, option "
                                    "--strain): -1 is out of range"));
  CHECK(sim.steps() == 0);
  // The manifest refuses the same values.
  auto refused = [](json j, const std::string& what) {
    CHECK_THROWS_WITH(parse(j), Catch::Contains(what));
  };
  json j = study();
  j["protocol"]["wall_speed_limit"] = 0;
  refused(j, "/protocol/wall_speed_limit: 0 is out of range");
  j = study();
  j["state_points"]["P_e"] = json::array({2e12});
  refused(j, "/state_points/P_e/0: 2000000000000.0 is out of range");
  j = study();
  j["state_points"] = json::parse(R"({"phi_G": [0.95]})");
  refused(j, "/state_points/phi_G/0: 0.95 is out of range");
  j = study();
  j["protocol"]["gap_speed"] = 0;
  refused(j, "/protocol/gap_speed: 0 is out of range");
  j = study();
  j["protocol"]["prepare_strain"] = -1;
  refused(j, "/protocol/prepare_strain: -1 is out of range");
  // k_n from the stiffness number beyond the material's range: the prepare task would
  // refuse it; the manifest did not (P_e and the number each in range).
  j = study();
  j["state_points"]["P_e"] = json::array({20, 1e11});
  refused(j,
          "/material/stiffness_number: stiffness (manifest /material/kn, option --kn): "
          "1e+15 is out of range");
  // The boundary values the rules allow.
  prep = {};
  prep.pressure = 1e12;
  prep.strain = 1e6;
  prep.wall_speed_limit = 1e6;
  prep.shear_rate = 1e6;
  CHECK_NOTHROW(prep.validate());
  for (double target : {0.3, 0.9}) {
    prep.target_phi = target;
    prep.gap_speed = 10.0;
    prep.phi_tolerance = 0.01;
    CHECK_NOTHROW(prep.validate());
  }
  prep.target_phi = 0.0;  // no target: the gap phase's fields are not used
  prep.gap_speed = 0.0;
  CHECK_NOTHROW(prep.validate());
  j = study();
  j["state_points"] = json::parse(R"({"phi_G": [0.3, 0.9]})");
  j["protocol"]["gap_speed"] = 10;
  j["protocol"]["phi_G_tolerance"] = 0.01;
  CHECK_NOTHROW(parse(j));
}

TEST_CASE("shear_rules: the library, the manifest and the boundary", "[validation][engine]") {
  // The library names the field (it threw "--strain must be positive" etc. for a manifest
  // or a Python run too).
  Simulation sim = sheared();
  ShearSpec spec;
  spec.strain = 2e6;
  CHECK_THROWS_WITH(run_shear(sim, spec),
                    Catch::Contains("strain (manifest /protocol/steady_strain or "
                                    "/protocol/steady_only_strain, option --strain): 2e+06 is "
                                    "out of range; allowed: 0 < strain <= 1e6"));
  spec = {};
  spec.discard = spec.strain;
  CHECK_THROWS_WITH(run_shear(sim, spec),
                    Catch::Contains("discard (option --discard): 10 is not below the strain 10"));
  spec = {};
  spec.bins = 10001;
  CHECK_THROWS_WITH(run_shear(sim, spec),
                    Catch::Contains("bins (manifest /sampling/bins, option --bins): 10001 is out "
                                    "of range"));
  // No blocks: was a division by zero after the run.
  spec = {};
  spec.strain = 0.5;
  spec.discard = 0.0;
  spec.blocks = 0;
  CHECK_THROWS_WITH(run_shear(sim, spec), Catch::Contains("blocks (option --blocks): 0 is out"));
  // Too few samples: refused before the run (was after it, naming three options).
  spec = {};
  spec.strain = 0.03;
  spec.discard = 0.0;
  CHECK_THROWS_WITH(run_shear(sim, spec),
                    Catch::Contains("sample_every (option --sample-every): 0.02 leaves 1 sample"));
  CHECK(sim.steps() == 0);
  Simulation still = sheared();
  still.set_wall_speed(0.0);
  CHECK_THROWS_WITH(run_shear(still, ShearSpec{}),
                    Catch::Contains("wall_speed (option --wall-speed or --shear-rate): 0 is out "
                                    "of range"));
  // The manifest refuses the same values, and a steady strain too short for two samples at
  // the state point's time step (it validated, and the steady task failed in `make`).
  auto refused = [](json j, const std::string& what) {
    CHECK_THROWS_WITH(parse(j), Catch::Contains(what));
  };
  json j = study();
  j["protocol"]["steady_strain"] = 2e6;
  refused(j, "/protocol/steady_strain: 2000000.0 is out of range");
  j = study();
  j["sampling"]["bins"] = 10001;
  refused(j, "/sampling/bins: 10001 is out of range");
  j = study();
  j["protocol"]["steady_strain"] = 0.01;
  refused(j,
          "/protocol/steady_strain: sample_every (option --sample-every): 0.02 leaves 0 "
          "samples");
  j = study();
  j["state_points"] = json::parse(R"({"P_e": [20], "steady_only": {"P_e": [30]}})");
  j["protocol"]["steady_only_strain"] = 0.01;
  refused(j, "/protocol/steady_only_strain: sample_every");
  // The boundary values the rules allow.
  spec = {};
  spec.strain = 1e6;
  spec.discard = 0.0;
  spec.sample_every = 0.0;  // every step
  spec.bins = 10000;
  spec.blocks = 1;
  spec.snapshot_every = 0.0;
  CHECK_NOTHROW(spec.validate());
  spec.blocks = 1000000;
  spec.sample_every = 1e6;
  CHECK_NOTHROW(spec.validate());
  CHECK_NOTHROW(rule_of(shear_rules(), "wall_speed").check(1e-300));
  j = study();
  j["protocol"]["steady_strain"] = 1e6;
  j["sampling"]["bins"] = 10000;
  CHECK_NOTHROW(parse(j));
  // A short run at two samples exactly, and the sample count the check predicts.
  Simulation short_run = sheared();
  spec = {};
  spec.strain = 0.05;  // 2.5 sampling intervals
  spec.discard = 0.0;
  spec.blocks = 2;
  const std::uint64_t predicted = spec.sample_count(1.0, short_run.dt());
  CHECK(predicted == 2);
  CHECK(run_shear(short_run, spec)["samples"].get<std::uint64_t>() == predicted);
}

TEST_CASE("reversal_rules: the library, the manifest and the boundary", "[validation][engine]") {
  // The library checked none of these: a half period of 0 ran cycles of no steps, 0 cycles
  // ran none, a sample time of 0 was taken at the first step.
  Simulation sim = sheared();
  ReversalSpec spec;
  spec.times = {0.01, 0.1};
  spec.half_period = 0.0;
  CHECK_THROWS_WITH(run_reversals(sim, spec),
                    Catch::Contains("half_period (manifest /protocol/half_period): 0 is out of "
                                    "range; allowed: 0 < half period <= 1e6"));
  spec.half_period = 0.2;
  spec.cycles = 0;
  CHECK_THROWS_WITH(run_reversals(sim, spec),
                    Catch::Contains("cycles (manifest /protocol/cycles or "
                                    "/protocol/cycles_per_chunk): 0 is out of range"));
  spec.cycles = 1;
  spec.times = {0.0, 0.1};
  CHECK_THROWS_WITH(run_reversals(sim, spec),
                    Catch::Contains("times (manifest /sampling/first): 0 is out of range"));
  spec.times = {0.01, 0.3};
  CHECK_THROWS_WITH(run_reversals(sim, spec),
                    Catch::Contains("times (manifest /sampling/first): the last, 0.3") &&
                        Catch::Contains("lies beyond the half period 0.2"));
  spec.times = {0.01};
  spec.bins = 10001;
  CHECK_THROWS_WITH(run_reversals(sim, spec),
                    Catch::Contains("bins (manifest /sampling/bins): 10001 is out of range"));
  CHECK(sim.steps() == 0);
  // The manifest refuses the same values, and sample times that the step rounding pushes
  // beyond the half period (they validated, and the reversal task failed in `make`).
  auto refused = [](json j, const std::string& what) {
    CHECK_THROWS_WITH(parse(j), Catch::Contains(what));
  };
  json j = study();
  j["protocol"]["half_period"] = 0;
  refused(j, "/protocol/half_period: 0 is out of range");
  j = study();
  j["protocol"]["cycles"] = 0;
  refused(j, "/protocol/cycles: 0 is out of range");
  j = study();
  j["sampling"]["first"] = 0;
  refused(j, "/sampling/first: 0 is out of range");
  j = study();
  j["protocol"]["half_period"] = 0.05;
  j["sampling"]["first"] = 1e-4;
  j["sampling"]["count"] = 10000;
  refused(j, "/protocol/half_period: times (manifest /sampling/first): the last, 0.05");
  // The boundary values the rules allow.
  spec = {};
  spec.half_period = 1e6;
  spec.cycles = 1;
  spec.times = {1e-300, 1e6};
  spec.bins = 10000;
  CHECK_NOTHROW(spec.validate());
  spec.cycles = 1000000;
  spec.times = {};
  spec.bins = 0;
  CHECK_NOTHROW(spec.validate());
  j = study();
  j["protocol"]["cycles"] = 1;
  j["protocol"]["cycles_per_chunk"] = 1;
  j["sampling"]["first"] = 1e-6;
  CHECK_NOTHROW(parse(j));
}

TEST_CASE("eddm's tables: collision model, gas and sheared cell", "[validation][eddm]") {
  // collision_rules: the errors named "--tangential-restitution" etc. from the library.
  eddm::CollisionModel model;
  model.tangential_restitution = 1.5;
  eddm::HardGasSpec gas;
  gas.count = 64;
  gas.collisions = 200;
  CHECK_THROWS_WITH(eddm::Simulation(eddm::make_hard_gas(gas), model),
                    Catch::Contains("tangential_restitution (option --tangential-restitution): "
                                    "1.5 is out of range; allowed: -1 <= beta_0 <= 1"));
  model = {};
  model.tc = -1.0;
  CHECK_THROWS_WITH(eddm::Simulation(eddm::make_hard_gas(gas), model),
                    Catch::Contains("tc (option --tc): -1 is out of range"));
  model = {};
  model.friction = INFINITY;
  CHECK_THROWS_WITH(eddm::Simulation(eddm::make_hard_gas(gas), model),
                    Catch::Contains("friction (option --friction): inf is out of range"));
  model = {};
  model.restitution = 0.0;
  model.tangential_restitution = 1.0;
  model.friction = 1e300;
  CHECK_NOTHROW(model.validate());
  // hard_gas_rules: was "--n: need at least 2 disks", "hard-gas: need 2 <= blocks <=
  // samples"; the CLI alone checked phi, T and c0.
  eddm::HardGasSpec bad = gas;
  bad.count = 1;
  CHECK_THROWS_WITH(eddm::make_hard_gas(bad),
                    Catch::Contains("count (option --n): 1 is out of range; allowed: 2 <= N"));
  bad = gas;
  bad.packing_fraction = 0.9;
  CHECK_THROWS_WITH(eddm::run_hard_gas(bad),
                    Catch::Contains("packing_fraction (option --phi): 0.9 is out of range; "
                                    "allowed: 0 < phi < 0.9"));
  bad = gas;
  bad.temperature = 0.0;
  CHECK_THROWS_WITH(eddm::run_hard_gas(bad), Catch::Contains("temperature (option --temperature)"));
  bad = gas;
  bad.blocks = 101;
  CHECK_THROWS_WITH(eddm::run_hard_gas(bad),
                    Catch::Contains("blocks (option --blocks): 100 samples cannot fill 101"));
  bad = gas;
  bad.collisions = 50;
  CHECK_THROWS_WITH(eddm::run_hard_gas(bad),
                    Catch::Contains("collisions (option --collisions or "
                                    "--collisions-per-particle): 50 collisions cannot fill 100"));
  eddm::HardGasSpec edge = gas;
  edge.count = 2;
  edge.packing_fraction = std::nextafter(0.9, 0.0);
  edge.equilibrate = 0.0;
  edge.samples = 2;
  edge.blocks = 2;
  edge.collisions = 2;
  CHECK_NOTHROW(edge.validate());
  edge.collisions = 0;  // 100 per disk
  CHECK_NOTHROW(edge.validate());
  // hard_shear_rules: was "--strain must be positive", "--bins must be a positive multiple
  // of 3", ...
  WallCellSpec cell;
  cell.flowing = 60;
  cell.length = 10.0;
  cell.packing_fraction = 0.45;
  cell.diameters = DiameterDistribution::parse("mono", "test");
  eddm::Simulation hard(make_wall_cell(cell), eddm::CollisionModel{});
  hard.set_wall_speed(1.0);
  eddm::HardShearSpec shear;
  shear.strain = 2e6;
  CHECK_THROWS_WITH(eddm::run_hard_shear(hard, shear),
                    Catch::Contains("strain: 2e+06 is out of range; allowed: 0 < strain <= 1e6"));
  shear = {};
  shear.bins = 10;
  CHECK_THROWS_WITH(eddm::run_hard_shear(hard, shear),
                    Catch::Contains("bins: 10 is not a multiple of 3"));
  shear = {};
  shear.sample_every = 15.0;
  CHECK_THROWS_WITH(eddm::run_hard_shear(hard, shear),
                    Catch::Contains("sample_every: 15 leaves 1 sample in the strain 20"));
  shear = {};
  shear.blocks = 1;
  CHECK_THROWS_WITH(eddm::run_hard_shear(hard, shear),
                    Catch::Contains("blocks: 1 is out of range"));
  hard.set_wall_speed(0.0);
  CHECK_THROWS_WITH(eddm::run_hard_shear(hard, eddm::HardShearSpec{}),
                    Catch::Contains("wall_speed: 0 is out of range"));
  // The manifest refuses the same values for the cross-check that fills the spec.
  const json cc =
      json::parse(R"({"schema": 1, "study": "h", "crosscheck": {"cell": {"strain": 2e6}}})");
  CHECK_THROWS_WITH(parse(cc),
                    Catch::Contains("/crosscheck/cell/strain: 2000000.0 is out of range"));
  // The boundary values the rule allows.
  shear = {};
  shear.strain = 1e6;
  shear.sample_every = 5e5;
  shear.bins = 9999;
  shear.blocks = 2;
  CHECK_NOTHROW(shear.validate());
}
