#pragma once
/// \file streaming.hpp
/// Free flight of the disks between events, with lazy updates (DynamO's delayed states).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/geometry/particles.hpp"

namespace granflow::eddm {

/// What the event loop reads for every candidate pair and changes at every event of a disk,
/// kept together: exactly one cache line per disk (aligned), instead of one line per array
/// at random places (at N = 65536 the per-disk state is far larger than a core's L2).
struct alignas(64) Flight {
  double x = 0.0, y = 0.0;    ///< centre at the stamp, in d
  double vx = 0.0, vy = 0.0;  ///< in d gamma_w
  double stamp = 0.0;         ///< local time of the stored centre and angle, in 1/gamma_w
  double radius = 0.0;        ///< at local time 0, in d
  double angle = 0.0;         ///< orientation at the stamp, in rad
  double omega = 0.0;         ///< spin, in gamma_w
};
static_assert(sizeof(Flight) == 64);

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
class DiskStreams {
 public:
  /// Takes the disks; the clock and every stamp at local time 0.
  void reset(Particles disks);
  /// Gives the disks back (the streams are then empty). Throws std::logic_error unless
  /// in_sync().
  Particles extract();

  std::size_t size() const { return flight_.size(); }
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
    const Flight& f = flight_[i];
    return f.x + f.vx * (t - f.stamp);
  }
  double y_at(std::size_t i, double t) const {
    const Flight& f = flight_[i];
    return f.y + f.vy * (t - f.stamp);
  }
  /// The free flight of disk i: its centre is (x + vx (t - stamp), y + vy (t - stamp)).
  const Flight& flight(std::size_t i) const { return flight_[i]; }
  /// Orientation at the clock, in rad.
  double angle(std::size_t i) const {
    const Flight& f = flight_[i];
    return f.angle + f.omega * (now_ - f.stamp);
  }
  /// Local time of disk i's stored position, in 1/gamma_w.
  double stamp(std::size_t i) const { return flight_[i].stamp; }

  double vx(std::size_t i) const { return flight_[i].vx; }          ///< in d gamma_w
  double vy(std::size_t i) const { return flight_[i].vy; }          ///< in d gamma_w
  double omega(std::size_t i) const { return flight_[i].omega; }    ///< in gamma_w
  double radius(std::size_t i) const { return flight_[i].radius; }  ///< at local time 0, in d
  double mass(std::size_t i) const { return p_.mass[i]; }           ///< in m_p
  double inertia(std::size_t i) const { return p_.inertia[i]; }     ///< in m_p d^2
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

 private:
  void catch_up(std::size_t i);

  std::vector<Flight> flight_;
  Particles p_;  // everything but the flights' fields, which are stale between extract()s
  double now_ = 0.0;
  bool in_sync_ = true;
};

}  // namespace granflow::eddm
