#pragma once
/// \file collision_rule.hpp
/// What happens at contact: the impulse of a binary collision of hard disks. Elastic,
/// inelastic (normal restitution e_n), rough (Walton's rule with friction mu_p and tangential
/// restitution beta_0), and the TC model against inelastic collapse.
#include <string>
#include <vector>

#include "granflow/geometry/field_rule.hpp"

namespace granflow::eddm {

/// The collision model, what the user sets.
struct CollisionModel {
  double restitution = 1.0;  ///< e_n in [0, 1]: normal relative speed out / in (1: elastic)
  double friction = 0.0;     ///< mu_p >= 0, Coulomb coefficient of Walton's rule (0: smooth)
  /// beta_0 in [-1, 1]: tangential restitution of a sticking collision (-1: smooth, +1: perfectly
  /// rough, the tangential contact velocity reversed).
  double tangential_restitution = -1.0;
  /// t_c of the TC model (Luding & McNamara, Granular Matter 1, 113 (1998)), in 1/gamma_w: a
  /// collision of a flowing disk within t_c of its previous collision is elastic in the
  /// normal direction (e_n -> 1). 0: off. Match the soft engine's contact duration with
  /// ContactModel::collision_time.
  ///
  /// The tangential part keeps Walton's rule with the same mu_p and beta_0. Luding & McNamara
  /// set the (normal) restitution to 1 for smooth particles; their argument is the soft
  /// contact: a disk that collides again within the contact duration is in overlapping
  /// contacts whose normal dissipation does not add up per collision. Nothing in that
  /// argument removes the tangential spring and the Coulomb cap of the soft contact, which a
  /// soft disk in an enduring contact still feels (k_t and mu_p F_n). So the soft engine's
  /// limit asks to keep the tangential impulse: sticking J_t for g_t' = -beta_0 g_t, or the
  /// Coulomb-limited mu_p J_n, J_n now from e_n = 1. A TC collision then dissipates energy
  /// only through its tangential part (none when mu_p = 0 or |beta_0| = 1). An earlier eddm
  /// made TC collisions smooth as well, which removed friction from every TC collision
  /// (29-50 % of the sheared cell's collisions at mu_p = 0.4; docs/crosscheck.md).
  double tc = 0.0;
  /// Whether a TC collision keeps Walton's tangential impulse (above; the default) or is
  /// smooth as well (false: the earlier rule, energy-conserving). A TC collision that keeps
  /// its friction still dissipates, so TC no longer bounds the dissipation rate: the sheared
  /// cell at phi_G = 0.72, mu_p = 0.4, e_n = 0.5 collapses with it (docs/crosscheck.md).
  bool tc_friction = true;

  /// Throws InputError naming the field of a value out of range (collision_rules: with its
  /// command-line option).
  void validate() const;
  /// True if every collision conserves energy: e_n = 1 and no tangential impulse (smooth).
  bool elastic() const {
    return restitution == 1.0 && (friction == 0.0 || tangential_restitution == -1.0);
  }
};

/// The validation table of CollisionModel (field_rule.hpp): CollisionModel::validate and
/// `granflow hard-gas` check against it (the cross-check's materials have their own table).
const std::vector<FieldRule>& collision_rules();

/// The pair at the instant of contact, as the rule needs it. n = (r_i - r_j) / |r_i - r_j|
/// points from j to i; t = (-n_y, n_x). Velocities of the contact points include the spins:
/// g = v_i - v_j - (r_i omega_i + r_j omega_j) t.
struct ContactKinematics {
  double gn = 0.0;  ///< g.n (< 0: approaching), in d gamma_w
  double gt = 0.0;  ///< g.t, in d gamma_w
  /// Rate at which the contact distance grows (Lubachevsky-Stillinger growth; else 0), in d
  /// gamma_w.
  double surface_rate = 0.0;
  double inv_mass = 0.0;  ///< 1/m_i + 1/m_j (a wall disk counts 0), in 1/m_p
  /// r_i^2 / I_i + r_j^2 / I_j (0 for walls); 2/m per disk as I = m r^2/2 (q = 1/2, not the
  /// sphere's 2/5), in 1/m_p.
  double inv_rotation = 0.0;
};

/// The impulse on disk i (disk j gets the opposite), in m_p d gamma_w.
struct Impulse {
  double normal = 0.0;      ///< along n, >= 0
  double tangential = 0.0;  ///< along t
  bool sliding = false;     ///< Walton's rule took the Coulomb (sliding) branch
};

/// The impulse of a collision with normal restitution \a e, friction \a mu and sticking
/// tangential restitution \a beta0 (Walton, in "Particulate two-phase flow", ed. Roco (1993);
/// Foerster et al., Phys. Fluids 6, 1108 (1994)):
///   J_n = -(1 + e) (g_n - surface_rate) / inv_mass, so that g_n' - rate = -e (g_n - rate);
///   sticking: J_t = -(1 + beta0) g_t / (inv_mass + inv_rotation), so that g_t' = -beta0 g_t;
///   sliding when mu J_n < |sticking J_t|: J_t = -mu J_n sign(g_t).
/// Equivalently the effective tangential restitution is min(beta0, -1 + mu (1 + e)
/// (1 + 1/q) |g_n / g_t|) for like disks. No impulse when the pair is not approaching.
Impulse collision_impulse(const ContactKinematics& k, double e, double mu, double beta0);

}  // namespace granflow::eddm
