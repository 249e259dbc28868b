// One force evaluation: the pair forces (of the fast path: the Verlet list handed to the
// chosen pair kernel of pair_kernel.hpp; or of the reference path, reference.cpp), gravity
// and the sums on the walls; the pair named when the overlap guard stops the run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "granflow/engine/simulation.hpp"
#include "pair_kernel.hpp"

namespace granflow {

void Simulation::compute_forces(double spring_dt, bool zeroed) {
  if (!zeroed) {
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);
    std::fill(torque_.begin(), torque_.end(), 0.0);
  }
  if (record_) contacts_.clear();
  if (options_.reference)
    compute_forces_reference(spring_dt);
  else
    pair_loop(spring_dt);
  if (gravity_x_ != 0.0 || gravity_y_ != 0.0)
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.body[i] == Body::kFlowing) {
        fx_[i] += p_.mass[i] * gravity_x_;
        fy_[i] += p_.mass[i] * gravity_y_;
      }
  sum_wall_forces();
}

namespace {

/// One evaluation of the pair forces by kernel \a k (resolved: not kAuto).
bool run_kernel(SimulationOptions::PairKernel k, const kernel::Pairs& pairs,
                const kernel::Disks& disks, const kernel::Law& law, std::uint32_t* touching) {
  switch (k) {
    case SimulationOptions::PairKernel::kScalar:
      return kernel::pair_forces_scalar(pairs, disks, law);
    case SimulationOptions::PairKernel::kAvx2:
      return kernel::pair_forces_avx2(pairs, disks, law, touching);
    default:
      return kernel::pair_forces_split(pairs, disks, law, touching);
  }
}

}  // namespace

void Simulation::pair_loop(double spring_dt) {
  const kernel::Pairs pairs{pair_i_.data(),       pair_j_.data(),  shift_x_.data(), shift_y_.data(),
                            pair_damping_.data(), pair_xi_.data(), pair_i_.size()};
  const kernel::Disks disks{p_.x.data(),  p_.y.data(),     p_.vx.data(),
                            p_.vy.data(), p_.omega.data(), p_.radius.data(),
                            fx_.data(),   fy_.data(),      torque_.data()};
  const kernel::Law law{
      model_.material.stiffness, model_.material.stiffness * model_.material.stiffness_ratio,
      model_.material.friction,  model_.material.tangential_damping,
      options_.max_overlap,      spring_dt};
  bool too_deep = false;
  if (record_) {  // a measurement step: the scalar loop, which also records every contact
    too_deep = kernel::pair_forces_recorded(pairs, disks, law, contacts_);
  } else {
    if (measure_kernel_ && rebuilds_ >= next_choice_) {  // auto: measuring the candidates
      const auto t0 = std::chrono::steady_clock::now();
      too_deep = run_kernel(trial_kernel(), pairs, disks, law, touching_.data());
      end_trial_block(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    } else {
      too_deep = run_kernel(kernel_, pairs, disks, law, touching_.data());
    }
  }
  if (too_deep) name_too_deep_pair();
}

SimulationOptions::PairKernel Simulation::trial_kernel() {
  // The candidates take turns over blocks of real steps (the kernels give the same bits,
  // so which one runs a step changes nothing); repeating one step's forces would flatter
  // the scalar loop, whose branch on contact then sees the same pattern every time.
  using K = SimulationOptions::PairKernel;
  const int block = static_cast<int>(trial_ / kTrialSteps);
  return block % 2 == 0 ? K::kScalar : K::kAvx2;
}

void Simulation::end_trial_block(double seconds) {
  using K = SimulationOptions::PairKernel;
  const int block = static_cast<int>(trial_ / kTrialSteps);
  trial_seconds_ += seconds;
  if (++trial_ % kTrialSteps != 0) return;
  double& best = trial_best_[block % 2];
  best = std::min(best, trial_seconds_);
  trial_seconds_ = 0.0;
  if (trial_ < 2 * kTrialRounds * kTrialSteps) return;
  // The best block of each: the scalar loop keeps a tie.
  kernel_ = trial_best_[1] < trial_best_[0] ? K::kAvx2 : K::kScalar;
  trial_ = 0;
  trial_best_[0] = trial_best_[1] = 1e300;
  // Again soon while the run is young (its packing may still change, and a choice made on
  // a fresh configuration can be wrong later), then every kChoiceEveryRebuilds rebuilds.
  choice_interval_ = std::min<std::uint64_t>(2 * choice_interval_, kChoiceEveryRebuilds);
  next_choice_ = rebuilds_ + choice_interval_;
  ++kernel_choices_;
}

void Simulation::name_too_deep_pair() const {
  const double* x = p_.x.data();
  const double* y = p_.y.data();
  const double* rad = p_.radius.data();
  const double guard = options_.max_overlap;
  for (std::size_t k = 0; k < pair_i_.size(); ++k) {  // name the offending pair (rare path)
    const std::uint32_t i = pair_i_[k], j = pair_j_[k];
    const double dx = x[i] - x[j] + shift_x_[k], dy = y[i] - y[j] + shift_y_[k];
    const double reach = rad[i] + rad[j], overlap = reach - std::sqrt(dx * dx + dy * dy);
    if (overlap > guard * reach) {
      std::ostringstream msg;
      msg << "overlap of disks " << p_.id[i] << " and " << p_.id[j] << " is " << overlap / reach
          << " of their radii sum, beyond the guard " << guard
          << " (the stiffness is too low for the load, or the time step too large)";
      fail(msg.str());
    }
  }
  fail("an overlap beyond the guard " + std::to_string(guard));
}

}  // namespace granflow
