#pragma once
/// \file streaming.hpp
/// Free flight of the disks between events, with lazy updates (DynamO's delayed states).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/eddm/disk_record.hpp"
#include "granflow/geometry/particles.hpp"

namespace granflow::eddm {

/// The disks in free flight. Each disk stores its position at its own time stamp and moves
/// in a straight line at constant velocity and spin until its next event; a disk is brought
/// up to date only when an event changes it. The rule "bring the disk up to date before use"
/// is enforced by the interface, not by a comment:
///   - positions are read only through x(i), y(i) (at the clock) or x_at(i, t), which
///     extrapolate from the stamp and never show a stale stored value;
///   - velocities change only through set_velocity(i, ...), which first moves the stored
///     position and angle to the clock;
///   - the plain Particles come out only through extract(), which throws unless every disk
///     is at the clock (right after synchronize()), and go back in through reset().
/// Times here are local: the clock restarts at 0 at every synchronize() (precise stamps in
/// long runs); the simulation keeps the absolute epoch.
///
/// The streams own the disks' records (disk_record.hpp): the flight, spin and angle are
/// theirs; the event list, the calendar, the cell scheduler and the simulation keep their
/// per-disk fields in the same records and reach them through records() and tail(). Those
/// fields are the components' own: reset() leaves them as they were when the number of disks
/// is unchanged (each component initializes them in its own reset or build), extract() leaves
/// them alone.
class DiskStreams {
 public:
  /// Takes the disks; the clock and every stamp at local time 0. The records are resized to
  /// the disks (the other components' fields kept when the number is unchanged).
  void reset(Particles disks);
  /// Gives the disks back; the records stay (their flights stale) until the next reset(),
  /// and until then only records() and tail() may be used. Throws std::logic_error unless
  /// in_sync().
  Particles extract();

  std::size_t size() const { return rec_.size(); }
  /// The clock, local time in 1/gamma_w.
  double now() const { return now_; }
  /// Moves the clock to local time \a t (events come in time order, t >= now()).
  void set_now(double t) {
    now_ = t;
    in_sync_ = in_sync_ && t == 0.0;
  }

  /// Centre at the clock, in d.
  double x(std::size_t i) const { return x_at(i, now_); }
  double y(std::size_t i) const { return y_at(i, now_); }
  /// Centre at local time \a t, in d (for event prediction at a common reference time).
  double x_at(std::size_t i, double t) const {
    const Flight& f = rec_[i].flight;
    return f.x + f.vx * (t - f.stamp);
  }
  double y_at(std::size_t i, double t) const {
    const Flight& f = rec_[i].flight;
    return f.y + f.vy * (t - f.stamp);
  }
  /// The free flight of disk i: its centre is (x + vx (t - stamp), y + vy (t - stamp)).
  const Flight& flight(std::size_t i) const { return rec_[i].flight; }
  /// Orientation at the clock, in rad.
  double angle(std::size_t i) const {
    return tail_[i].angle + rec_[i].omega * (now_ - rec_[i].flight.stamp);
  }
  /// Local time of disk i's stored position, in 1/gamma_w.
  double stamp(std::size_t i) const { return rec_[i].flight.stamp; }

  double vx(std::size_t i) const { return rec_[i].flight.vx; }          ///< in d gamma_w
  double vy(std::size_t i) const { return rec_[i].flight.vy; }          ///< in d gamma_w
  double omega(std::size_t i) const { return rec_[i].omega; }           ///< in gamma_w
  double radius(std::size_t i) const { return rec_[i].flight.radius; }  ///< at local time 0, in d
  double mass(std::size_t i) const { return p_.mass[i]; }               ///< in m_p
  double inertia(std::size_t i) const { return p_.inertia[i]; }         ///< in m_p d^2
  Body body(std::size_t i) const { return p_.body[i]; }
  std::uint32_t id(std::size_t i) const { return p_.id[i]; }

  /// New velocities of disk i from the clock on; its stored state is first brought to the
  /// clock. In d gamma_w and gamma_w.
  void set_velocity(std::size_t i, double vx, double vy, double omega);
  /// Moves disk i by (dx, dy) in d (a periodic wrap), after bringing it to the clock.
  void shift(std::size_t i, double dx, double dy);

  /// Brings every disk to the clock, then restarts local time: afterwards now() == 0 and
  /// every stamp is 0. Returns the local time the clock had (the epoch advance).
  double synchronize();
  /// True right after synchronize() or reset(), until the clock moves.
  bool in_sync() const { return in_sync_; }

  /// The records of disks 0 .. size() - 1 (disk_record.hpp), for the components that keep
  /// their per-disk fields there; a component writes only its own fields.
  DiskRecord* records() { return rec_.data(); }
  const DiskRecord* records() const { return rec_.data(); }
  DiskTail& tail(std::size_t i) { return tail_[i]; }
  const DiskTail& tail(std::size_t i) const { return tail_[i]; }

 private:
  void catch_up(std::size_t i);

  std::vector<DiskRecord> rec_;
  std::vector<DiskTail> tail_;
  Particles p_;  // everything but the flights' fields, which are stale between extract()s
  double now_ = 0.0;
  bool in_sync_ = true;
};

}  // namespace granflow::eddm
