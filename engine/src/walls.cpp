// The walls' drive: wall disks indexed, their imposed velocities, the top wall under
// pressure or gap control, the forces on each wall summed; the shear-rate follow and
// gravity settings.
#include <algorithm>

#include "granflow/engine/simulation.hpp"

namespace granflow {

void Simulation::index_walls() {
  bottom_.clear();
  top_.clear();
  top_mass_ = 0.0;
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    if (p_.body[i] == Body::kBottomWall) bottom_.push_back(i);
    if (p_.body[i] == Body::kTopWall) {
      top_.push_back(i);
      top_mass_ += p_.mass[i];
    }
  }
}

void Simulation::apply_wall_velocities() {
  for (std::uint32_t i : bottom_) {
    p_.vx[i] = walls_.bottom_vx;
    p_.vy[i] = 0.0;
  }
  // The top wall moves in y only under pressure control; its velocity stays in the state
  // either way, so a restarted compression continues exactly.
  const double top_vy = pressure_control_ || gap_control_ ? walls_.top_vy : 0.0;
  for (std::uint32_t i : top_) {
    p_.vx[i] = walls_.top_vx;
    p_.vy[i] = top_vy;
  }
}

void Simulation::set_wall_speed(double top_vx) {
  walls_.top_vx = top_vx;
  walls_.bottom_vx = -top_vx;
  apply_wall_velocities();
}

void Simulation::set_pressure_control(bool enabled, double pressure, double speed_limit) {
  pressure_control_ = enabled;
  pressure_ = pressure;
  wall_speed_limit_ = speed_limit;
  if (!enabled) walls_.top_vy = 0.0;  // frozen: from here on the volume is constant
  apply_wall_velocities();
}

void Simulation::set_gap_control(bool enabled, double wall_top, double speed) {
  if (enabled && pressure_control_) set_pressure_control(false);
  gap_control_ = enabled;
  gap_target_ = wall_top;
  gap_speed_ = speed;
  if (!enabled) walls_.top_vy = 0.0;
  apply_wall_velocities();
}

void Simulation::kick_top_wall(double half_dt) {
  if (top_mass_ <= 0.0) return;
  // The grains push the wall up with top_fy; the imposed stress pushes it down with P_e L.
  double v = walls_.top_vy + half_dt * (walls_.top_fy - pressure_ * cell_.length) / top_mass_;
  walls_.top_vy = std::max(-wall_speed_limit_, std::min(wall_speed_limit_, v));
  for (std::uint32_t i : top_) p_.vy[i] = walls_.top_vy;
}

void Simulation::drive_walls(double dt) {
  if (follow_rate_ != 0.0) set_wall_speed(0.5 * follow_rate_ * cell_.flow_height());
  if (pressure_control_) kick_top_wall(0.5 * dt);
  if (gap_control_) {  // towards the target gap at the set speed, landing on it exactly
    const double rest = gap_target_ - cell_.wall_top;
    walls_.top_vy = std::max(-gap_speed_, std::min(gap_speed_, rest / dt));
    for (std::uint32_t i : top_) p_.vy[i] = walls_.top_vy;
  }
}

void Simulation::set_shear_rate_follow(double shear_rate) { follow_rate_ = shear_rate; }

void Simulation::set_gravity(double gx, double gy) {
  gravity_x_ = gx;
  gravity_y_ = gy;
}

void Simulation::sum_wall_forces() {
  walls_.top_fx = walls_.top_fy = walls_.bottom_fx = walls_.bottom_fy = 0.0;
  for (std::uint32_t i : top_) {
    walls_.top_fx += fx_[i];
    walls_.top_fy += fy_[i];
  }
  for (std::uint32_t i : bottom_) {
    walls_.bottom_fx += fx_[i];
    walls_.bottom_fy += fy_[i];
  }
}

}  // namespace granflow
