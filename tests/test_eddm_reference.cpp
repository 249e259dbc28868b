// Event-driven hard disks: the fast path (cell grid, heap) against the references (all pairs,
// linear scan), and restarts from a checkpoint (DynamO's ReferenceFEL / SDumb idea: one test
// body over every scheduler and sorter).
#include <catch2/catch.hpp>

#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/rng.hpp"

using namespace granflow;
using namespace granflow::eddm;

namespace {

Configuration small_gas(std::size_t n, double phi, const char* diameters, std::uint64_t seed) {
  BoxSpec spec;
  spec.count = n;
  spec.packing_fraction = phi;
  spec.seed = seed;
  spec.diameters = DiameterDistribution::parse(diameters, "test");
  Configuration c = make_periodic_box(spec);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    c.particles.vx[i] = 2.0 * uniform01(rng) - 1.0;
    c.particles.vy[i] = 2.0 * uniform01(rng) - 1.0;
    c.particles.omega[i] = 2.0 * uniform01(rng) - 1.0;
  }
  return c;
}

std::vector<EventRecord> trace(const Configuration& c, const CollisionModel& m, SchedulerKind s,
                               SorterKind q, std::uint64_t collisions) {
  Options o;
  o.scheduler = s;
  o.sorter = q;
  Simulation sim(c, m, o);
  CHECK(sim.uses_cells() == (s == SchedulerKind::kCells));
  std::vector<EventRecord> log;
  sim.set_event_log(&log);
  sim.run_collisions(collisions);
  return log;
}

}  // namespace

TEST_CASE("fast scheduler and queue give the reference's event sequence bit for bit",
          "[eddm][reference]") {
  CollisionModel rough;
  rough.restitution = 0.9;
  rough.friction = 0.3;
  rough.tangential_restitution = 0.5;
  rough.tc = 1e-3;
  const std::pair<const char*, CollisionModel> models[] = {{"elastic", CollisionModel{}},
                                                           {"rough inelastic TC", rough}};
  for (const char* d : {"mono", "uniform:0.5:1.5"})
    for (const auto& [name, model] : models) {
      INFO(d << ", " << name);
      const Configuration c = small_gas(80, 0.4, d, 11);
      const auto ref = trace(c, model, SchedulerKind::kAllPairs, SorterKind::kLinear, 4000);
      REQUIRE(ref.size() == 4000);
      for (auto [s, q] : {std::pair{SchedulerKind::kCells, SorterKind::kCalendar},
                          std::pair{SchedulerKind::kCells, SorterKind::kHeap},
                          std::pair{SchedulerKind::kCells, SorterKind::kLinear},
                          std::pair{SchedulerKind::kAllPairs, SorterKind::kCalendar},
                          std::pair{SchedulerKind::kAllPairs, SorterKind::kHeap}}) {
        INFO("scheduler " << static_cast<int>(s) << ", sorter " << static_cast<int>(q));
        const auto fast = trace(c, model, s, q, 4000);
        std::size_t same = 0;
        while (same < fast.size() && fast[same] == ref[same]) ++same;
        CHECK(same == ref.size());
      }
    }
}

TEST_CASE("with walls too: fast path and reference agree event for event", "[eddm][reference]") {
  WallCellSpec spec;
  spec.flowing = 60;
  spec.length = 10.0;
  spec.packing_fraction = 0.5;
  spec.seed = 3;
  Configuration c = make_wall_cell(spec);
  c.walls.top_vx = 0.7;
  c.walls.bottom_vx = -0.7;
  Rng rng(4);
  for (std::size_t i = 0; i < c.particles.size(); ++i)
    if (c.particles.body[i] == Body::kFlowing) {
      c.particles.vx[i] = 2.0 * uniform01(rng) - 1.0;
      c.particles.vy[i] = 2.0 * uniform01(rng) - 1.0;
    }
  CollisionModel m;
  m.restitution = 0.8;
  m.friction = 0.5;
  m.tangential_restitution = 0.3;
  m.tc = 1e-3;
  const auto ref = trace(c, m, SchedulerKind::kAllPairs, SorterKind::kLinear, 3000);
  REQUIRE(ref.size() == 3000);
  for (const SorterKind q : {SorterKind::kCalendar, SorterKind::kHeap}) {
    INFO("sorter " << static_cast<int>(q));
    const auto fast = trace(c, m, SchedulerKind::kCells, q, 3000);
    std::size_t same = 0;
    while (same < fast.size() && fast[same] == ref[same]) ++same;
    CHECK(same == ref.size());
  }
}

TEST_CASE("a run restarted from a checkpoint continues bit-identically", "[eddm][restart]") {
  CollisionModel m;
  m.restitution = 0.95;
  m.friction = 0.2;
  m.tangential_restitution = 0.3;
  m.tc = 0.1;
  Simulation a(small_gas(200, 0.45, "uniform:0.5:1.5", 5), m);
  a.run_collisions(5000);
  a.schedule({a.time() + 0.05, SystemKind::kCheckpoint});
  REQUIRE(a.next_system_event().kind == SystemKind::kCheckpoint);
  const std::string saved = format_configuration(a.configuration());
  const Configuration loaded = parse_configuration(saved, "checkpoint");
  Simulation b(loaded, stored_collision_model(loaded, {}));
  CHECK(loaded.property("eddm.tc_recent") != "");  // the TC memory travels
  std::vector<EventRecord> la, lb;
  a.set_event_log(&la);
  b.set_event_log(&lb);
  a.run_collisions(5000);
  b.run_collisions(5000);
  REQUIRE(la.size() == 5000);
  CHECK(la == lb);
  a.synchronize();
  b.synchronize();
  CHECK(format_configuration(a.configuration()) == format_configuration(b.configuration()));
}

TEST_CASE("sheared walls: checkpoint, restart and a later shear reversal stay identical",
          "[eddm][restart]") {
  WallCellSpec spec;
  spec.flowing = 150;
  spec.length = 12.0;
  spec.packing_fraction = 0.5;
  spec.seed = 6;
  Configuration c = make_wall_cell(spec);
  c.walls.top_vx = 1.0;
  c.walls.bottom_vx = -1.0;
  CollisionModel m;
  m.restitution = 0.9;
  m.tc = 1e-3;
  Simulation a(c, m);
  a.schedule({2.0, SystemKind::kShearReversal});
  a.schedule({3.0, SystemKind::kCheckpoint});
  a.schedule({4.0, SystemKind::kShearReversal});
  CHECK(a.next_system_event().kind == SystemKind::kShearReversal);
  CHECK(a.walls().top_vx == -1.0);
  CHECK(a.next_system_event().kind == SystemKind::kCheckpoint);
  const Configuration saved = parse_configuration(format_configuration(a.configuration()), "ck");
  Simulation b(saved, stored_collision_model(saved, {}));
  b.schedule({4.0, SystemKind::kShearReversal});
  std::vector<EventRecord> la, lb;
  a.set_event_log(&la);
  b.set_event_log(&lb);
  a.next_system_event();
  b.next_system_event();
  CHECK(b.walls().top_vx == 1.0);
  a.advance_to(10.0);
  b.advance_to(10.0);
  REQUIRE(la.size() > 500);
  CHECK(la == lb);
}

TEST_CASE("calendar and heap sorters give the linear scan's minimum under any update pattern",
          "[eddm][reference][queue]") {
  // The event loop's pattern: take the earliest (the clock moves to its time), move it later,
  // move a partner to any time from the clock on; some to kNever and back; exact ties (times
  // on a grid); the event rate changing by orders of magnitude (new calendar years, a retuned
  // bucket width); now and then a time before the clock (the sorters must not care).
  const std::uint32_t n = 300;
  LinearSorter ref;
  HeapSorter heap;
  CalendarSorter calendar;
  std::vector<double> time(n);
  // The calendar keeps its nodes and times in the disks' records (disk_record.hpp); the heap
  // and the linear scan ignore them.
  std::vector<DiskRecord> records(n);
  DiskRecord* rec = records.data();
  Rng rng(17);
  auto set = [&](std::uint32_t d, double t) {
    time[d] = t;
    ref.update(rec, d, t);
    heap.update(rec, d, t);
    calendar.update(rec, d, t);
  };
  for (int round = 0; round < 2; ++round) {
    ref.reset(rec, n);
    heap.reset(rec, n);
    calendar.reset(rec, n);
    for (std::uint32_t d = 0; d < n; ++d) set(d, d % 7 == 0 ? kNever : uniform01(rng));
    std::size_t agree = 0, steps = 0, finite = 0;
    for (int step = 0; step < 60000; ++step, ++steps) {
      const std::uint32_t top = ref.top(rec);
      agree += heap.top(rec) == top && calendar.top(rec) == top;
      const double now = time[top];
      finite += now != kNever;
      if (now == kNever) {  // everything idle: revive all
        for (std::uint32_t d = 0; d < n; ++d) set(d, uniform01(rng));
        continue;
      }
      // Mean time between events: 1e-3 at first, 1 in the middle third, 1e-5 after.
      const double scale = (step < 20000 ? 1e-3 : (step < 40000 ? 1.0 : 1e-5)) * n;
      set(top, step % 97 == 0 ? kNever : now + std::round(uniform01(rng) * 8.0) * scale / 8.0);
      const auto other = static_cast<std::uint32_t>(uniform01(rng) * n) % n;
      set(other, step % 89 == 0 ? now * uniform01(rng)
                                : now + std::round(uniform01(rng) * 4.0) * scale / 4.0);
      if (step % 1000 == 0)  // revive idle ones
        for (std::uint32_t d = 0; d < n; d += 5)
          if (time[d] == kNever) set(d, now + uniform01(rng) * scale);
    }
    CHECK(agree == steps);
    CHECK(finite > steps / 2);
  }
}
