#include "granflow/eddm/streaming.hpp"

#include <stdexcept>
#include <utility>

namespace granflow::eddm {

void DiskStreams::reset(Particles disks) {
  p_ = std::move(disks);
  rec_.resize(p_.size());
  tail_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    rec_[i].flight = {p_.x[i], p_.y[i], p_.vx[i], p_.vy[i], 0.0, p_.radius[i]};
    rec_[i].omega = p_.omega[i];
    tail_[i].angle = p_.angle[i];
  }
  now_ = 0.0;
  in_sync_ = true;
}

Particles DiskStreams::extract() {
  if (!in_sync_) throw std::logic_error("DiskStreams: disks extracted while out of sync");
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Flight& f = rec_[i].flight;
    p_.x[i] = f.x;
    p_.y[i] = f.y;
    p_.vx[i] = f.vx;
    p_.vy[i] = f.vy;
    p_.radius[i] = f.radius;
    p_.angle[i] = tail_[i].angle;
    p_.omega[i] = rec_[i].omega;
  }
  return std::exchange(p_, Particles{});
}

void DiskStreams::catch_up(std::size_t i) {
  Flight& f = rec_[i].flight;
  const double dt = now_ - f.stamp;
  f.x += f.vx * dt;
  f.y += f.vy * dt;
  tail_[i].angle += rec_[i].omega * dt;
  f.stamp = now_;
}

void DiskStreams::set_velocity(std::size_t i, double vx, double vy, double omega) {
  catch_up(i);
  rec_[i].flight.vx = vx;
  rec_[i].flight.vy = vy;
  rec_[i].omega = omega;
}

void DiskStreams::shift(std::size_t i, double dx, double dy) {
  catch_up(i);
  rec_[i].flight.x += dx;
  rec_[i].flight.y += dy;
}

double DiskStreams::synchronize() {
  for (std::size_t i = 0; i < rec_.size(); ++i) {
    catch_up(i);
    rec_[i].flight.stamp = 0.0;
  }
  const double elapsed = now_;
  now_ = 0.0;
  in_sync_ = true;
  return elapsed;
}

}  // namespace granflow::eddm
