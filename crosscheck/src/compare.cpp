// A soft rung against its hard reference.
#include <algorithm>
#include <cmath>

#include "internal.hpp"

namespace granflow::crosscheck {

namespace {

/// Relative difference (soft - hard) / hard and its standard error.
std::pair<double, double> relative(const MeanSem& soft, const MeanSem& hard) {
  const double h = hard.mean, d = (soft.mean - h) / h;
  return {d, std::hypot(soft.sem, hard.sem) / std::abs(h)};
}

/// The flag \a flag of \a r; none when an older document did not record it.
std::optional<bool> agreement(const Rung& r, Agreement flag) {
  switch (flag) {
    case Agreement::kPoint:
      return r.agrees;
    case Agreement::kTwoSem:
      return r.agrees_2sem;
    case Agreement::kSingle:
      return r.single ? std::optional<bool>(r.single->agrees) : std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

ProfileDeviation profile_deviation(const SteadyShearResult& soft, const SteadyShearResult& hard,
                                   double wall_speed) {
  const SteadyShearResult::Profile &s_phi = soft.profile("phi"), &h_phi = hard.profile("phi");
  const SteadyShearResult::Profile &s_u = soft.profile("u"), &h_u = hard.profile("u");
  const SteadyShearResult::Profile &s_t = soft.profile("T"), &h_t = hard.profile("T");
  double dphi = 0.0, du = 0.0, dt2 = 0.0;
  const std::size_t n = h_phi.mean.size();
  for (std::size_t k = 0; k < n; ++k) {
    dphi = std::max(dphi, std::abs(s_phi.mean[k] - h_phi.mean[k]));
    du = std::max(du, std::abs(s_u.mean[k] - h_u.mean[k]));
    const double th = h_t.mean[k];
    const double rel = th > 0.0 ? s_t.mean[k] / th - 1.0 : 0.0;
    dt2 += rel * rel / static_cast<double>(n);
  }
  return {dphi, du / std::abs(wall_speed), std::sqrt(dt2)};
}

Comparison compare(const SteadyShearResult& soft, const SteadyShearResult& hard) {
  const auto [eP, sP] = relative(soft.walls.P, hard.walls.P);
  const auto [eM, sM] = relative(soft.walls.mu, hard.walls.mu);
  const auto [eT, sT] = relative(soft.global.T, hard.global.T);
  const auto [eC, sC] = relative(soft.central.mu, hard.central.mu);
  Comparison c;
  c.errors = {eP, eM, eT, eC};
  c.errors_sem = {sP, sM, sT, sC};
  c.agrees = std::abs(eP) <= kTolerance && std::abs(eM) <= kTolerance;
  c.agrees_2sem = std::abs(eP) <= kTolerance + 2.0 * sP && std::abs(eM) <= kTolerance + 2.0 * sM;
  return c;
}

std::optional<double> smallest_agreeing(const std::vector<Rung>& ladder, Agreement flag) {
  std::optional<double> best;
  for (auto it = ladder.rbegin(); it != ladder.rend(); ++it) {
    if (!agreement(*it, flag).value_or(false)) break;
    best = it->S;
  }
  return best;
}

}  // namespace granflow::crosscheck
