#pragma once
/// \file sheared_cell.hpp
/// Steady shear of hard disks between the paper's rough walls at constant volume, measured
/// like the soft engine's run_shear (engine/protocols.hpp) so the two can be compared key by
/// key: wall stresses from the impulses on the walls, the stress tensor (kinetic from the
/// sampled velocities, collisional from the impulses resolved along the branch vectors) on
/// y-bins and in the central band, area fraction, velocity and temperature profiles, the
/// collision rate, the mean free time and the TC and sliding fractions.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "granflow/eddm/simulation.hpp"
#include "granflow/geometry/field_rule.hpp"
#include "granflow/geometry/json_reader.hpp"
#include "granflow/geometry/progress.hpp"
#include "granflow/geometry/steady_sampler.hpp"

namespace granflow::eddm {

/// Bins of the sheared-cell comparison: a multiple of 3 close to one per d (at least 6), so
/// the central band |y - y_c| <= H/6 is exactly the middle third of the bins.
std::size_t comparison_bins(const Cell& cell);

struct HardShearSpec {
  double strain = 20.0;        ///< measured strain gamma_w t (after nothing discarded)
  double sample_every = 0.05;  ///< strain between samples
  std::size_t bins = 0;        ///< y-bins over H (0: comparison_bins); a multiple of 3
  std::size_t blocks = 10;     ///< blocks for the standard errors
  ProgressFn progress;

  /// Throws InputError naming the field of a value out of range (hard_shear_rules), a
  /// sampling that leaves fewer than two samples, or bins not a multiple of 3.
  void validate() const;
};

/// The validation table of HardShearSpec (field_rule.hpp): HardShearSpec::validate checks
/// against it. The spec has no front end of its own: the cross-check fills it from its spec,
/// whose table (crosscheck.hpp) names the manifest keys and options, with the same ranges.
/// Its rule wall_speed is the walls' speed U_w the run shears at (not a member of the spec).
const std::vector<FieldRule>& hard_shear_rules();

/// What run_hard_shear measures: the steady-shear statistics of the shared sampler
/// (geometry/steady_sampler.hpp) and eddm's own. \a steady has walls.{P, tau, mu, tau_top,
/// tau_bottom} (tau_top/bottom: each wall's own drag, equal in steady state by momentum
/// balance), central.{P, tau, mu, phi} (the middle third of the bins), global.{phi_G, T,
/// sigma_xy_bulk (the strip-resolved -s sigma_xy averaged over the bins)}, profiles.{y, phi,
/// u, T, tau, P, tau_kinetic} (y relative to y_c). Each {mean, sem} over blocks of the samples;
/// stresses in m_p gamma_w^2, T in m_p d^2 gamma_w^2, times in 1/gamma_w.
struct HardShearResult {
  SteadyShearResult steady;
  MeanSem collision_rate;    ///< collisions of any kind per flowing disk per unit time, once each
  MeanSem mean_free_time;    ///< time between two collisions of one flowing disk
  MeanSem tc_fraction;       ///< share of collisions made elastic by the TC model
  MeanSem sliding_fraction;  ///< share in Walton's sliding branch
  std::uint64_t collisions = 0;
  double strain = 0.0;
  std::size_t samples = 0, bins = 0;
  double max_overlap = 0.0, wall_speed = 0.0, shear_rate = 0.0;
  std::size_t N = 0;  ///< the cell: flowing disks, length, flow height, wall thickness
  double L = 0.0, H = 0.0, W = 0.0;
};

/// Shears \a sim at its walls' current speed (walls of infinite mass at +-U_w, fixed in y)
/// for spec.strain from now on, sampled by the shared sampler every spec.sample_every (its
/// clock counts sampling intervals; nothing discarded: a caller discards by advancing first).
/// Throws InputError on a bad spec (naming the field: spec.validate()), RunError from the
/// engine's guards (the inelastic-collapse guard included).
HardShearResult hard_shear(Simulation& sim, const HardShearSpec& spec);

/// The JSON of a hard shear, with the keys of run_shear where they exist: to_json of the
/// steady result, then collision_rate, mean_free_time, tc_fraction, sliding_fraction,
/// collisions, strain, samples, bins, max_overlap, wall_speed, shear_rate, cell.{N, L, H, W}.
nlohmann::json to_json(const HardShearResult& r);
/// The inverse of to_json, strict (geometry/json_reader.hpp: a missing key, eddm's tau_top,
/// tau_bottom and sigma_xy_bulk included, is an InputError naming its JSON pointer; null
/// reads as NaN); keys beside those of to_json are ignored (a document may add its own, as
/// the cross-check's references do).
HardShearResult hard_shear_result_from_json(const JsonReader& j);

/// hard_shear as JSON (to_json): what the cross-check writes of its hard references.
nlohmann::json run_hard_shear(Simulation& sim, const HardShearSpec& spec);

}  // namespace granflow::eddm
