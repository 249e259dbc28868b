#pragma once
// The force of one pair in contact, assembled from the contact law (contact_law.hpp) in
// one order of operations: the pair kernels (pair_kernel.cpp; the AVX2 loop does the same
// operations lane by lane) and the reference path (reference.cpp) both call it, so the two
// paths cannot drift apart.
#include <cmath>
#include <cstdint>

#include "granflow/engine/contact_law.hpp"

namespace granflow::kernel {

/// One pair in contact, on values only (no pointers, so nothing aliases the force arrays).
struct Contact {
  double fcx, fcy, torque_i, torque_j, xi;
  bool too_deep;
  double fn, ft, overlap;  // for a recorded contact
};

/// The constants of one force evaluation: stiffnesses, friction coefficient, eta_t / eta_n,
/// the overlap guard (a fraction of r_i + r_j) and the time step of the tangential spring.
struct Law {
  double kn, kt, friction, eta_t_ratio, guard, spring_dt;
};

/// The contact of disks i and j at the branch vector (dx, dy) = r_i - r_j with r2 = |.|^2,
/// reach = r_i + r_j, relative velocity (dvx, dvy), spins wi, wj and radii ri, rj, normal
/// damping eta and tangential spring xi (its new value is returned in the Contact).
inline Contact contact_force(double dx, double dy, double reach, double r2, double dvx, double dvy,
                             double wi, double ri, double wj, double rj, double eta, double xi,
                             const Law& c) {
  const double r = std::sqrt(r2);
  const double nx = dx / r, ny = dy / r;
  const double overlap = reach - r;
  const bool too_deep = overlap > c.guard * reach;
  const double vn = dvx * nx + dvy * ny;
  const double fn = contact::normal_force(overlap, vn, c.kn, eta);
  const double vt = contact::tangential_velocity(dvx, dvy, -ny, nx, wi, ri, wj, rj);
  const double ft =
      contact::tangential_force(xi, vt, fn, c.kt, c.eta_t_ratio * eta, c.friction, c.spring_dt);
  return {fn * nx - ft * ny,
          fn * ny + ft * nx,
          contact::torque_on(ri, ft),
          contact::torque_on(rj, ft),
          xi,
          too_deep,
          fn,
          ft,
          overlap};
}

/// Adds one contact's forces and torques to its two disks: fx, fy and tq are the force and
/// torque arrays. A macro rather than a function: inlined into the kernels, a function
/// with restrict parameters compiles to another schedule of their loops.
#define GRANFLOW_ADD_CONTACT(cf, i, j, fx, fy, tq) \
  do {                                             \
    (fx)[i] += (cf).fcx;                           \
    (fy)[i] += (cf).fcy;                           \
    (fx)[j] -= (cf).fcx;                           \
    (fy)[j] -= (cf).fcy;                           \
    (tq)[i] += (cf).torque_i;                      \
    (tq)[j] += (cf).torque_j;                      \
  } while (false)

}  // namespace granflow::kernel
