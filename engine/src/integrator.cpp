// Velocity Verlet (kick-drift-kick, forces from half-step velocities as in LAMMPS fix
// nve/sphere): one time step of the Simulation.
#include <cmath>

#include "granflow/engine/simulation.hpp"

namespace granflow {
namespace {

/// First half kick and drift of every disk; zeroes the forces for their next sum. Returns
/// true if a disk has moved farther than sqrt(limit) from its list position (or is NaN).
/// Separate arrays (restrict) so the loop vectorises; built for AVX-512, AVX2 and the
/// baseline, the processor's best chosen at load time (element-wise products and sums
/// without contraction, -ffp-contract=off: the same bits in every width).
__attribute__((target_clones("avx512f", "avx2", "default"))) bool kick_drift(
    std::size_t n, double half, double dt, double limit, double* __restrict x, double* __restrict y,
    double* __restrict vx, double* __restrict vy, double* __restrict w, double* __restrict angle,
    double* __restrict fx, double* __restrict fy, double* __restrict tq,
    const double* __restrict im, const double* __restrict ii, const double* __restrict lx,
    const double* __restrict ly) {
  int stale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += half * fx[i] * im[i];
    vy[i] += half * fy[i] * im[i];
    w[i] += half * tq[i] * ii[i];
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    angle[i] += dt * w[i];
    fx[i] = 0.0;
    fy[i] = 0.0;
    tq[i] = 0.0;
    const double ex = x[i] - lx[i], ey = y[i] - ly[i];
    stale |= !(ex * ex + ey * ey <= limit);  // also true for NaN
  }
  return stale != 0;
}

/// Second half kick of every disk (built like kick_drift).
__attribute__((target_clones("avx512f", "avx2", "default"))) void kick(
    std::size_t n, double half, double* __restrict vx, double* __restrict vy, double* __restrict w,
    const double* __restrict fx, const double* __restrict fy, const double* __restrict tq,
    const double* __restrict im, const double* __restrict ii) {
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += half * fx[i] * im[i];
    vy[i] += half * fy[i] * im[i];
    w[i] += half * tq[i] * ii[i];
  }
}

}  // namespace

void Simulation::step() {
  const double dt = model_.dt, half = 0.5 * dt;
  drive_walls(dt);
  // Kick and drift, one loop for all disks: wall disks have zero inverse mass and move
  // with their imposed velocities. The forces are zeroed on the way for their next sum.
  const double limit = 0.25 * options_.skin * options_.skin;  // (skin / 2)^2
  const std::size_t n = p_.size();
  const bool stale =
      kick_drift(n, half, dt, limit, p_.x.data(), p_.y.data(), p_.vx.data(), p_.vy.data(),
                 p_.omega.data(), p_.angle.data(), fx_.data(), fy_.data(), torque_.data(),
                 inv_mass_.data(), inv_inertia_.data(), list_x_.data(), list_y_.data());
  if (pressure_control_ || gap_control_) cell_.wall_top += dt * walls_.top_vy;
  if (options_.reference) {
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.y[i]))
        fail("a disk has a non-finite position (NaN)");
  } else if (stale) {
    rebuild();  // reorders the arrays
  }
  compute_forces(dt, /*zeroed=*/true);
  kick(n, half, p_.vx.data(), p_.vy.data(), p_.omega.data(), fx_.data(), fy_.data(), torque_.data(),
       inv_mass_.data(), inv_inertia_.data());
  if (pressure_control_) kick_top_wall(half);
  time_ += dt;
  ++step_;
  if (record_) contacts_step_ = step_;
}

void Simulation::run(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) step();
}

}  // namespace granflow
