// The clipped spring-dashpot binary collision: closed forms against a direct numerical
// integration of the contact ODE (an independent, slow reference).
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/engine/damping.hpp"
#include "granflow/geometry/error.hpp"

using namespace granflow;

namespace {

// RK4 on x'' = -x - 2 zeta x' (omega_0 = 1, unit approach speed) until the clipped force
// x + 2 zeta x' first reaches zero; returns {restitution, duration}.
ClippedCollision integrate(double zeta) {
  double x = 0.0, v = 1.0, t = 0.0;
  const double h = 1e-5;
  auto acc = [zeta](double xx, double vv) { return -xx - 2.0 * zeta * vv; };
  for (;;) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double nx = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double nv = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    const double f0 = x + 2.0 * zeta * v, f1 = nx + 2.0 * zeta * nv;
    if (t > 0.0 && f0 > 0.0 && f1 <= 0.0) {
      const double s = f0 / (f0 - f1);  // linear interpolation to the zero of the force
      return {-(v + s * (nv - v)), t + s * h};
    }
    x = nx;
    v = nv;
    t += h;
  }
}

}  // namespace

TEST_CASE("clipped collision closed forms match a direct integration", "[damping]") {
  for (double zeta : {0.05, 0.2155, 0.5, 0.7071, 0.9, 1.0, 1.5, 3.0}) {
    const ClippedCollision exact = clipped_collision(zeta);
    const ClippedCollision numeric = integrate(zeta);
    INFO("zeta = " << zeta);
    CHECK(exact.restitution == Approx(numeric.restitution).epsilon(1e-6));
    CHECK(exact.duration == Approx(numeric.duration).epsilon(1e-6));
  }
}

TEST_CASE("the textbook damping ratio gives e = 0.55 for 0.5 once clipped", "[damping]") {
  // Textbook: e = exp(-pi zeta / sqrt(1 - zeta^2)) without the clip.
  const double e = 0.5, l = std::log(e);
  const double textbook_zeta = -l / std::sqrt(M_PI * M_PI + l * l);
  CHECK(clipped_collision(textbook_zeta).restitution == Approx(0.55).margin(0.005));
}

TEST_CASE("the calibrated damping ratio reproduces the requested restitution", "[damping]") {
  for (double e : {0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0}) {
    const double zeta = damping_ratio_for_restitution(e);
    CHECK(clipped_collision(zeta).restitution == Approx(e).epsilon(1e-12));
  }
  CHECK_THROWS_AS(damping_ratio_for_restitution(0.0), InputError);
  CHECK_THROWS_AS(damping_ratio_for_restitution(1.2), InputError);
}
