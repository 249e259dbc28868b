#pragma once
/// \file gas.hpp
/// The hard-disk gas in a periodic box: the start (any area fraction of the fluid) and the
/// measured run behind `granflow hard-gas` and `granflow bench eddm`.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/eddm/collision_rule.hpp"
#include "granflow/geometry/configuration.hpp"
#include "granflow/geometry/progress.hpp"

namespace granflow::eddm {

struct HardGasSpec {
  std::size_t count = 1024;       ///< N
  double packing_fraction = 0.5;  ///< area fraction phi
  DiameterDistribution diameters = DiameterDistribution::parse("mono", "diameters");
  CollisionModel model;          ///< of the measured run (equilibration is elastic)
  double temperature = 1.0;      ///< start temperature, in m_p d^2 gamma_w^2
  double equilibrate = 50.0;     ///< elastic collisions per disk before measuring
  std::uint64_t collisions = 0;  ///< collisions of the measured run (0: 100 per disk)
  std::size_t samples = 100;     ///< intervals of the measured run (the Z series)
  std::size_t blocks = 10;       ///< blocks for the standard errors
  std::uint64_t seed = 1;
  /// CSV file of collisions, time (both since the measured run began) and T ("" for none).
  std::string trace;
  std::uint64_t trace_every = 0;  ///< collisions between trace rows (0: N / 10)
  ProgressFn progress;

  /// Throws InputError naming the field of a value out of range (hard_gas_rules: with its
  /// command-line option), the collision model's included (collision_rules).
  void validate() const;
};

/// The validation table of HardGasSpec (field_rule.hpp): HardGasSpec::validate and
/// `granflow hard-gas` check against it.
const std::vector<FieldRule>& hard_gas_rules();

/// A periodic box of N disks at the area fraction, no overlaps: make_periodic_box (random
/// placement up to 0.45, a triangular lattice above), or, when the lattice cannot reach phi
/// (polydisperse disks), random placement at 0.45 and Lubachevsky-Stillinger growth
/// (growth.hpp). Velocities uniform in [-1, 1] per component from the configuration's random
/// stream, zero total momentum, scaled to the temperature. Throws InputError naming the
/// limit it hits (spec.validate() first).
Configuration make_hard_gas(const HardGasSpec& spec);

/// Validates the spec, equilibrates (elastic), then runs spec.collisions with spec.model and
/// returns the JSON of `granflow hard-gas`: Z {mean, sem} over blocks of the samples, Z_eos
/// (eos.hpp), with the moments of the drawn diameters (diameter_moments: <s>, <s^2>), collisions,
/// collisions_per_s, events_per_collision, collision_rate, time, T_initial, T_final, energy_drift,
/// momentum, max_overlap, tc_elastic_fraction, N, L, phi.
nlohmann::json run_hard_gas(const HardGasSpec& spec);

}  // namespace granflow::eddm
