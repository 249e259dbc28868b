#include "granflow/engine/damping.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <cmath>
#include <string>

#include "granflow/geometry/error.hpp"

namespace granflow {

// Dimensionless overlap x(tau) solves x'' + 2 zeta x' + x = 0, x(0) = 0, x'(0) = 1; the
// clipped force is proportional to x + 2 zeta x' and the contact ends at its first zero.
ClippedCollision clipped_collision(double zeta) {
  if (zeta <= 0.0) return {1.0, std::acos(-1.0)};
  if (zeta < 1.0) {
    const double wd = std::sqrt(1.0 - zeta * zeta);
    // First theta = wd tau in (0, pi) with (1 - 2 zeta^2) sin(theta) / wd + 2 zeta cos(theta) = 0.
    const double theta = std::atan2(2.0 * zeta * wd, 2.0 * zeta * zeta - 1.0);
    const double tau = theta / wd;
    const double velocity = std::exp(-zeta * tau) * (std::cos(theta) - zeta * std::sin(theta) / wd);
    return {-velocity, tau};
  }
  if (zeta == 1.0) return {std::exp(-2.0), 2.0};  // x = tau e^-tau, end at tau = 2
  const double q = std::sqrt(zeta * zeta - 1.0);
  const double s1 = -zeta + q, s2 = -zeta - q;
  const double tau = std::log((1.0 + 2.0 * zeta * s2) / (1.0 + 2.0 * zeta * s1)) / (s1 - s2);
  const double velocity = (s1 * std::exp(s1 * tau) - s2 * std::exp(s2 * tau)) / (s1 - s2);
  return {-velocity, tau};
}

namespace {
double restitution_residual(double zeta, void* target) {
  return clipped_collision(zeta).restitution - *static_cast<double*>(target);
}
}  // namespace

double damping_ratio_for_restitution(double e) {
  if (!(e > 0.0 && e <= 1.0))
    throw InputError("restitution must lie in (0, 1], got " + std::to_string(e));
  if (e == 1.0) return 0.0;
  // e(zeta) falls monotonically from 1 at zeta = 0; bracket, then Brent.
  double hi = 1.0;
  while (clipped_collision(hi).restitution > e) hi *= 2.0;
  gsl_function f{&restitution_residual, &e};
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &f, 0.0, hi);
  double zeta = 0.0;
  for (int iter = 0; iter < 200; ++iter) {
    gsl_root_fsolver_iterate(s);
    zeta = gsl_root_fsolver_root(s);
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0.0,
                               1e-14) == GSL_SUCCESS)
      break;
  }
  gsl_root_fsolver_free(s);
  return zeta;
}

}  // namespace granflow
