#pragma once
/// \file protocols.hpp
/// The paper's building blocks on top of Simulation: preparation under an imposed wall
/// stress, and steady shear at constant volume with time-averaged measurements.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/engine/material.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/field_rule.hpp"
#include "granflow/geometry/packing.hpp"
#include "granflow/geometry/progress.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/steady_sampler.hpp"

namespace granflow {

/// Writes the material into a configuration's properties (keys `material.*`).
void store_material(const Material& m, Configuration& config);
/// The material stored in a configuration, or \a fallback's values for missing keys.
Material stored_material(const Configuration& config, const Material& fallback);
/// True if the configuration carries a stored stiffness.
bool has_stored_material(const Configuration& config);

/// An independent replica's start: every flowing disk's velocity gets uniform noise of
/// relative size 1e-6 \a speed per component, drawn from \a seed (two draws per disk, in
/// disk order). Returns the generator after the draws.
Rng perturb_velocities(Configuration& config, std::uint64_t seed, double speed);

/// How far a steady shear has come: with the simulation's configuration at that moment,
/// enough to continue the run to the result an uninterrupted run gives, bit for bit (the
/// pipeline's steady task keeps it as its checkpoint).
struct ShearProgress {
  std::uint64_t steps_done = 0;   ///< time steps of the run taken
  SteadySeries series;            ///< the samples taken so far
  double stepping_seconds = 0.0;  ///< wall time spent stepping so far (timing only)
  std::uint64_t rebuilds = 0;     ///< neighbour-list builds so far (Simulation::rebuilds)
};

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
  /// Called between two time steps (never inside one, at most every 1000 steps) once
  /// checkpoint_seconds of wall time have passed since the run began or since the last
  /// call, with how far the run has come; the simulation's configuration is then the state
  /// to resume from. When it is called does not change the result.
  std::function<void(const ShearProgress&)> checkpoint;
  double checkpoint_seconds = 600.0;
  /// A run to continue (nullptr: a new one): the simulation is the configuration saved
  /// with it. InputError if it cannot be a point of this run, or with snapshots.
  const ShearProgress* resume = nullptr;

  /// Throws InputError naming the field of a value out of range (shear_rules: with its
  /// manifest key and command-line option).
  void validate() const;
  /// validate(), and that the run at shear rate \a rate and time step \a dt takes at least
  /// two samples after the discard (sample_count), as run_shear checks before it runs.
  void validate(double rate, double dt) const;
  /// The samples of the run at shear rate \a rate and time step \a dt: the steps that are
  /// multiples of the sampling interval, from the end of the discard to the end.
  std::uint64_t sample_count(double rate, double dt) const;
};

/// The validation table of ShearSpec (field_rule.hpp): ShearSpec::validate checks against
/// it, `granflow shear` and the manifest's steady strains and bins take their ranges from it.
/// Its rule wall_speed is the walls' speed U_w the run shears at (not a member of the spec).
const std::vector<FieldRule>& shear_rules();

/// Shears at the walls' current speed, returns the JSON document of `granflow shear`
/// (keys in docs/cli.md): walls.{P,tau,mu}, central.{P,tau,mu,phi,I,shear_rate},
/// global.{phi_G,I_G,Z,T}, profiles, steps, particle_steps_per_s, model, cell. Sampled by the
/// shared steady-shear sampler (geometry/steady_sampler.hpp: its clock counts time steps, the
/// schedule SampleSchedule::multiples of sample_count); walls, central, global and profiles
/// are its SteadyShearResult's one JSON form, with the inertial numbers and the central shear
/// rate of this engine added from the block means of the series.
nlohmann::json run_shear(Simulation& sim, const ShearSpec& spec);

/// How far one preparation run (run_prepare) has come: with the simulation's configuration
/// at that moment, enough to continue it to the result of an uninterrupted run, bit for bit.
/// Samples of phi_G averaged after each aim of a preparation's gap phase.
inline constexpr std::size_t kGapSamples = 32;

struct PrepareRunProgress {
  std::uint64_t steps_done = 0;                          ///< time steps of the compression taken
  std::vector<double> t, height, phi, wall_p, wall_tau;  ///< its samples so far
  double seconds = 0.0;  ///< wall time of the compression so far (timing only)
  // The gap phase (after the compression, with a target phi_G):
  bool gap = false;                       ///< the compression is over and the walls frozen in y
  int aims = 0;                           ///< aims of the gap phase completed
  double gap_strain = 0.0;                ///< strain of the aims completed
  double start_phi = 0.0, gap_phi = 0.0;  ///< phi_G at the start of the gap phase, and now
  bool aiming = false;  ///< inside an aim: its target wall position, steps and steps taken
  double aim_top = 0.0;
  std::uint64_t aim_steps = 0, aim_done = 0;
  double gap_sum = 0.0;       ///< the aim's phi_G samples so far, summed
  std::size_t gap_count = 0;  ///< and counted
};

/// How far prepare_wall_cell has come: the stage (the bulk run that bulk walls are cut
/// from, or the cell's own preparation) and that run's progress.
struct PrepareProgress {  // NOLINT(bugprone-exception-escape): json's noexcept move
  int stage = 1;          ///< 0: the bulk run (bulk walls only); 1: the cell
  nlohmann::json bulk;    ///< at stage 1 of bulk walls: the bulk run's summary (bulk_walls)
  PrepareRunProgress run;
};

/// PrepareProgress as text (JSON, every number as its exact text, NaN and infinities
/// included), and back: the same bits. InputError naming \a source and the key of a
/// malformed document.
std::string format_prepare_progress(const PrepareProgress& p);
PrepareProgress parse_prepare_progress(const std::string& text, const std::string& source);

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
                                ///< (phi_G: the mean of kGapSamples over its second half)
  ProgressFn progress;
  /// Called between two time steps (at most every 1000 steps) once checkpoint_seconds of
  /// wall time have passed since the run began or since the last call, with the simulation
  /// and how far the run has come: its configuration and the progress are the state to
  /// resume from. When it is called does not change the result.
  std::function<void(const Simulation&, const PrepareRunProgress&)> checkpoint;
  double checkpoint_seconds = 600.0;
  /// A run to continue (nullptr: a new one): the simulation is the configuration saved with
  /// it. InputError if it cannot be a point of this run.
  const PrepareRunProgress* resume = nullptr;

  /// Throws InputError naming the field of a value out of range (prepare_rules: with its
  /// manifest key and command-line option); the gap phase's fields only with a target.
  void validate() const;
};

/// The validation table of PrepareSpec (field_rule.hpp): PrepareSpec::validate checks
/// against it, `granflow prepare` and the manifest's P_e, phi_G and preparation keys take
/// their ranges from it.
const std::vector<FieldRule>& prepare_rules();
/// Runs the preparation (spec.validate() first); returns its JSON summary (H, phi_G, walls.P,
/// walls.mu over the last quarter, and the relative drift of H over the last half as a steadiness
/// check; with a target phi_G also the gap phase: target, reached phi_G, its strain).
nlohmann::json run_prepare(Simulation& sim, const PrepareSpec& spec);

/// Wall models of a preparation (docs/model.md): "deposit", a closed row of touching disks
/// on each face with a random deposit on it (make_wall_cell); "bulk", walls cut from a
/// sheared bulk packing (bulk_wall_start).
enum class WallModel { kDeposit, kBulk };
/// "deposit" or "bulk"; InputError naming \a key and the allowed values otherwise.
WallModel parse_wall_model(const std::string& text, const std::string& key);

/// Disks added per side to the bulk packing, in layers of height W + this margin (in d), so
/// that the cut layers lie this far from the old walls' layering.
constexpr double kBulkWallMargin = 3.0;

/// The number of disks of the bulk run that bulk walls are cut from (N plus the extra).
std::size_t bulk_wall_disks(const WallCellSpec& cell);

/// The start of a preparation with walls cut from a sheared bulk packing: a make_wall_cell
/// with extra disks (a layer of W + kBulkWallMargin at a packing fraction of 0.84 on each
/// side, more than the studies' densest), prepared under \a prep's P_e, strain and shear
/// rate (no target phi_G), then cut_walls to \a cell's N and W. The returned configuration
/// carries \a m and is ready for run_prepare; \a summary gets the bulk run's summary
/// (its N, H, phi_G, wall P) under "bulk_walls".
Configuration bulk_wall_start(const WallCellSpec& cell, const Material& m, const PrepareSpec& prep,
                              const SimulationOptions& options, nlohmann::json& summary);

/// A wall cell built with \a walls (make_wall_cell, or bulk_wall_start) and prepared by
/// run_prepare, as `granflow prepare`, the prepare task and the Python module do: the
/// material is stored in the configuration; with bulk walls the summary has `bulk_walls`
/// and \a prep's progress runs over the bulk run (first half) and the preparation.
struct PreparedCell {  // NOLINT(bugprone-exception-escape): json's noexcept move
  Configuration config;
  nlohmann::json summary;
};
/// With \a checkpoint, prep's checkpoints carry the stage (prep.checkpoint and prep.resume
/// are ignored); with \a resume (the progress and the configuration \a resume_state saved
/// with it) the preparation continues from there to the result an uninterrupted one gives.
PreparedCell prepare_wall_cell(
    const WallCellSpec& cell, const Material& m, PrepareSpec prep, WallModel walls,
    const SimulationOptions& options = {},
    const std::function<void(const Simulation&, const PrepareProgress&)>& checkpoint = {},
    const PrepareProgress* resume = nullptr, const Configuration* resume_state = nullptr);

/// The model's constants as JSON (kn, kt, restitution, damping, friction, zeta, gamma_n,
/// collision_time, dt).
nlohmann::json model_json(const ContactModel& model);

}  // namespace granflow
