#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "granflow/geometry/cell.hpp"
#include "granflow/geometry/diameters.hpp"
#include "granflow/geometry/particles.hpp"

namespace granflow {

/// Rigid motion of the walls. The sign convention is in units.hpp.
struct WallState {
  double top_vx = 0.0;     ///< x velocity of the top wall, in d gamma_w (+U_w in positive shear)
  double bottom_vx = 0.0;  ///< x velocity of the bottom wall, in d gamma_w (-U_w)
  double top_vy = 0.0;     ///< y velocity of the top wall (pressure control), in d gamma_w
  double top_fx = 0.0;     ///< last force of the grains on the top wall, x, in m_p d gamma_w^2
  double top_fy = 0.0;     ///< same, y
  double bottom_fx = 0.0;  ///< last force of the grains on the bottom wall, x
  double bottom_fy = 0.0;  ///< same, y
};

/// Tangential spring of one contact, keyed by the pair of disk ids (lo < hi). The
/// displacement is measured along t = (-n_y, n_x), n = (r_lo - r_hi) / |r_lo - r_hi|.
struct ContactHistory {
  std::uint32_t lo = 0;
  std::uint32_t hi = 0;
  double xi = 0.0;  ///< accumulated tangential displacement, in d
};

/// Everything a restart needs: the cell, every disk, the wall motion, the contact history,
/// the clock, the RNG state and the engines' bookkeeping. Versioned on disk (config_io.hpp).
struct Configuration {
  Cell cell;
  DiameterDistribution diameters;  ///< the distribution the disks were drawn from
  double density = 0.0;            ///< material density, in m_p / d^2
  Particles particles;
  WallState walls;
  std::vector<ContactHistory> history;
  double time = 0.0;       ///< simulated time, in 1 / gamma_w
  std::uint64_t step = 0;  ///< steps taken (soft engine) or events (eddm)
  std::string rng_state;   ///< std::mt19937_64 state as its stream form; may be empty
  /// Named settings that travel with the configuration (the material it was made with, the
  /// command that made it). Keys and values contain no white space.
  std::vector<std::pair<std::string, std::string>> properties;
  /// The value of a property, or \a fallback if absent.
  std::string property(const std::string& key, const std::string& fallback = "") const;
  void set_property(const std::string& key, const std::string& value);

  /// Force and torque on each disk from the last force evaluation (velocity Verlet needs
  /// them at the start of the next step). Empty when unknown (a new configuration).
  std::vector<double> fx, fy, torque;
  /// Positions at the last neighbour-list build (empty when unknown). With them a
  /// restarted run rebuilds exactly the list the interrupted run had.
  std::vector<double> list_x, list_y;

  /// Throws InputError if arrays disagree in length, ids repeat, or values are not finite.
  void validate(const std::string& source) const;
};

}  // namespace granflow
