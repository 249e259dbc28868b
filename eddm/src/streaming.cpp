#include "granflow/eddm/streaming.hpp"

#include <stdexcept>
#include <utility>

namespace granflow::eddm {

void DiskStreams::reset(Particles disks) {
  p_ = std::move(disks);
  flight_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i)
    flight_[i] = {p_.x[i], p_.y[i],      p_.vx[i],    p_.vy[i],
                  0.0,     p_.radius[i], p_.angle[i], p_.omega[i]};
  now_ = 0.0;
  in_sync_ = true;
}

Particles DiskStreams::extract() {
  if (!in_sync_) throw std::logic_error("DiskStreams: disks extracted while out of sync");
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Flight& f = flight_[i];
    p_.x[i] = f.x;
    p_.y[i] = f.y;
    p_.vx[i] = f.vx;
    p_.vy[i] = f.vy;
    p_.radius[i] = f.radius;
    p_.angle[i] = f.angle;
    p_.omega[i] = f.omega;
  }
  flight_.clear();
  return std::exchange(p_, Particles{});
}

void DiskStreams::catch_up(std::size_t i) {
  Flight& f = flight_[i];
  const double dt = now_ - f.stamp;
  f.x += f.vx * dt;
  f.y += f.vy * dt;
  f.angle += f.omega * dt;
  f.stamp = now_;
}

void DiskStreams::set_velocity(std::size_t i, double vx, double vy, double omega) {
  catch_up(i);
  flight_[i].vx = vx;
  flight_[i].vy = vy;
  flight_[i].omega = omega;
}

void DiskStreams::shift(std::size_t i, double dx, double dy) {
  catch_up(i);
  flight_[i].x += dx;
  flight_[i].y += dy;
}

double DiskStreams::synchronize() {
  for (std::size_t i = 0; i < flight_.size(); ++i) {
    catch_up(i);
    flight_[i].stamp = 0.0;
  }
  const double elapsed = now_;
  now_ = 0.0;
  in_sync_ = true;
  return elapsed;
}

}  // namespace granflow::eddm
