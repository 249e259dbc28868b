// Checkpoints of a preparation (engine/protocols.hpp's PrepareProgress): the reference is
// the same preparation uninterrupted, which one stopped at a checkpoint and resumed from it
// (from the text forms, as the prepare task keeps them) must reproduce bit for bit: the
// compression under P_e, the gap phase to a target phi_G (between aims and inside one), and
// with bulk walls the bulk run they are cut from.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "support.hpp"

using namespace granflow;

namespace {

WallCellSpec small_cell() {
  WallCellSpec c;
  c.flowing = 60;
  c.length = 10.0;
  c.packing_fraction = 0.45;
  c.seed = 5;
  return c;
}

PrepareSpec prep_spec(double target) {
  PrepareSpec p;
  p.pressure = 40.0;
  p.strain = 3.0;
  p.blocks = 4;
  p.target_phi = target;
  p.gap_speed = 0.2;
  p.settle_strain = 0.3;
  p.phi_tolerance = 2e-4;
  return p;
}

/// The summary without its timing (wall seconds differ from run to run).
std::string results_of(nlohmann::json j) {
  j.erase("seconds");
  return j.dump();
}

struct Stop {};

}  // namespace

TEST_CASE("a preparation stopped at a checkpoint and resumed ends bit-identical",
          "[engine][checkpoint][reliability]") {
  const Material m = test::material(1e5, 0.5, 0.4);
  for (const WallModel walls : {WallModel::kDeposit, WallModel::kBulk}) {
    const bool bulk = walls == WallModel::kBulk;
    WallCellSpec cell = small_cell();
    PrepareSpec base = prep_spec(0.0);
    if (bulk) base.strain = 40.0;  // the bulk packing must stop compressing before the cut
    // With a target phi_G (the gap phase) and without; bulk walls with one.
    for (const double target : bulk ? std::vector<double>{0.0} : std::vector<double>{0.0, 0.6}) {
      INFO((bulk ? "bulk walls" : "deposit walls") << ", target phi_G " << target);
      PrepareSpec p = base;
      p.target_phi = target;
      const PreparedCell whole = prepare_wall_cell(cell, m, p, walls);
      const std::string reference = results_of(whole.summary);
      const std::string reference_state = format_configuration(whole.config);
      if (target > 0.0) REQUIRE(whole.summary["gap"]["aims"].get<int>() >= 1);

      // Checkpoints at every chance change nothing.
      PrepareSpec busy = p;
      busy.checkpoint_seconds = 0.0;
      std::size_t chances = 0, in_bulk = 0, in_gap = 0, in_aim = 0, first_gap = 0, between = 0;
      const PreparedCell counted = prepare_wall_cell(
          cell, m, busy, walls, {}, [&](const Simulation&, const PrepareProgress& at) {
            ++chances;
            in_bulk += at.stage == 0;
            in_gap += at.run.gap;
            in_aim += at.run.aiming;
            if (at.run.gap && first_gap == 0) first_gap = chances;
            if (at.run.gap && !at.run.aiming && at.run.aims == 1) between = chances;
          });
      CHECK(results_of(counted.summary) == reference);
      CHECK(format_configuration(counted.config) == reference_state);
      REQUIRE(chances > 10);
      if (bulk) REQUIRE(in_bulk > 2);
      if (target > 0.0) REQUIRE(in_aim > 2);
      if (target > 0.0) REQUIRE(between > 0);  // two aims at least, and a chance between them
      // Stopped at checkpoints spread over the whole run (in the bulk run, the compression,
      // at its end, inside and between aims), it resumes from the text forms to the reference.
      std::vector<std::size_t> stops = {1, chances / 2, chances - 1};
      if (bulk) stops.push_back(in_bulk - 1);  // the bulk run's last (the cut follows)
      if (bulk) stops.push_back(in_bulk + 1);  // the cell's first
      // The gap phase: its first chance (the wall about to move), inside the first aim while
      // the wall moves, between the aims.
      if (target > 0.0)
        for (const std::size_t k : {first_gap, first_gap + 3, first_gap + in_aim / 4, between})
          stops.push_back(k);
      for (const std::size_t stop_at : stops) {
        INFO("stopped at checkpoint " << stop_at << " of " << chances);
        std::string saved_state, saved_progress;
        std::size_t seen = 0;
        CHECK_THROWS_AS(prepare_wall_cell(cell, m, busy, walls, {},
                                          [&](const Simulation& sim, const PrepareProgress& at) {
                                            if (++seen < stop_at) return;
                                            saved_state = format_configuration(sim.configuration());
                                            saved_progress = format_prepare_progress(at);
                                            throw Stop{};
                                          }),
                        Stop);
        const Configuration state = parse_configuration(saved_state, "checkpoint");
        const PrepareProgress progress = parse_prepare_progress(saved_progress, "progress");
        CHECK(format_prepare_progress(progress) == saved_progress);
        const PreparedCell resumed =
            prepare_wall_cell(cell, m, p, walls, {}, {}, &progress, &state);
        CHECK(results_of(resumed.summary) == reference);
        CHECK(format_configuration(resumed.config) == reference_state);
      }
    }
  }
}

TEST_CASE("a preparation checkpoint that cannot belong to the run is refused",
          "[engine][checkpoint]") {
  const Material m = test::material(1e5, 0.5, 0.4);
  const WallCellSpec cell = small_cell();
  const PrepareSpec p = prep_spec(0.0);
  const Configuration state = make_wall_cell(cell);
  PrepareProgress at;
  at.run.steps_done = 1u << 30;  // beyond the run
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, p, WallModel::kDeposit, {}, {}, &at, &state),
                    Catch::Contains("does not belong to this run"));
  at.run.steps_done = 0;
  at.run.t = {1.0};  // a sample that cannot have been taken yet
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, p, WallModel::kDeposit, {}, {}, &at, &state),
                    Catch::Contains("does not belong to this run"));
  at = PrepareProgress{};
  at.stage = 0;  // the bulk stage of deposit walls
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, p, WallModel::kDeposit, {}, {}, &at, &state),
                    Catch::Contains("does not belong to this preparation"));
  at.stage = 1;
  CHECK_THROWS_WITH(prepare_wall_cell(cell, m, p, WallModel::kDeposit, {}, {}, &at, nullptr),
                    Catch::Contains("needs its configuration"));
  // The text form: NaN survives, damage names the key.
  at.run.gap_phi = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::isnan(parse_prepare_progress(format_prepare_progress(at), "p").run.gap_phi));
  std::string text = format_prepare_progress(at);
  text.replace(text.find("\"aim_top\":\""), 11, "\"aim_top\":\"x");
  CHECK_THROWS_WITH(parse_prepare_progress(text, "cp.json"),
                    Catch::Contains("cp.json") && Catch::Contains("aim_top"));
}
