#pragma once
/// \file streaming.hpp
/// Free flight of the disks between events, with lazy updates (DynamO's delayed states).
#include <cstddef>
#include <cstdint>
#include <vector>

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
///   - the raw arrays are reachable only through synchronized(), which throws unless every
///     disk is at the clock (right after synchronize()).
/// Times here are local: the clock restarts at 0 at every synchronize() (precise stamps in
/// long runs); the simulation keeps the absolute epoch.
class DiskStreams {
 public:
  /// Takes the disks; the clock and every stamp at local time 0.
  void reset(Particles disks);

  std::size_t size() const { return p_.size(); }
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
  double x_at(std::size_t i, double t) const { return p_.x[i] + p_.vx[i] * (t - stamp_[i]); }
  double y_at(std::size_t i, double t) const { return p_.y[i] + p_.vy[i] * (t - stamp_[i]); }
  /// Orientation at the clock, in rad.
  double angle(std::size_t i) const { return p_.angle[i] + p_.omega[i] * (now_ - stamp_[i]); }
  /// Local time of disk i's stored position, in 1/gamma_w.
  double stamp(std::size_t i) const { return stamp_[i]; }

  double vx(std::size_t i) const { return p_.vx[i]; }            ///< in d gamma_w
  double vy(std::size_t i) const { return p_.vy[i]; }            ///< in d gamma_w
  double omega(std::size_t i) const { return p_.omega[i]; }      ///< in gamma_w
  double radius(std::size_t i) const { return p_.radius[i]; }    ///< at local time 0, in d
  double mass(std::size_t i) const { return p_.mass[i]; }        ///< in m_p
  double inertia(std::size_t i) const { return p_.inertia[i]; }  ///< in m_p d^2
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
  /// True right after synchronize() (or reset()), until the clock moves.
  bool in_sync() const { return in_sync_; }
  /// The stored state, every disk at the clock. Throws std::logic_error unless in_sync().
  Particles& synchronized();
  const Particles& synchronized() const;

 private:
  void catch_up(std::size_t i);

  Particles p_;
  std::vector<double> stamp_;
  double now_ = 0.0;
  bool in_sync_ = true;
};

}  // namespace granflow::eddm
