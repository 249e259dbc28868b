// A soft rung against its hard reference.
#include <algorithm>
#include <cmath>

#include "internal.hpp"

namespace granflow::crosscheck {

namespace {

/// Relative difference (soft - hard) / hard and its standard error.
std::pair<double, double> relative(const nlohmann::json& soft, const nlohmann::json& hard) {
  const double h = mean_of(hard), d = (mean_of(soft) - h) / h;
  return {d, std::hypot(sem_of(soft), sem_of(hard)) / std::abs(h)};
}

}  // namespace

nlohmann::json profile_deviation(const nlohmann::json& soft, const nlohmann::json& hard,
                                 double wall_speed) {
  const auto& sp = soft["profiles"];
  const auto& hp = hard["profiles"];
  double dphi = 0.0, du = 0.0, dt2 = 0.0;
  const std::size_t n = hp["phi"]["mean"].size();
  for (std::size_t k = 0; k < n; ++k) {
    dphi = std::max(
        dphi, std::abs(sp["phi"]["mean"][k].get<double>() - hp["phi"]["mean"][k].get<double>()));
    du =
        std::max(du, std::abs(sp["u"]["mean"][k].get<double>() - hp["u"]["mean"][k].get<double>()));
    const double th = hp["T"]["mean"][k].get<double>();
    const double rel = th > 0.0 ? sp["T"]["mean"][k].get<double>() / th - 1.0 : 0.0;
    dt2 += rel * rel / static_cast<double>(n);
  }
  return {{"phi", dphi}, {"u", du / std::abs(wall_speed)}, {"T", std::sqrt(dt2)}};
}

Comparison compare(const nlohmann::json& soft, const nlohmann::json& hard) {
  const auto [eP, sP] = relative(soft["walls"]["P"], hard["walls"]["P"]);
  const auto [eM, sM] = relative(soft["walls"]["mu"], hard["walls"]["mu"]);
  const auto [eT, sT] = relative(soft["global"]["T"], hard["global"]["T"]);
  const auto [eC, sC] = relative(soft["central"]["mu"], hard["central"]["mu"]);
  Comparison c;
  c.errors = {{"P", eP}, {"mu", eM}, {"T", eT}, {"mu_c", eC}};
  c.errors_sem = {{"P", sP}, {"mu", sM}, {"T", sT}, {"mu_c", sC}};
  c.agrees = std::abs(eP) <= kTolerance && std::abs(eM) <= kTolerance;
  c.agrees_2sem = std::abs(eP) <= kTolerance + 2.0 * sP && std::abs(eM) <= kTolerance + 2.0 * sM;
  return c;
}

nlohmann::json smallest_agreeing(const nlohmann::json& ladder, const char* key) {
  nlohmann::json best = nullptr;
  for (auto it = ladder.rbegin(); it != ladder.rend(); ++it) {
    if (!it->contains(key) || !(*it)[key].get<bool>()) break;
    best = (*it)["S"];
  }
  return best;
}

}  // namespace granflow::crosscheck
