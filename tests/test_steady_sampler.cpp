// The steady-shear sampler (geometry/steady_sampler.hpp) against a fake engine whose samples
// are a known function of the tick they are taken at: the schedule, the series and the block
// statistics are then known in closed form.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <vector>

#include "granflow/geometry/steady_sampler.hpp"

using namespace granflow;

namespace {

/// The ticks of [max(discard, 1), total] that are multiples of every, by enumeration.
std::vector<std::uint64_t> multiples_by_enumeration(std::uint64_t total, std::uint64_t discard,
                                                    std::uint64_t every) {
  std::vector<std::uint64_t> out;
  for (std::uint64_t t = std::max<std::uint64_t>(discard, 1); t <= total; ++t)
    if (t % every == 0) out.push_back(t);
  return out;
}

std::vector<std::uint64_t> ticks_of(const SampleSchedule& s) {
  std::vector<std::uint64_t> out;
  for (std::size_t k = 0; k < s.count; ++k) out.push_back(s.at(k));
  return out;
}

/// A fake engine: a clock that advance() moves forward (never back), and a sample whose
/// values are the tick t it is taken at: wall P = t, wall tau = 1, central P = 2 t, central tau
/// = t, central phi = 0.5, phi_G and T the means of the profiles, Z = 4, profile j = t + j,
/// one extra = t * t.
struct FakeEngine {
  std::uint64_t clock = 0;
  std::vector<std::uint64_t> sampled;
  bool went_back = false;

  void advance(std::uint64_t tick) {
    went_back = went_back || tick <= clock;
    clock = tick;
  }
  void measure(SteadySample& s) {
    sampled.push_back(clock);
    const auto t = static_cast<double>(clock);
    s.walls = {t, 1.0};
    s.central_p = 2.0 * t;
    s.central_tau = t;
    s.central_phi = 0.5;
    for (std::size_t j = 0; j < s.profiles[0].size(); ++j)
      s.profiles[0][j] = t + static_cast<double>(j);
    s.phi_g = strip_mean(s.profiles[0]);
    s.temperature = t;
    s.coordination = 4.0;
    s.extras[0] = t * t;
  }
};

SteadyLayout fake_layout() {
  SteadyLayout layout;
  layout.bins = 3;
  layout.profiles = {"f"};
  layout.extras = 1;
  layout.coordination = true;
  return layout;
}

SteadyShearResult run_fake(const SampleSchedule& schedule, std::size_t blocks, FakeEngine& engine) {
  const SteadyLayout layout = fake_layout();
  const SteadySeries series = sample_steady(
      schedule, layout, [&](std::uint64_t tick) { engine.advance(tick); },
      [&](SteadySample& s) { engine.measure(s); });
  return steady_statistics(series, layout, blocks, {-1.0, 0.0, 1.0});
}

}  // namespace

TEST_CASE("sample schedules: the multiples of run_shear and the intervals after a discard") {
  for (std::uint64_t total : {20u, 21u, 30u})
    for (std::uint64_t discard : {0u, 1u, 5u, 6u, 7u})
      for (std::uint64_t every : {1u, 3u, 4u}) {
        INFO("total " << total << ", discard " << discard << ", every " << every);
        CHECK(ticks_of(SampleSchedule::multiples(total, discard, every)) ==
              multiples_by_enumeration(total, discard, every));
      }
  // A discard ending on a multiple is sampled at its end; the first sample after it else.
  CHECK(SampleSchedule::multiples(20, 6, 3).first == 6);
  CHECK(SampleSchedule::multiples(20, 5, 3).first == 6);
  CHECK(SampleSchedule::multiples(20, 0, 3).first == 3);
  CHECK(ticks_of(SampleSchedule::after(4, 3, 5)) == std::vector<std::uint64_t>{7, 10, 13, 16, 19});
  // eddm: sampling intervals 1..n, nothing discarded.
  CHECK(ticks_of(SampleSchedule::after(0, 1, 3)) == std::vector<std::uint64_t>{1, 2, 3});
}

TEST_CASE("the sampler against a fake engine: schedule, means and block standard errors") {
  // Samples at 6, 9, 12, 15, 18 (the multiples of 3 in [5, 20]).
  const SampleSchedule schedule = SampleSchedule::multiples(20, 5, 3);
  FakeEngine engine;
  const SteadyShearResult r = run_fake(schedule, 2, engine);
  CHECK(engine.sampled == std::vector<std::uint64_t>{6, 9, 12, 15, 18});
  CHECK_FALSE(engine.went_back);
  CHECK(r.samples == 5);
  CHECK(r.blocks == 2);
  // Means over all five samples; errors from two blocks of two ({6, 9}, {12, 15}; the
  // remainder 18 is in the mean only): block means 7.5 and 13.5, sem = |13.5 - 7.5| / 2.
  CHECK(r.walls.P.mean == Approx(12.0));
  CHECK(r.walls.P.sem == Approx(3.0));
  CHECK(r.walls.tau.mean == 1.0);
  CHECK(r.walls.tau.sem == 0.0);
  // mu = tau / P: 1 / 12 at the means, the error from 1 / 7.5 and 1 / 13.5.
  CHECK(r.walls.mu.mean == Approx(1.0 / 12.0));
  CHECK(r.walls.mu.sem == Approx(0.5 * (1.0 / 7.5 - 1.0 / 13.5)));
  CHECK(r.central.P.mean == Approx(24.0));
  CHECK(r.central.P.sem == Approx(6.0));
  CHECK(r.central.mu.mean == Approx(0.5));
  CHECK(r.central.mu.sem == Approx(0.0).margin(1e-15));
  CHECK(r.central.phi.mean == 0.5);
  CHECK(r.global.phi_G.mean == Approx(13.0));  // the mean of t + j over j = 0, 1, 2
  CHECK(r.global.T.mean == Approx(12.0));
  REQUIRE(r.global.Z);
  CHECK(r.global.Z->mean == 4.0);
  CHECK_FALSE(r.global.I_G);
  CHECK_FALSE(r.walls.tau_top);
  REQUIRE(r.profiles.size() == 1);
  CHECK(r.profile("f").name == "f");
  CHECK_THROWS(r.profile("g"));
  for (std::size_t j = 0; j < 3; ++j) {
    CHECK(r.profile("f").mean[j] == Approx(12.0 + j));
    CHECK(r.profile("f").sem[j] == Approx(3.0));
  }
  CHECK(r.y == std::vector<double>{-1.0, 0.0, 1.0});
  // The extra t^2: (36 + 81 + 144 + 225 + 324) / 5 = 162; blocks 58.5 and 184.5.
  REQUIRE(r.extras.size() == 1);
  CHECK(r.extras[0].mean == Approx(162.0));
  CHECK(r.extras[0].sem == Approx(63.0));
  // One block a sample: the sem of independent values, sd / sqrt(5) = sqrt(22.5 / 5).
  FakeEngine each;
  const SteadyShearResult five = run_fake(schedule, 10, each);
  CHECK(five.blocks == 5);
  CHECK(five.walls.P.sem == Approx(std::sqrt(4.5)));
}

TEST_CASE("the fake engine's checks see a schedule off by one") {
  // The closed-form values above hold only for the right ticks: shifted by one step either
  // way, the mean wall pressure is 11 or 13, and the sampled ticks differ.
  SampleSchedule schedule = SampleSchedule::multiples(20, 5, 3);
  for (int shift : {-1, 1}) {
    SampleSchedule off = schedule;
    off.first = shift > 0 ? off.first + 1 : off.first - 1;
    FakeEngine engine;
    const SteadyShearResult r = run_fake(off, 2, engine);
    CHECK(engine.sampled != std::vector<std::uint64_t>{6, 9, 12, 15, 18});
    CHECK(r.walls.P.mean != Approx(12.0));
    CHECK(r.walls.P.mean == Approx(12.0 + shift));
  }
  // One sample too many or too few changes the count and the mean.
  for (int more : {-1, 1}) {
    SampleSchedule off = schedule;
    off.count = more > 0 ? off.count + 1 : off.count - 1;
    FakeEngine engine;
    const SteadyShearResult r = run_fake(off, 2, engine);
    CHECK(r.samples != 5);
    CHECK(r.walls.P.mean != Approx(12.0));
  }
}

TEST_CASE("the steady-shear result's one JSON form reads back to the same document") {
  FakeEngine engine;
  SteadyShearResult r = run_fake(SampleSchedule::after(2, 2, 6), 3, engine);
  r.central.I = MeanSem{0.1, 0.01};
  r.global.I_G = MeanSem{0.2, 0.02};
  r.walls.tau_top = MeanSem{1.5, 0.5};
  const nlohmann::json j = to_json(r);
  CHECK(j["walls"]["P"]["mean"].get<double>() == r.walls.P.mean);
  CHECK(j["global"]["Z"]["sem"].get<double>() == r.global.Z->sem);
  CHECK(j["profiles"]["f"]["mean"].size() == 3);
  CHECK_FALSE(j["global"].contains("sigma_xy_bulk"));
  const SteadyShearResult back = steady_shear_result(nlohmann::json::parse(j.dump()));
  CHECK(to_json(back).dump() == j.dump());
  CHECK(back.central.I->mean == 0.1);
  CHECK_FALSE(back.walls.tau_bottom);
  // NaN is written as null and read back as NaN.
  r.walls.mu.mean = std::nan("");
  const SteadyShearResult nan = steady_shear_result(nlohmann::json::parse(to_json(r).dump()));
  CHECK(std::isnan(nan.walls.mu.mean));
  CHECK_THROWS(steady_shear_result(nlohmann::json::object()));
  // Strict: a missing key is an InputError naming its JSON pointer.
  nlohmann::json damaged = j;
  damaged["central"].erase("phi");
  CHECK_THROWS_WITH(steady_shear_result(damaged), "steady-shear result: /central/phi is missing");
  damaged = j;
  damaged["profiles"]["f"]["sem"] = "none";
  CHECK_THROWS_WITH(steady_shear_result(damaged),
                    "steady-shear result: /profiles/f/sem is not an array");
  // Its sections one by one are the same JSON.
  CHECK(to_json(r.walls).dump() == to_json(r)["walls"].dump());
  CHECK(profiles_to_json(r).dump() == to_json(r)["profiles"].dump());
}
