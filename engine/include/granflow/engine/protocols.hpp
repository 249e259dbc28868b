#pragma once
/// \file protocols.hpp
/// The paper's building blocks on top of Simulation: preparation under an imposed wall
/// stress, and steady shear at constant volume with time-averaged measurements.
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "granflow/engine/material.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/packing.hpp"

namespace granflow {

/// Called now and then with the fraction of the run done (0..1).
using ProgressFn = std::function<void(double fraction)>;

/// Writes the material into a configuration's properties (keys `material.*`).
void store_material(const Material& m, Configuration& config);
/// The material stored in a configuration, or \a fallback's values for missing keys.
Material stored_material(const Configuration& config, const Material& fallback);
/// True if the configuration carries a stored stiffness.
bool has_stored_material(const Configuration& config);

/// Steady shear at constant volume with sampling.
struct ShearSpec {
  double strain = 10.0;         ///< total strain of the run, gamma_w t
  double discard = 2.0;         ///< strain discarded before averaging
  double sample_every = 0.02;   ///< strain between samples
  std::size_t bins = 0;         ///< y-bins of the profiles over H (0: about one per d)
  std::size_t blocks = 10;      ///< blocks for the standard errors
  std::string snapshots;        ///< LAMMPS dump file of snapshots ("" for none)
  double snapshot_every = 1.0;  ///< strain between snapshots
  ProgressFn progress;
};

/// Shears at the walls' current speed, returns the JSON document of `granflow shear`
/// (keys in docs/cli.md): walls.{P,tau,mu}, central.{P,tau,mu,phi,I,shear_rate},
/// global.{phi_G,I_G,Z,T}, profiles, steps, particle_steps_per_s, model, cell.
nlohmann::json run_shear(Simulation& sim, const ShearSpec& spec);

/// Preparation: compress under the imposed stress P_e on the top wall while shearing at
/// rate gamma_w (U_w follows H), then freeze the walls in y.
struct PrepareSpec {
  double pressure = 100.0;        ///< P_e, in m_p gamma_w^2
  double strain = 30.0;           ///< shear strain of the preparation
  double shear_rate = 1.0;        ///< gamma_w during preparation
  double wall_speed_limit = 2.0;  ///< cap on the compressing wall speed, in d gamma_w
  std::size_t blocks = 10;
  /// A target phi_G (0: none): after the compression under P_e the top wall moves, still
  /// shearing, at gap_speed to the gap where the area fraction between the wall faces is
  /// target_phi (re-aimed until within phi_tolerance; RunError if it cannot be reached).
  double target_phi = 0.0;
  double gap_speed = 0.02;      ///< in d gamma_w (0.1 % of H per strain at H = 18 d)
  double phi_tolerance = 2e-4;  ///< largest accepted |phi_G - target_phi|
  double settle_strain = 2.0;   ///< strain sheared at the target gap before re-measuring
  ProgressFn progress;
};
/// Runs the preparation; returns its JSON summary (H, phi_G, walls.P, walls.mu over the
/// last quarter, and the relative drift of H over the last half as a steadiness check;
/// with a target phi_G also the gap phase: target, reached phi_G, its strain).
nlohmann::json run_prepare(Simulation& sim, const PrepareSpec& spec);

/// The model's constants as JSON (kn, kt, restitution, damping, friction, zeta, gamma_n,
/// collision_time, dt).
nlohmann::json model_json(const ContactModel& model);

}  // namespace granflow
