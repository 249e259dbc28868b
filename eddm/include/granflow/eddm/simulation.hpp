#pragma once
/// \file simulation.hpp
/// The event-driven hard-disk engine: a live simulation bound to a Configuration (the same
/// cells, disks and walls as the soft engine) and a CollisionModel. Structure after DynamO:
/// streaming (streaming.hpp), collision rule (collision_rule.hpp), scheduler (scheduler.hpp)
/// and event list (event_queue.hpp); this class runs the event loop and the system events.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "granflow/eddm/collision_rule.hpp"
#include "granflow/eddm/event_queue.hpp"
#include "granflow/eddm/scheduler.hpp"
#include "granflow/eddm/streaming.hpp"
#include "granflow/geometry/configuration.hpp"

namespace granflow::eddm {

enum class SchedulerKind {
  kCells,     ///< cell grid (falls back to all pairs when a periodic side has < 3 cells)
  kAllPairs,  ///< the reference: every pair in every nearby image
};
enum class SorterKind {
  kCalendar,  ///< calendar queue (O(1) per event)
  kHeap,      ///< binary heap (O(log N) per event)
  kLinear,    ///< the reference: linear scan
};

struct Options {
  SchedulerKind scheduler = SchedulerKind::kCells;
  SorterKind sorter = SorterKind::kCalendar;
  /// Cells are at least this multiple of the largest contact distance (>= 1; growth needs
  /// room for the final radii), dimensionless.
  double reach_factor = 1.0;
  /// Inelastic-collapse guard: a run whose collision rate exceeds this many collisions per
  /// flowing disk per unit time (in gamma_w), measured over windows of max(1000, 10 N)
  /// collisions, stops with a RunError naming the rate instead of running (nearly) forever.
  /// 0: off. Even when off, a window of collisions in zero time stops the run.
  double max_collision_rate = 0.0;
};

/// Running totals since the simulation was made, for time-averaged measurements: the
/// difference of two totals over the time between them gives the averages (measure.hpp).
struct CollisionTotals {
  double time = 0.0;             ///< absolute time of these totals, in 1/gamma_w
  std::uint64_t collisions = 0;  ///< collisions with an impulse, walls included
  std::uint64_t wall_collisions = 0;
  std::uint64_t tc_elastic = 0;  ///< collisions made elastic by the TC model
  std::uint64_t sliding = 0;     ///< collisions in Walton's sliding branch
  std::uint64_t grazing = 0;     ///< predicted contacts found not approaching (no impulse)
  /// Sum over collisions of J_a l_b: J the impulse on disk i, l = r_i - r_j at contact, in
  /// m_p d^2 gamma_w; divided by area and time it is the collisional stress.
  double virial_xx = 0.0, virial_xy = 0.0, virial_yx = 0.0, virial_yy = 0.0;
  /// Time integral of sum_flowing m v_a v_b, in m_p d^2 gamma_w.
  double kinetic_xx = 0.0, kinetic_xy = 0.0, kinetic_yy = 0.0;
  /// Time integral of sum_flowing m v, in m_p d.
  double momentum_x = 0.0, momentum_y = 0.0;
  /// Impulse of the grains on each wall, in m_p d gamma_w.
  double top_x = 0.0, top_y = 0.0, bottom_x = 0.0, bottom_y = 0.0;
  /// Per strip of Simulation::set_stress_strips (empty if none): the collisional virial
  /// J_a l_b resolved along each branch vector (the share of its y-extent in the strip, as
  /// the soft engine's measure_strips does for f_a l_b), in m_p d^2 gamma_w.
  std::vector<double> strip_xx, strip_xy, strip_yx, strip_yy;
};

/// A scheduled system event: a time at which the event loop stops for the whole system.
enum class SystemKind {
  kSample,         ///< measurements (nothing changes)
  kOutput,         ///< a snapshot or trace line (nothing changes)
  kShearReversal,  ///< the walls' velocities change sign (applied by the simulation)
  kCheckpoint,     ///< every disk synchronized and the event list rebuilt (by the simulation)
};
struct SystemEvent {
  double time = 0.0;  ///< absolute, in 1/gamma_w
  SystemKind kind = SystemKind::kSample;
};

/// One processed collision, for traces and the fast-vs-reference comparison.
struct EventRecord {
  double time = 0.0;        ///< absolute, in 1/gamma_w
  std::uint32_t id_lo = 0;  ///< disk ids, lower first
  std::uint32_t id_hi = 0;
  bool operator==(const EventRecord&) const = default;
};

class Simulation {
 public:
  /// Binds the configuration; throws InputError if it is invalid or the cell is shorter than
  /// two contact distances. Disks are reordered by grid cell (ids stay).
  Simulation(Configuration config, const CollisionModel& model, const Options& options = {});

  /// Processes every event before absolute time \a t, then moves the clock to t: the call
  /// site of a scheduled system event (sampling, output). Throws RunError naming the cause.
  void advance_to(double t);
  /// Processes events until \a n more collisions have happened (clock at the last one).
  void run_collisions(std::uint64_t n);

  /// Adds a system event to the schedule (events at equal times keep their order).
  void schedule(const SystemEvent& e);
  /// Processes disk events up to the earliest scheduled system event, moves the clock to its
  /// time, applies it if it is a shear reversal or a checkpoint, and returns it (removed from
  /// the schedule). Throws std::logic_error if nothing is scheduled. A checkpoint always
  /// synchronizes, so the state saved at it restarts bit-identically.
  SystemEvent next_system_event();
  std::size_t scheduled() const { return system_.size(); }

  /// A checkpoint: every disk brought to the clock and wrapped into the cell, local time
  /// restarted, the event list rebuilt from scratch. A run continued after synchronize() and
  /// a run restarted from the configuration() saved right after it are identical by
  /// construction, because both rebuild from the same stored state.
  void synchronize();
  /// Top wall at +top_vx, bottom wall at -top_vx, in d gamma_w (a reversal is a sign flip).
  /// Synchronizes first.
  void set_wall_speed(double top_vx);
  /// Lubachevsky-Stillinger growth from now on: every radius grows as r (1 + rate t), rate in
  /// gamma_w (0: off); collisions push the surfaces apart faster than they grow. The grid
  /// must have room (Options::reach_factor). Synchronizes first (radii rebased).
  void set_growth_rate(double rate);
  /// Multiplies the velocities and spins of the flowing disks by \a factor (thermostat step).
  /// Synchronizes first.
  void scale_velocities(double factor);
  /// A new collision model from the next collision on (predictions do not depend on it).
  void set_model(const CollisionModel& model);
  /// Resolves the collisional virial on horizontal strips from now on (edges increasing, in
  /// d; empty: off); the per-strip sums restart at zero (CollisionTotals::strip_*).
  void set_stress_strips(std::vector<double> edges);
  const std::vector<double>& stress_strips() const { return strip_edges_; }

  double time() const { return epoch_ + disks_.now(); }  ///< absolute, in 1/gamma_w
  std::uint64_t collisions() const { return totals_.collisions; }
  /// Every processed event: collisions, crossings, wraps and stale events discarded.
  std::uint64_t events() const { return events_; }
  std::size_t size() const { return disks_.size(); }
  std::size_t flowing_count() const { return flowing_; }
  const Cell& cell() const { return cell_; }
  const WallState& walls() const { return walls_; }
  const CollisionModel& model() const { return model_; }
  double density() const { return density_; }     ///< in m_p / d^2
  double growth_rate() const { return growth_; }  ///< in gamma_w
  bool uses_cells() const { return use_cells_; }

  /// Disk i at the clock (index order is internal; id(i) names the disk).
  double x(std::size_t i) const { return disks_.x(i); }          ///< in d, not wrapped
  double y(std::size_t i) const { return disks_.y(i); }          ///< in d
  double vx(std::size_t i) const { return disks_.vx(i); }        ///< in d gamma_w
  double vy(std::size_t i) const { return disks_.vy(i); }        ///< in d gamma_w
  double omega(std::size_t i) const { return disks_.omega(i); }  ///< in gamma_w
  double radius(std::size_t i) const { return disks_.radius(i) * (1.0 + growth_ * disks_.now()); }
  double mass(std::size_t i) const { return disks_.mass(i); }  ///< in m_p
  Body body(std::size_t i) const { return disks_.body(i); }
  std::uint32_t id(std::size_t i) const { return disks_.id(i); }

  /// Totals up to the clock (see CollisionTotals).
  CollisionTotals totals() const;
  /// Translational + rotational kinetic energy of the flowing disks, in m_p d^2 gamma_w^2.
  double kinetic_energy() const;
  /// Total momentum of the flowing disks, in m_p d gamma_w.
  double momentum_x() const;
  double momentum_y() const;
  /// Largest overlap r_i + r_j - |r_ij| over all pairs in neighbouring cells, in d (0: none).
  double max_overlap() const;
  /// The state at the clock as a restartable configuration (step = collisions). Exact only
  /// right after synchronize() (positions are otherwise extrapolated); no side effect.
  Configuration configuration() const;

  /// Appends every collision to *log from now on (nullptr: off).
  void set_event_log(std::vector<EventRecord>* log) { log_ = log; }

 private:
  template <class Sched, class List>
  void run_loop(Sched& sched, List& list, double stop, std::uint64_t max_collisions);
  template <class Sched, class List>
  void predict(Sched& sched, List& list, std::uint32_t i);
  template <class Sched, class List>
  void predict_after_crossing(Sched& sched, List& list, std::uint32_t i, Direction d);
  template <class List>
  void consider(const List& list, const Flight& fi, bool wall_i, std::uint32_t j, double sx,
                double sy, Event& best) const;
  template <class Sched, class List>
  void schedule(Sched& sched, List& list, std::uint32_t i);
  template <class Sched, class List>
  void handle(Sched& sched, List& list, std::uint32_t i, const Event& e);
  template <class F>
  void dispatch(F&& f);
  void run(double stop_local, std::uint64_t max_collisions);
  void predict_all();
  Event next_wrap(std::uint32_t i) const;
  /// Executes the contact of i and j at the clock; true if an impulse was exchanged.
  bool collide(std::uint32_t i, std::uint32_t j);
  void record_collision(std::uint32_t i, std::uint32_t j, double jx, double jy, double lx,
                        double ly, bool tc_elastic, bool sliding);
  void kinetic_add(std::uint32_t i, double sign);
  void integrate_kinetic();
  /// Brings every disk to the clock and restarts local time; the disks come out for editing.
  Particles bring_to_clock();
  /// Wraps, orders and bins the disks and predicts every event afresh; \a last is the TC
  /// memory (DiskTail::last_collision) in the order of \a p.
  void rebuild(Particles p, std::vector<double> last);
  /// The disks' TC memory in index order (after bring_to_clock(): for rebuild()).
  std::vector<double> tc_memory() const;
  void recompute_kinetic();
  [[noreturn]] void fail(const std::string& cause) const;
  /// The inelastic-collapse guard (Options::max_collision_rate), once per window.
  void check_collapse();

  Cell cell_;
  DiameterDistribution diameters_;
  double density_ = 0.0;
  WallState walls_;
  CollisionModel model_;
  Options options_;
  std::string rng_state_;
  std::vector<std::pair<std::string, std::string>> properties_;
  std::size_t flowing_ = 0;

  DiskStreams disks_;
  double epoch_ = 0.0;   // absolute time of local time 0
  double growth_ = 0.0;  // radius growth rate, in gamma_w
  double reach_ = 0.0;   // grid cell side lower bound, in d
  // The disks' per-disk state is in disks_'s records (disk_record.hpp): the simulation's own
  // fields there are the inverse mass and the best collision (each record's second line) and
  // the inverse inertia, mass and TC memory (each disk's tail); walls have inv_mass =
  // inv_inertia = mass = 0.
  Event best_collision(std::uint32_t i) const;
  void set_best_collision(std::uint32_t i, const Event& e);

  bool use_cells_ = false;
  CellScheduler cells_;
  AllPairsScheduler all_pairs_;
  EventList<CalendarSorter> calendar_;
  EventList<HeapSorter> heap_;
  EventList<LinearSorter> linear_;
  std::uint64_t events_ = 0;

  CollisionTotals totals_;     // kinetic integrals up to kinetic_time_
  double kinetic_time_ = 0.0;  // local time of the last kinetic integration
  double sxx_ = 0.0, sxy_ = 0.0, syy_ = 0.0, spx_ = 0.0, spy_ = 0.0;  // sum m v v, m v
  std::vector<EventRecord>* log_ = nullptr;
  std::vector<SystemEvent> system_;  // sorted by time, stable
  std::vector<double> strip_edges_;  // of the resolved collisional stress (empty: off)
  std::uint64_t guard_next_ = 0;     // collision count of the next collapse check
  double guard_time_ = 0.0;          // absolute time of the last check
};

/// The collision model stored in a configuration by Simulation::configuration() (keys
/// `eddm.*`), or \a fallback's values for missing keys.
CollisionModel stored_collision_model(const Configuration& config, const CollisionModel& fallback);

}  // namespace granflow::eddm
