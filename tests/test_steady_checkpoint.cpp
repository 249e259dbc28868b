// Checkpoints of a steady shear (engine/protocols.hpp's ShearProgress, the sampler's series
// text in geometry/steady_sampler.hpp): the reference is the same run uninterrupted, which a
// run stopped at a checkpoint and resumed from it must reproduce bit for bit.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/steady_sampler.hpp"
#include "support.hpp"

using namespace granflow;

namespace {

/// A small wall cell, sheared at U_w = H / 2 (shear rate 1).
Configuration cell() {
  WallCellSpec spec;
  spec.flowing = 60;
  spec.length = 10.0;
  spec.packing_fraction = 0.45;
  return make_wall_cell(spec);
}

Simulation sheared(Configuration c) {
  Simulation sim(std::move(c), ContactModel::make(test::material(1e5, 0.5, 0.4)));
  sim.set_wall_speed(0.5 * sim.cell().flow_height());
  return sim;
}

ShearSpec spec() {
  ShearSpec s;
  s.strain = 0.6;
  s.discard = 0.2;
  s.sample_every = 0.05;
  s.bins = 6;
  s.blocks = 4;
  return s;
}

/// The document without its timing (wall seconds differ from run to run).
std::string results_of(nlohmann::json j) {
  j.erase("stepping_seconds");
  j.erase("particle_steps_per_s");
  return j.dump();
}

struct Stop {};

}  // namespace

TEST_CASE("a steady-shear series as text reads back to the same bits", "[sampler][checkpoint]") {
  SteadySeries s;
  s.wall_p = {1.0, 0.1, -0.0};
  s.wall_tau = {std::numeric_limits<double>::quiet_NaN(), 1e-300, 3.0};
  s.central_p = {std::numeric_limits<double>::infinity(), -2.5, 1.0 / 3.0};
  s.central_tau = {1, 2, 3};
  s.central_phi = {0.1, 0.2, 0.3};
  s.phi_g = {0.7, 0.8, 0.9};
  s.temperature = {5e-7, 6e-7, -std::numeric_limits<double>::infinity()};
  s.profiles = {{{1, 2, 3}, {4, 5, 6}}, {{0.1, 0.2, 0.3}, {2.0 / 3.0, 0.5, 0.25}}};
  s.extras = {{7, 8, 9}};
  const std::string text = format_steady_series(s);
  const SteadySeries back = parse_steady_series(text, "series");
  CHECK(format_steady_series(back) == text);
  CHECK(std::signbit(back.wall_p[2]));
  CHECK(std::isnan(back.wall_tau[0]));
  CHECK(back.central_p[0] == std::numeric_limits<double>::infinity());
  CHECK(back.central_p[2] == 1.0 / 3.0);
  CHECK(back.coordination.empty());
  CHECK(back.profiles[1][1] == s.profiles[1][1]);
  CHECK(back.extras[0] == s.extras[0]);
  // Damage is refused naming the file and the line.
  std::string cut = text.substr(0, text.size() / 2);
  cut.erase(cut.rfind('\n') + 1);
  CHECK_THROWS_AS(parse_steady_series(cut, "s"), InputError);
  std::string short_row = text;
  short_row.replace(short_row.find("wall_tau"), std::string("wall_tau nan").size(), "wall_tau");
  CHECK_THROWS_WITH(parse_steady_series(short_row, "s.txt"),
                    Catch::Contains("s.txt:4") && Catch::Contains("2 values, 3 expected"));
  std::string garbled = text;
  garbled.replace(garbled.find("0.10000000000000001"), 3, "0x!");
  CHECK_THROWS_WITH(parse_steady_series(garbled, "s"), Catch::Contains("is not a number"));
  CHECK_THROWS_WITH(parse_steady_series("x\n", "s"), Catch::Contains("not a steady-shear series"));
}

TEST_CASE("a steady shear stopped at a checkpoint and resumed ends bit-identical",
          "[engine][checkpoint][reliability]") {
  // The reference: uninterrupted, no checkpoints.
  Simulation whole = sheared(cell());
  const std::string reference = results_of(run_shear(whole, spec()));
  const std::string reference_state = format_configuration(whole.configuration());

  // Checkpoints at every chance (each chunk start and every 1000 steps) change nothing.
  Simulation busy = sheared(cell());
  ShearSpec s = spec();
  s.checkpoint_seconds = 0.0;
  std::size_t chances = 0;
  s.checkpoint = [&](const ShearProgress&) { ++chances; };
  CHECK(results_of(run_shear(busy, s)) == reference);
  CHECK(format_configuration(busy.configuration()) == reference_state);
  REQUIRE(chances > 10);

  // Stopped at several points (in the discard, between samples, after the last sample), the
  // run resumes from the saved state and progress to the reference.
  for (const std::size_t stop_at : {std::size_t{2}, chances / 2, chances - 1}) {
    INFO("stopped at checkpoint " << stop_at << " of " << chances);
    Simulation first = sheared(cell());
    std::string saved;
    ShearProgress progress;
    std::size_t seen = 0;
    s.checkpoint = [&](const ShearProgress& p) {
      if (++seen < stop_at) return;
      saved = format_configuration(first.configuration());
      progress = p;
      throw Stop{};
    };
    CHECK_THROWS_AS(run_shear(first, s), Stop);
    // From the text forms only, as the steady task keeps them.
    const ShearProgress stored{progress.steps_done,
                               parse_steady_series(format_steady_series(progress.series), "s"),
                               progress.stepping_seconds, progress.rebuilds};
    Simulation resumed = sheared(parse_configuration(saved, "checkpoint"));
    ShearSpec r = spec();
    r.resume = &stored;
    const nlohmann::json doc = run_shear(resumed, r);
    CHECK(results_of(doc) == reference);
    CHECK(format_configuration(resumed.configuration()) == reference_state);
    CHECK(doc["steps"] == nlohmann::json::parse(reference)["steps"]);
  }
}

TEST_CASE("a checkpoint that cannot belong to the run is refused", "[engine][checkpoint]") {
  Simulation sim = sheared(cell());
  ShearSpec s = spec();
  ShearProgress p;
  p.steps_done = 1u << 30;  // beyond the run
  s.resume = &p;
  CHECK_THROWS_WITH(run_shear(sim, s), Catch::Contains("does not belong to this run"));
  p.steps_done = 1;  // samples that cannot have been taken yet
  p.series.wall_p = {1.0};
  CHECK_THROWS_WITH(run_shear(sim, s), Catch::Contains("does not belong to this run"));
  p.series = {};
  s.snapshots = "/nonexistent/snapshots.dump";
  CHECK_THROWS_WITH(run_shear(sim, s), Catch::Contains("cannot write snapshots"));
}
