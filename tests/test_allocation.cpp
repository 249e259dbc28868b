// The step loop allocates nothing once warmed up, rebuilds included: global operator new is
// counted (in this test binary only) over a window of steps.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/packing.hpp"
#include "support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {  // Catch2 uses this form
  ++g_allocations;
  return std::malloc(size ? size : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

using namespace granflow;

TEST_CASE("steps and list rebuilds allocate nothing once warmed up", "[engine][speed]") {
  WallCellSpec spec;
  spec.flowing = 300;
  spec.length = 20.0;
  Simulation sim(make_wall_cell(spec), ContactModel::make(test::material(2e5, 0.5, 0.4)));
  sim.set_pressure_control(true, 20.0, 2.0);
  sim.set_shear_rate_follow(1.0);
  sim.run(20000);  // warm-up: buffers reach their working sizes
  const std::uint64_t rebuilds = sim.rebuilds();
  const long before = g_allocations.load();
  sim.run(3000);
  const long during = g_allocations.load() - before;
  CHECK(sim.rebuilds() - rebuilds >= 5);
  CHECK(during == 0);
}
