#include "granflow/eddm/streaming.hpp"

#include <stdexcept>
#include <utility>

namespace granflow::eddm {

void DiskStreams::reset(Particles disks) {
  p_ = std::move(disks);
  stamp_.assign(p_.size(), 0.0);
  now_ = 0.0;
  in_sync_ = true;
}

void DiskStreams::catch_up(std::size_t i) {
  const double dt = now_ - stamp_[i];
  p_.x[i] += p_.vx[i] * dt;
  p_.y[i] += p_.vy[i] * dt;
  p_.angle[i] += p_.omega[i] * dt;
  stamp_[i] = now_;
}

void DiskStreams::set_velocity(std::size_t i, double vx, double vy, double omega) {
  catch_up(i);
  p_.vx[i] = vx;
  p_.vy[i] = vy;
  p_.omega[i] = omega;
}

void DiskStreams::shift(std::size_t i, double dx, double dy) {
  catch_up(i);
  p_.x[i] += dx;
  p_.y[i] += dy;
}

double DiskStreams::synchronize() {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    catch_up(i);
    stamp_[i] = 0.0;
  }
  const double elapsed = now_;
  now_ = 0.0;
  in_sync_ = true;
  return elapsed;
}

Particles& DiskStreams::synchronized() {
  if (!in_sync_) throw std::logic_error("DiskStreams: raw state read while disks are out of sync");
  return p_;
}

const Particles& DiskStreams::synchronized() const {
  if (!in_sync_) throw std::logic_error("DiskStreams: raw state read while disks are out of sync");
  return p_;
}

}  // namespace granflow::eddm
