#pragma once

namespace granflow {

/// Binary collision of the clipped linear spring-dashpot (force k delta + eta d(delta)/dt,
/// never attractive) in units of the undamped frequency omega_0 = sqrt(k / m_eff), for a
/// damping ratio zeta = eta / (2 sqrt(k m_eff)). Closed forms for the under-, critically
/// and over-damped cases: the contact ends when the clipped force first reaches zero,
/// which happens while the grains still overlap (Schwager & Poeschel, Phys. Rev. E 78,
/// 051304 (2008): the textbook e = exp(-pi zeta / sqrt(1 - zeta^2)) ignores the clip).
struct ClippedCollision {
  double restitution;  ///< e_n, ratio of separation to approach speed
  double duration;     ///< contact duration, in 1 / omega_0
};
ClippedCollision clipped_collision(double zeta);

/// The damping ratio that gives restitution \a e in (0, 1] with the clip, found by a GSL
/// Brent root search to 1e-14. Throws InputError outside (0, 1].
double damping_ratio_for_restitution(double e);

}  // namespace granflow
