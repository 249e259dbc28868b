#pragma once
/// \file units.hpp
/// Units and conventions of granflow, written once (docs/units.md repeats them for users).
///
/// Units
///   - length: the mean grain diameter d = 1;
///   - mass: the mean grain mass m_p = 1 (mass proportional to area, so the material
///     density is rho = m_p / (pi/4 <D^2>), rho = 1 / (pi/4 * 13/12) for diameters
///     uniform in [0.5 d, 1.5 d]);
///   - time: 1 / gamma_w, the inverse of the imposed wall shear rate |gamma_w| = 2 U_w / H,
///     so a time in a report is the strain since the reference instant;
///   - in 2D a force is in m_p d gamma_w^2, a stress (pressure) is force per length,
///     m_p gamma_w^2, and a stiffness k_n is in m_p gamma_w^2 (force per overlap length).
///
/// Coordinates
///   - x is periodic with period L, positions are kept in [0, L) after each neighbour-list
///     rebuild and may drift by less than the skin in between; pair separations always
///     use the minimum image.
///   - y is either bounded by two rough walls or periodic (gas tests). With walls the
///     bottom wall's layer is [y_b - W, y_b], the top wall's [y_t, y_t + W], and the
///     flowing region of height H = y_t - y_b lies between them; its centre is
///     y_c = (y_b + y_t) / 2. Reports use y - y_c.
///   - angles and angular velocities are counter-clockwise positive.
///
/// Stress
///   - sigma is the granular-mechanics (compression-positive) stress tensor:
///       sigma_ab = (1/A) [ sum_i m_i v'_ia v'_ib + sum_contacts f_a l_b ],
///     f the force on grain i from grain j, l = r_i - r_j the branch vector (minimum
///     image), v' the velocity relative to the local mean flow. sigma_yy > 0 under load.
///   - pressure P = sigma_yy. With the walls sliding in direction s = +1 (top wall at +U_w,
///     bottom at -U_w, du/dy > 0) sigma_xy < 0; granflow reports the shear stress along
///     the drive, tau = -s sigma_xy, so that mu = tau / P > 0 in both shear directions and
///     the two reversal directions fold together (u and sigma_xy change sign).
///   - wall stresses: P_wall = force of the grains on the wall along the wall's outward
///     normal, per length L; tau_wall = the grains' drag on the wall against its motion,
///     per length L. Both are averaged over the two walls.
///   - inertial number I = gamma d / sqrt(P / rho); global I_G = 2 U_w d / (H sqrt(P_wall / rho)).
///   - granular temperature T = m |v'|^2 / 2 per grain (2 degrees of freedom, k_B = 1),
///     in m_p d^2 gamma_w^2.
namespace granflow {

/// pi, to the last bit of a double.
inline constexpr double kPi = 3.14159265358979323846;

/// The mean grain diameter, the unit of length.
inline constexpr double kMeanDiameter = 1.0;

/// Which rigid body a disk belongs to. Stored as one byte per disk.
enum class Body : unsigned char {
  kFlowing = 0,     ///< integrated freely
  kBottomWall = 1,  ///< moves rigidly with the bottom wall
  kTopWall = 2,     ///< moves rigidly with the top wall
};

}  // namespace granflow
