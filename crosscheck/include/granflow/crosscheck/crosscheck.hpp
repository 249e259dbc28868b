#pragma once
/// \file crosscheck.hpp
/// The stiff-limit check of the soft engine against the hard-disk engine, in three parts
/// (docs/crosscheck.md). In every part the soft engine runs at a ladder of stiffness numbers
/// from the very configuration eddm runs from:
///  1. an elastic frictionless gas in a periodic box at phi = 0.5 and 0.65: S = k_n d^2/(kT),
///     soft Z(S) -> hard Z with a leading correction in S^(-1/2) (run_crosscheck);
///  2. the paper's sheared cell (rough walls at +-U_w, periodic x, constant volume, e_n = 0.5)
///     where collisions are binary (phi_G ~ 0.72), frictionless and with mu_p = 0.4 (Walton's
///     rule, beta_0 = matched_tangential_restitution): S = k_n / (P d) with P the hard-disk
///     wall pressure; wall P, mu, T and profiles, soft at each S vs eddm;
///  3. the same towards the paper's densities (phi_G ~ 0.78-0.80), with the indicators of
///     where the hard limit stops applying: the soft coordination number, the soft contact
///     duration over the hard mean free time, eddm's TC fraction.
/// Parts run separately (run_crosscheck_part, e.g. as parallel tasks); any set of their
/// results makes one report (crosscheck_markdown of a parts array) and one conclusion
/// (crosscheck_conclusion: the smallest S at which wall P and mu agree within 1 %).
///
/// The common start of parts 2 and 3 (same disks, walls and cell for both engines):
/// grow_wall_cell (growth.hpp) builds the walled cell at the target phi_G without overlaps
/// (random placement of shrunk disks, Lubachevsky-Stillinger growth back to the drawn
/// diameters at fixed H); eddm then shears it at gamma_w = 1 (walls at +-U_w = +-H/2, fixed
/// in y) with the part's collision model for `equilibrate` strain; that synchronized hard
/// configuration is where both engines start. The soft engine discards `discard` strain (its
/// overlaps build up within a few collision times) and both measure `strain`.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/geometry/diameters.hpp"
#include "granflow/geometry/field_rule.hpp"
#include "granflow/geometry/progress.hpp"

namespace granflow::crosscheck {

struct CrosscheckSpec {
  std::size_t count = 400;                                      ///< N per box
  std::vector<double> packing_fractions{0.5, 0.65};             ///< one part per area fraction
  std::vector<double> stiffness{1e3, 3e3, 1e4, 3e4, 1e5, 3e5};  ///< S = k_n d^2 / (k T)
  DiameterDistribution diameters = DiameterDistribution::parse("mono", "diameters");
  double equilibrate = 50.0;        ///< eddm collisions per disk before the common start
  double hard_collisions = 2000.0;  ///< eddm collisions per disk measured
  /// Soft run per stiffness, in d sqrt(m_p / kT) (T = 1: in 1/gamma_w).
  double duration = 100.0;
  std::size_t samples = 400;  ///< eddm intervals (the soft engine samples once per t_c)
  std::size_t blocks = 10;
  std::uint64_t seed = 1;
  ProgressFn progress;
};

/// Runs every part; JSON: parts[] of {phi, N, Z_hard {mean, sem}, Z_eos, ladder[] of {S, kn,
/// dt, steps, Z {mean, sem}, T, mean_overlap, max_overlap}, fit {Z_inf, Z_inf_sem, a, a_sem,
/// b, b_sem, chi2_per_dof, deviation_sigma}, exponent {value, sem, points}}. The fit is
/// weighted least squares Z = Z_inf + a S^(-1/2) + b S^(-1) (GSL), a the leading correction;
/// `exponent` is the slope of log|Z(S) - Z_hard| against log S over the rungs resolved from
/// Z_hard (-1/2 expected as S grows); deviation_sigma = (Z_inf - Z_hard) / combined sem.
nlohmann::json run_crosscheck(const CrosscheckSpec& spec);

/// The report of run_crosscheck as a Markdown document (one table per part, the fits).
std::string crosscheck_markdown(const nlohmann::json& result);

/// Walton's sticking tangential restitution beta_0 that matches the soft contact of
/// engine/contact_law.hpp (linear springs k_n, k_t = kt_ratio k_n, normal damping for e_n
/// with the clip, no tangential damping), dimensionless:
///   beta_0 = -cos(omega_t t_c),  omega_t / omega_n = sqrt(kt_ratio (1 + 1/q)),  q = 1/2,
/// t_c the clipped collision's force-carrying duration (damping.hpp) in 1/omega_n. While a
/// contact sticks, the tangential contact velocity g_t is an undamped oscillator of frequency
/// omega_t (the spring k_t acting on the reduced mass, the rotations adding 1/q = 2 per disk
/// since r^2 / I = 2 / m for a disk), started at g_t0 with the spring relaxed: g_t(t) =
/// g_t0 cos(omega_t t). The tangential force ends with the normal one (Coulomb limit mu_p F_n
/// -> 0), so g_t' = g_t0 cos(omega_t t_c) = -beta_0 g_t0. The ratio omega_t / omega_n is the
/// same for every pair (both the reduced mass and the rotational term scale with 1/m), and
/// with the `restitution` damping convention so is t_c omega_n: one beta_0 for all pairs and
/// the walls. For k_t / k_n = 0.5 and e_n = 0.5: 0.983 (0.761 for e_n = 1); the soft
/// engine's own nearly head-on collision gives 0.996 (0.776), its Coulomb cap freezing g_t
/// near its extreme as F_n -> 0 at the end of the contact (tests/test_eddm_stiff_limit.cpp).
double matched_tangential_restitution(double kt_ratio, double restitution);

/// Parts 2 and 3: the sheared cell.
struct ShearedCrosscheckSpec {
  std::size_t count = 400;         ///< N, flowing disks (the paper's H1 cell: 800 with L = 45)
  double length = 22.5;            ///< L, in d (H follows from N, L and phi_G: ~21 d at 0.72)
  double wall_thickness = 1.5;     ///< W, in d
  DiameterDistribution diameters;  ///< flowing and wall disks (uniform in [0.5 d, 1.5 d])
  /// Target global area fractions phi_G, one case each with every friction (empty: the
  /// part's default, part 2 {0.72}, part 3 {0.78, 0.79}; growth stalls at 0.8).
  std::vector<double> packing_fractions;
  double restitution = 0.5;                 ///< e_n of both engines (the paper's material)
  std::vector<double> frictions{0.0, 0.4};  ///< mu_p of both engines, one case each
  double kt_ratio = 0.5;                    ///< soft k_t / k_n
  /// Walton's beta_0 when mu_p > 0 (NaN: matched_tangential_restitution(kt_ratio, e_n)).
  double tangential_restitution = std::numeric_limits<double>::quiet_NaN();
  /// The ladder of S = k_n / (P d), P the hard-disk wall pressure of the case.
  std::vector<double> stiffness{1e2, 1e3, 1e4, 1e5, 1e6};
  /// eddm's TC duration is the soft mean-pair collision time at this S (0: the largest S of
  /// the ladder), so eddm is the limit the ladder approaches.
  double tc_stiffness = 0.0;
  /// Besides that single reference, run eddm once per rung with t_c = that rung's soft
  /// mean-pair collision time (k_n = S P, P the single reference's wall P) and compare each
  /// rung with the run at its own t_c (Luding's matching): the hard "limit" of this material
  /// moves with t_c, so each rung has its own. Off: every rung against the single reference.
  bool match_tc_per_rung = true;
  /// eddm's TC collisions keep Walton's friction (CollisionModel::tc_friction; false: they
  /// are smooth, the earlier rule). A hard reference that collapses is recorded as such.
  bool tc_friction = true;
  /// eddm strain under shear from the grown cell to the start (the velocity profile needs
  /// tens of strain to settle; shorter leaves a sigma_xy(y) that is not flat)
  double equilibrate = 50.0;
  double strain = 80.0;        ///< measured strain, both engines (sem of P, mu ~ 1 %)
  double discard = 2.0;        ///< soft: strain run from the common start before measuring
  double sample_every = 0.05;  ///< strain between samples, both engines
  std::size_t blocks = 10;     ///< blocks for the standard errors
  /// eddm's inelastic-collapse guard, collisions per flowing disk per unit time (Options).
  double max_collision_rate = 1e6;
  std::uint64_t seed = 1;  ///< of the cell (walls, diameters, placement, velocities)
  ProgressFn progress;
};

/// The validation tables (field_rule.hpp) of CrosscheckSpec (part 1) and
/// ShearedCrosscheckSpec (parts 2 and 3): every run checks its spec against them, and the
/// manifest's /crosscheck/gas and /crosscheck/cell keys take their ranges from them.
const std::vector<FieldRule>& gas_crosscheck_rules();
const std::vector<FieldRule>& sheared_crosscheck_rules();

/// Runs one part: 1 (the gas of \a gas; the JSON of run_crosscheck under "gas"), 2 or 3
/// (the sheared cell of \a cell: to_json of the typed CellPart, cell_result.hpp, which the
/// Markdown and the conclusion read back). JSON: {part, title, ...}; parts 2 and 3 have spec (the
/// parameters, beta_0 and t_c used) and cases[] of {phi_target, friction, start {phi_G, H,
/// N, L}, tc, hard (run_hard_shear's JSON, sheared_cell.hpp: the single reference at the
/// largest rung's t_c), ladder[] of {S, kn, dt, collision_time, steps, walls {P, tau, mu},
/// central {P, tau, mu, phi}, global {phi_G, T, Z}, contact_duration, overlap {mean, max},
/// reference ("own_tc": against the rung's own eddm run, "single": against `hard`), errors {P,
/// mu, T, mu_c} (relative to the reference), errors_sem {same}, profile_deviation {phi (max
/// |dphi|), u (max |du| / U_w), T (rms relative)}, indicators {Z, contact_over_free_time,
/// collision_time_over_free_time}, agrees (|err P|, |err mu| <= 1 %), agrees_2sem (each
/// |err| <= 1 % + 2 sem), errors_single, errors_sem_single, agrees_single (against `hard`)}
/// and, with match_tc_per_rung, hard_rung {tc, tc_stiffness, discard, collapsed, message or
/// run_hard_shear's JSON} (eddm from the common start at the rung's t_c, discarding the soft
/// engine's `discard` strain, then measuring `strain`; a reference that trips the rate guard
/// at 20 times `hard`'s collision rate, heating without bound or collapsing, is `collapsed`
/// and leaves the rung compared with `hard` and never agreeing). A case whose single
/// reference collapses has hard {collapsed, message} and an empty ladder.
/// Throws InputError naming the field of a bad value (the rules above: its manifest key and
/// option too) or a part outside 1..3.
nlohmann::json run_crosscheck_part(int part, const CrosscheckSpec& gas,
                                   const ShearedCrosscheckSpec& cell);

/// The Markdown report of any set of part results (a JSON array of run_crosscheck_part's
/// results, in any order): one section per part, a table per case, then the conclusion line.
/// Parts 2 and 3 are read into their types first (cell_part_from_json): a damaged part is an
/// InputError naming the key ("crosscheck parts: /0/cases/1/hard/message is missing").
std::string crosscheck_markdown_parts(const nlohmann::json& parts);

/// The conclusion of any set of part results: per case of parts 2 and 3 the smallest S of
/// the ladder from which on (that rung and every stiffer one) both the wall pressure and the
/// wall mu agree with the rung's reference (its own t_c where run) within 1 % (null when none
/// does): `stiffness` by the point estimates (|err| <= 1 %), `stiffness_2sem` with the
/// standard errors (|err| <= 1 % + 2 sem: 1 % not excluded at two standard errors),
/// `stiffness_single` by the point estimates against the single reference; the top-level
/// ones the largest of these over the part-2 cases (the binary-collision regime where the
/// hard limit is the reference; part-3 cases only if no part 2 was run), null if any of them
/// never agrees. A case that never agrees names what prevents it (the stiffest rung's errors,
/// the TC fraction, a collapsed reference). JSON {stiffness, stiffness_2sem,
/// stiffness_single, tolerance, cases[] {part, phi_target, phi_G, friction, stiffness,
/// stiffness_2sem, stiffness_single, tc_fraction, hard_P_shift_tc_over_10, reference},
/// part1[] {phi, stiffness (Z within 1 %)}, text}; text is the one conclusion line. Reads the
/// parts like crosscheck_markdown_parts.
nlohmann::json crosscheck_conclusion(const nlohmann::json& parts);

}  // namespace granflow::crosscheck
