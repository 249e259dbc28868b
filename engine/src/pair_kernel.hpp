#pragma once
// The pair-force loop over the Verlet list, in three implementations that give the same
// bits: the plain scalar loop (one branch per pair on contact), a split loop (first the
// pairs in contact, branch-free; then their forces), and the split loop with the forces of
// four contacts at a time in AVX2 registers. Every contact's arithmetic is the same
// sequence of IEEE operations in all three (contact_force.hpp, which the reference path
// calls too; no FMA: -ffp-contract=off), and the forces are added to the disks in the
// order of the list in all three, so the sums are identical.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "contact_force.hpp"
#include "granflow/engine/simulation.hpp"

namespace granflow::kernel {

struct Pairs {
  const std::uint32_t* i;
  const std::uint32_t* j;
  const double* shift_x;
  const double* shift_y;
  const double* damping;  // eta_n of the pair
  double* xi;             // tangential spring, updated; 0 for a pair not in contact
  std::size_t count;
};

struct Disks {
  const double* x;
  const double* y;
  const double* vx;
  const double* vy;
  const double* w;
  const double* radius;
  double* fx;
  double* fy;
  double* torque;
};

/// Adds the contact forces and torques of every pair in contact; releases the spring of a
/// pair that is not. Returns true if an overlap exceeded guard x (r_i + r_j).
bool pair_forces_scalar(const Pairs& p, const Disks& d, const Law& law);

/// The scalar loop, every contact also appended to \a record (measurement steps).
bool pair_forces_recorded(const Pairs& p, const Disks& d, const Law& law,
                          std::vector<ContactRecord>& record);

/// The same in two passes; \a touching has room for p.count indices.
bool pair_forces_split(const Pairs& p, const Disks& d, const Law& law, std::uint32_t* touching);

/// The split loop with the forces in AVX2; call only when avx2_available().
bool pair_forces_avx2(const Pairs& p, const Disks& d, const Law& law, std::uint32_t* touching);

/// Whether this processor runs AVX2 (and the binary was built for x86-64).
bool avx2_available();

}  // namespace granflow::kernel
