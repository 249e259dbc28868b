#pragma once
/// \file aggregate.hpp
/// The aggregate task of a state point: all half periods of all replicas folded together
/// (u and tau are already taken along the drive in samples.csv), averaged at equal time
/// since reversal. Means with standard errors over half periods.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// One row of a reversal chunk's samples.csv.
struct SampleRow {
  std::size_t half = 0, time_index = 0, bin = 0;
  double direction = 1.0, time = 0.0, y = 0.0;
  bool band = false;
  double phi = 0, u = 0, P = 0, tau = 0, T = 0, Z = 0, wall_P = 0, wall_tau = 0;
  /// The contact fabric in the lab frame, NaN in samples of an older granflow (15 columns).
  double fabric_xx = std::nan(""), fabric_xy = std::nan(""), fabric_yy = std::nan("");
  std::size_t contacts = 0;
  /// The fabric's shear component along the drive, a_s = -4 direction F_xy: a sin 2 theta_a
  /// of the Rothenburg-Bathurst distribution (fabric.hpp) measured so that it is positive in
  /// steady shear (the normals gather along the compression axis, theta_a = 135 degrees for
  /// du/dy > 0) and changes sign through a reversal, like tau.
  double fabric_shear() const { return -4.0 * direction * fabric_xy; }
  /// Its normal component a_n = 2 (F_xx - F_yy) = a cos 2 theta_a, which a reversal (a
  /// mirror x -> -x of the folded frame) leaves unchanged. With a_s it gives the fabric of
  /// the folded frame, F = 1/2 + [[a_n, -a_s], [-a_s, -a_n]] / 4 (trace 1).
  double fabric_normal() const { return 2.0 * (fabric_xx - fabric_yy); }
};
/// Parses samples.csv; InputError naming \a source and the line on a bad row.
std::vector<SampleRow> parse_samples(const std::string& text, const std::string& source);

/// The aggregated tables as CSV text, ready to be written.
struct Aggregate {
  std::string profiles;  ///< time_index,time,bin,y, then mean and sem of phi,u,P,tau,T,Z
  std::string central;   ///< per time: phi_c, P_c, tau_c, mu_c, gamma_c, I_c (mean, sem), halves
  /// Per half period (in the order they were run) and time: phi_c, P_c, tau_c, gamma_c in
  /// the central band, the walls' P and tau (the fit task's estimator and plateau), and the
  /// band's fabric components a_s and a_n.
  std::string halves;
  /// Per half period, time and bin (chunk,half,time_index,bin,u,P): the profiles u(y) and
  /// P(y) of every half period, which the fit task's kappa and its bootstrap resample.
  std::string half_profiles;
  std::size_t half_periods = 0;
};

/// Aggregates the samples of every chunk (one vector per chunk; chunks of different
/// replicas have their own half counters). \a height is H and \a density rho (for I).
Aggregate aggregate_samples(const std::vector<std::vector<SampleRow>>& chunks, double height,
                            double density);

/// The aggregate task: its steady run's shear.json and state.gfc (input 0) and the chunks'
/// samples.csv (inputs 1...) into profiles.csv, central.csv, halves.csv, half_profiles.csv
/// and steady.json under \a dir. Its own source file, outside the simulation kinds' code
/// identity: a change here reruns aggregates, not simulations.
void run_aggregate_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs);

}  // namespace granflow::workflow
