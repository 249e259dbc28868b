#pragma once
/// \file internal.hpp
/// What the sources of the cross-check share and nothing outside uses: the names taken from
/// each engine, the material matching of the two engines, the soft engine's sampler, the
/// comparison of a rung with its hard reference, and the Markdown helpers.
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "granflow/crosscheck/cell_result.hpp"
#include "granflow/crosscheck/crosscheck.hpp"
#include "granflow/eddm/collision_rule.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/engine/material.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/steady_sampler.hpp"

namespace granflow::crosscheck {

/// The two engines' simulations, named apart (both are called Simulation in their layer).
using HardSimulation = eddm::Simulation;
using SoftSimulation = granflow::Simulation;
using eddm::CollisionModel;

constexpr double kTolerance = 0.01;  // "agrees within 1 %"

inline double mean_of(const nlohmann::json& j) { return j["mean"].get<double>(); }
inline double sem_of(const nlohmann::json& j) { return j["sem"].get<double>(); }

// model.cpp: one material for both engines.
/// The soft material of a rung: the paper's contact law at k_n = S P d.
Material soft_material(const ShearedCrosscheckSpec& spec, double friction, double kn);
/// Walton's beta_0 of the spec: given, or matched to k_t / k_n and e_n.
double beta0_of(const ShearedCrosscheckSpec& spec);
/// The soft engine's mean-pair collision time at k_n = S P (the TC duration of eddm).
double soft_collision_time(const ShearedCrosscheckSpec& spec, double S, double P);
/// The hard collision model of a case.
CollisionModel hard_model(const ShearedCrosscheckSpec& spec, double friction, double tc);

// validate.cpp (the tables are in crosscheck.hpp)
/// Throws InputError naming the field (and its CLI option and manifest key) of the first
/// value outside what part 1 accepts.
void validate(const CrosscheckSpec& spec);
/// Throws InputError naming the spec's field (and its CLI option and manifest key) of the
/// first value outside what parts 2 and 3 accept; \a phis are the part's target phi_G.
void validate(const ShearedCrosscheckSpec& spec, const std::vector<double>& phis);

// soft_shear.cpp
/// What soft_shear measures: the shared sampler's statistics (geometry/steady_sampler.hpp:
/// walls, central, global with Z, profiles phi, u, T, tau, P on the hard run's bins) and
/// the soft engine's own: steps, the mean contact duration, the overlaps.
struct SoftShearResult {
  SteadyShearResult steady;
  std::uint64_t steps = 0;
  double contact_duration = 0.0;  ///< by Little's law, in 1/gamma_w
  double overlap_mean = 0.0, overlap_max = 0.0;
};
/// Steady shear of the soft engine measured like eddm's run_hard_shear (sheared_cell.hpp),
/// on \a bins y-bins.
SoftShearResult soft_shear(SoftSimulation& sim, const ShearedCrosscheckSpec& spec,
                           std::size_t bins);

// compare.cpp
/// Relative errors of the soft rung \a soft against the hard run \a hard: errors, errors_sem
/// and the agreement flags (point estimates; 1 % not excluded at two standard errors).
struct Comparison {
  RelativeErrors errors, errors_sem;
  bool agrees = false, agrees_2sem = false;
};
Comparison compare(const SteadyShearResult& soft, const SteadyShearResult& hard);
/// Largest deviations of the soft profiles from the hard ones (same bins).
ProfileDeviation profile_deviation(const SteadyShearResult& soft, const SteadyShearResult& hard,
                                   double wall_speed);
/// Which agreement flag of a rung smallest_agreeing reads.
enum class Agreement { kPoint, kTwoSem, kSingle };
/// Smallest S from which on every rung agrees by the flag \a flag (none if the stiffest does
/// not; a rung without the flag, from an older document, ends the run of agreeing rungs).
std::optional<double> smallest_agreeing(const std::vector<Rung>& ladder,
                                        Agreement flag = Agreement::kPoint);

// conclusion.cpp
/// A part as the report and the conclusion read it: part 1 keeps run_crosscheck's JSON
/// (\a gas), parts 2 and 3 are typed (\a cell).
struct ReadPart {
  int part = 0;
  const nlohmann::json* gas = nullptr;
  std::optional<CellPart> cell;
};
/// Reads a JSON array of run_crosscheck_part's results (InputError naming the key, with the
/// element's index, of a damaged part).
std::vector<ReadPart> read_parts(const nlohmann::json& parts);
/// crosscheck_conclusion of parts read already, in their order.
nlohmann::json conclusion_of(const std::vector<ReadPart>& parts);

// markdown.cpp
/// printf into a string of whatever length the result has.
template <typename... Args>
std::string format(const char* fmt, Args... args) {
  const int n = std::snprintf(nullptr, 0, fmt, args...);
  if (n <= 0) return {};
  std::string out(static_cast<std::size_t>(n), '\0');
  std::snprintf(out.data(), out.size() + 1, fmt, args...);
  return out;
}
/// A relative error as a signed percentage, "+1.23 %".
inline std::string percent(double v) { return format("%+.2f %%", 100.0 * v); }

}  // namespace granflow::crosscheck
