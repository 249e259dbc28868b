#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

#include "granflow/engine/material.hpp"
#include "granflow/geometry/configuration.hpp"
#include "granflow/geometry/neighbour_grid.hpp"

namespace granflow {

/// Settings of the contact search and the guards.
struct SimulationOptions {
  double skin = 0.3;         ///< Verlet skin, in d: lists hold pairs closer than r_i + r_j + skin
  double max_overlap = 0.1;  ///< guard: an overlap above this fraction of r_i + r_j stops the run
  /// The plain reference path: every pair tested at every step, contact history in a map
  /// keyed by the pair. Slow and obviously correct; the tests compare the fast path with it.
  bool reference = false;
  /// The pair-force loop of the fast path; all give the same bits (engine/src/pair_kernel.hpp):
  /// kScalar one branch per pair, kSplit the pairs in contact first then their forces,
  /// kAvx2 the split loop four contacts at a time (refused on a processor without AVX2),
  /// kAuto the faster of the scalar loop and its AVX2 form (where the processor has AVX2),
  /// measured on the run's own steps from its start, after 1, 2, 4, ... and then every 64
  /// list rebuilds (the same bits either way, so the choice changes no result; on an AMD
  /// EPYC of Zen 2/3 the scalar loop won, on a Zen 5 one the AVX2 form: bench/README.md).
  enum class PairKernel { kAuto, kScalar, kSplit, kAvx2 };
  PairKernel pair_kernel = PairKernel::kAuto;
};

/// "auto" | "scalar" | "split" | "avx2"; an InputError naming \a key and the allowed values
/// otherwise.
SimulationOptions::PairKernel parse_pair_kernel(const std::string& text,
                                                const std::string& key = "--kernel");

/// Whether the AVX2 pair kernel runs on this processor (and this build).
bool avx2_available();

/// One contact of the last force evaluation (recorded on request, for measurements and tests).
struct ContactRecord {
  std::uint32_t i = 0, j = 0;  ///< internal indices; i has the lower id
  double lx = 0.0, ly = 0.0;   ///< branch vector r_i - r_j (minimum image), in d
  double fx = 0.0, fy = 0.0;   ///< force on i from j, in m_p d gamma_w^2
  double fn = 0.0;             ///< normal force (>= 0), in m_p d gamma_w^2
  double ft = 0.0;             ///< tangential force along t = (-n_y, n_x), same unit
  double overlap = 0.0;        ///< r_i + r_j - |r_ij|, in d
  double xi = 0.0;             ///< tangential spring after this step, in d
};

/// The soft-contact DEM engine: a live simulation bound to a configuration and a contact
/// model. Velocity Verlet (kick-drift-kick, forces from half-step velocities as in LAMMPS
/// fix nve/sphere); Verlet lists on a cell grid with a displacement-triggered rebuild that
/// also reorders the disks by grid cell; contact history keyed by the pair of disk ids.
class Simulation {
 public:
  Simulation(Configuration config, const ContactModel& model,
             const SimulationOptions& options = {});

  /// Top wall at +top_vx, bottom wall at -top_vx (in d gamma_w); a reversal is a sign flip.
  void set_wall_speed(double top_vx);
  /// Imposes the normal stress P_e (in m_p gamma_w^2) on the top wall, which then moves in y
  /// as one body of the mass of its disks, its speed capped at \a speed_limit (in d gamma_w;
  /// the cap keeps a loose packing from being slammed during compression and is inactive
  /// once the wall has settled); disabled: the top wall is fixed in y.
  void set_pressure_control(bool enabled, double pressure = 0.0, double speed_limit = 1e300);
  /// Moves the top wall in y at \a speed (in d gamma_w) until its inner face is at
  /// \a wall_top (in d), then holds it there; excludes pressure control. Disabled: fixed.
  void set_gap_control(bool enabled, double wall_top = 0.0, double speed = 0.0);
  /// Keeps U_w = shear_rate H / 2 while H changes (0: off), shear_rate in gamma_w.
  void set_shear_rate_follow(double shear_rate);
  /// A body force per unit mass on the flowing disks, in d gamma_w^2 (off by default).
  void set_gravity(double gx, double gy);

  /// Advances one time step. Throws RunError naming the cause and the step.
  void step();
  void run(std::uint64_t steps);

  const Particles& particles() const { return p_; }
  const Cell& cell() const { return cell_; }
  const WallState& walls() const { return walls_; }
  const ContactModel& model() const { return model_; }
  double time() const { return time_; }
  double dt() const { return model_.dt; }
  /// Material density of the grains, in m_p / d^2.
  double density() const { return density_; }
  std::uint64_t steps() const { return step_; }
  std::uint64_t rebuilds() const { return rebuilds_; }
  /// How often kAuto measured the kernels so far (0 for a fixed kernel, or without AVX2).
  std::uint64_t kernel_choices() const { return kernel_choices_; }
  std::size_t flowing_count() const { return flowing_; }
  /// The full restartable state: loading it gives a simulation that continues bit-identically.
  Configuration configuration() const;
  /// Contact histories (nonzero springs), sorted by (lo, hi).
  std::vector<ContactHistory> history() const;

  /// While on, every force evaluation records its contacts (for measurements).
  void record_contacts(bool on) { record_ = on; }
  const std::vector<ContactRecord>& contacts() const { return contacts_; }
  /// Step at which contacts() was recorded (or UINT64_MAX if never).
  std::uint64_t contacts_step() const { return contacts_step_; }

  /// Translational + rotational kinetic energy of the flowing disks, in m_p d^2 gamma_w^2.
  double kinetic_energy() const;
  /// Elastic energy in the normal and tangential springs (needs recorded contacts).
  double elastic_energy() const;

 private:
  void rebuild();
  /// Wraps, reorders by grid cell and builds the list; \a old_history sorted by pair.
  void rebuild_with(const std::vector<ContactHistory>& old_history);
  void build_pair_list(const std::vector<double>& xs, const std::vector<double>& ys,
                       const std::vector<ContactHistory>& old_history);
  void collect_history(std::vector<ContactHistory>& out) const;
  void reorder(const std::vector<std::uint32_t>& order);
  void compute_forces(double spring_dt, bool zeroed = false);
  void pair_loop(double spring_dt);
  void compute_forces_reference(double spring_dt);
  [[noreturn]] void name_too_deep_pair() const;
  void sum_wall_forces();
  void apply_wall_velocities();
  /// The walls' velocities for a step, before its drift: the shear-rate follow, the first
  /// half kick of a pressure-controlled top wall, the steering towards a target gap.
  void drive_walls(double dt);
  void kick_top_wall(double half_dt);
  void index_walls();
  SimulationOptions::PairKernel trial_kernel();
  void end_trial_block(double seconds);
  double reduced_mass(std::uint32_t i, std::uint32_t j) const;
  [[noreturn]] void fail(const std::string& cause) const;

  Cell cell_;
  DiameterDistribution diameters_;
  double density_;
  Particles p_;
  WallState walls_;
  ContactModel model_;
  SimulationOptions options_;
  SimulationOptions::PairKernel kernel_ = SimulationOptions::PairKernel::kSplit;  // resolved
  // kAuto with AVX2: from the rebuild count next_choice_ on, the candidates take turns
  // over kTrialRounds x 2 blocks of kTrialSteps force evaluations, timed; the faster runs
  // until the next measurement, 1, 2, 4, ... and at most kChoiceEveryRebuilds rebuilds later.
  static constexpr std::uint64_t kTrialSteps = 16, kTrialRounds = 3, kChoiceEveryRebuilds = 64;
  bool measure_kernel_ = false;
  std::uint64_t next_choice_ = 0, choice_interval_ = 1;  // 1, 2, 4, ... 64 rebuilds apart
  std::uint64_t trial_ = 0;  // force evaluations of the measurement so far
  double trial_seconds_ = 0.0, trial_best_[2] = {1e300, 1e300};
  std::uint64_t kernel_choices_ = 0;
  double time_ = 0.0;
  std::uint64_t step_ = 0;
  std::string rng_state_;
  std::vector<std::pair<std::string, std::string>> properties_;
  std::size_t flowing_ = 0;

  std::vector<double> fx_, fy_, torque_, inv_mass_, inv_inertia_;
  std::vector<std::uint32_t> bottom_, top_;  // indices of the wall disks
  double top_mass_ = 0.0;

  // Drive
  bool pressure_control_ = false;
  bool gap_control_ = false;
  double gap_target_ = 0.0, gap_speed_ = 0.0;
  double pressure_ = 0.0;
  double wall_speed_limit_ = 1e300;
  double follow_rate_ = 0.0;
  double gravity_x_ = 0.0, gravity_y_ = 0.0;

  // Verlet list: one entry per pair, oriented so that id[i] < id[j].
  NeighbourGrid grid_;
  std::vector<PairCandidate> candidates_;
  std::vector<std::uint32_t> pair_i_, pair_j_;
  std::vector<double> shift_x_, shift_y_, pair_damping_, pair_xi_;
  std::vector<std::uint32_t> touching_;  // the split loops' pairs in contact, sized with the list
  std::vector<double> list_x_, list_y_;
  // Scratch of the rebuild, kept so that a rebuild allocates nothing once warmed up.
  std::vector<ContactHistory> history_scratch_;
  std::vector<std::uint32_t> order_, scratch_u32_;
  std::vector<double> scratch_double_;
  std::vector<Body> scratch_body_;
  std::uint64_t rebuilds_ = 0;

  // Reference path: contact history by pair key (lo id << 32 | hi id).
  std::map<std::uint64_t, double> reference_history_;

  bool record_ = false;
  std::vector<ContactRecord> contacts_;
  std::uint64_t contacts_step_ = UINT64_MAX;
};

}  // namespace granflow
