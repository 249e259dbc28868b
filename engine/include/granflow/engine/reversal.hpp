#pragma once
/// \file reversal.hpp
/// Shear-reversal cycles at constant volume: the wall velocities flip sign instantly, the
/// system relaxes for a half period, they flip again. Profiles are sampled at set times
/// after every reversal; both directions are reported with the shear stress taken along
/// the drive (units.hpp), so they fold together.
#include <cstddef>
#include <functional>
#include <vector>

#include "granflow/engine/measure.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/engine/simulation.hpp"

namespace granflow {

/// One sample after a reversal.
struct ReversalSample {
  std::size_t half = 0;        ///< index of the half period (counted over the whole run)
  double direction = 1.0;      ///< +1: top wall at +U_w after this reversal, -1: at -U_w
  std::size_t time_index = 0;  ///< index into ReversalSpec::times
  double time = 0.0;           ///< strain since the reversal (exact step time), in 1/gamma_w
  StripFields bins;            ///< profiles over the flowing region
  StripFields band;            ///< the central band |y - y_c| <= H/6
  /// The contact fabric (fabric.hpp) of every bin and of the band, from the contacts of the
  /// sampled step (contact_fabric: by branch-vector midpoint).
  std::vector<Fabric> bin_fabrics;
  Fabric band_fabric;
  WallStress walls;
};

struct ReversalSpec {
  double half_period = 20.0;   ///< strain between reversals
  std::size_t cycles = 1;      ///< two half periods each
  std::vector<double> times;   ///< sample times after each reversal, increasing, <= half_period
  std::size_t bins = 0;        ///< y-bins (0: about one per d)
  std::size_t first_half = 0;  ///< index of the first half period (for resumed runs)
  /// Receives every sample as it is taken.
  std::function<void(const ReversalSample&)> sample;
  /// Called after every completed cycle with the number of cycles done in this call.
  std::function<void(std::size_t cycles_done)> cycle_done;
  ProgressFn progress;

  /// Throws InputError naming the field of a value out of range (reversal_rules: with its
  /// manifest key).
  void validate() const;
  /// validate(), and that the last sample time, rounded to steps at shear rate \a rate and
  /// time step \a dt (sample_steps), lies within the half period, as run_reversals checks.
  void validate(double rate, double dt) const;
};

/// The validation table of ReversalSpec (field_rule.hpp): ReversalSpec::validate checks
/// against it, the manifest's half period, cycles, first sample time and bins take their
/// ranges from it.
const std::vector<FieldRule>& reversal_rules();

/// Runs the cycles from the simulation's current state (the walls must be moving;
/// spec.validate() first).
/// Sample times are rounded to whole steps (strictly increasing).
void run_reversals(Simulation& sim, const ReversalSpec& spec);

/// The step offsets of the sample times for a shear rate and time step.
std::vector<std::uint64_t> sample_steps(const std::vector<double>& times, double rate, double dt);

}  // namespace granflow
