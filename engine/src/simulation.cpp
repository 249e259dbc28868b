// The Simulation itself: its options, its construction from a configuration, the state
// read back out, the energies. The step is in integrator.cpp, the Verlet list and the
// contact history in verlet_list.cpp, a force evaluation in forces.cpp (its fast pair
// loops in pair_kernel.cpp, its reference path in reference.cpp), the walls' drive in
// walls.cpp.
#include "granflow/engine/simulation.hpp"

#include <algorithm>
#include <sstream>

#include "granflow/geometry/error.hpp"
#include "pair_kernel.hpp"
#include "pair_key.hpp"

namespace granflow {

SimulationOptions::PairKernel parse_pair_kernel(const std::string& text, const std::string& key) {
  using K = SimulationOptions::PairKernel;
  if (text == "auto") return K::kAuto;
  if (text == "scalar") return K::kScalar;
  if (text == "split") return K::kSplit;
  if (text == "avx2") return K::kAvx2;
  throw InputError(key + ": '" + text +
                   "' is not a pair kernel; allowed: auto, scalar, split, avx2");
}

bool avx2_available() { return kernel::avx2_available(); }

Simulation::Simulation(Configuration config, const ContactModel& model,
                       const SimulationOptions& options)
    : model_(model), options_(options) {
  config.validate("configuration");
  model_.material.validate();
  kernel_ = options_.pair_kernel;
  // Measured (granflow bench engine, the kernel table): on an AMD EPYC of Zen 2/3 the scalar
  // loop is the fastest, the split loop 0.63-0.78x and its AVX2 form 0.79-0.98x of it; on
  // a Zen 5 EPYC the AVX2 form is 1.24x the scalar loop. So auto measures the two on the
  // run's own steps where there is AVX2 (trial_kernel), and is the scalar loop elsewhere.
  if (kernel_ == SimulationOptions::PairKernel::kAuto) {
    kernel_ = SimulationOptions::PairKernel::kScalar;
    measure_kernel_ = kernel::avx2_available();
  }
  if (kernel_ == SimulationOptions::PairKernel::kAvx2 && !kernel::avx2_available())
    throw InputError(
        "pair kernel avx2: this processor (or build) has no AVX2; use auto, "
        "split or scalar");
  if (!(options_.skin > 0.0))
    throw InputError("skin must be positive, got " + std::to_string(options_.skin));
  cell_ = config.cell;
  diameters_ = config.diameters;
  density_ = config.density;
  p_ = std::move(config.particles);
  walls_ = config.walls;
  time_ = config.time;
  step_ = config.step;
  rng_state_ = config.rng_state;
  properties_ = config.properties;
  const std::size_t n = p_.size();
  flowing_ = p_.count(Body::kFlowing);
  inv_mass_.resize(n);
  inv_inertia_.resize(n);
  double m_min = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool free = p_.body[i] == Body::kFlowing;
    inv_mass_[i] = free ? 1.0 / p_.mass[i] : 0.0;
    inv_inertia_[i] = free ? 1.0 / p_.inertia[i] : 0.0;
    if (!free) p_.omega[i] = 0.0;
    if (free) m_min = m_min == 0.0 ? p_.mass[i] : std::min(m_min, p_.mass[i]);
  }
  // The lightest pair must still be resolved: its collision must last at least 5 steps.
  if (m_min > 0.0) {
    const double t_min = model_.pair_collision_time(0.5 * m_min);
    if (model_.dt > 0.2 * t_min) {
      std::ostringstream msg;
      msg << rule_of(material_rules(), "dt_fraction").name() << ": the time step " << model_.dt
          << " is too large for the stiffness: a collision of the two lightest grains lasts "
          << t_min << " and needs dt <= " << 0.2 * t_min << "; lower dt_fraction or k_n";
      throw InputError(msg.str());
    }
  }
  const bool restart = !config.fx.empty();
  fx_ = restart ? config.fx : std::vector<double>(n, 0.0);
  fy_ = restart ? config.fy : std::vector<double>(n, 0.0);
  torque_ = restart ? config.torque : std::vector<double>(n, 0.0);
  index_walls();
  apply_wall_velocities();
  std::sort(config.history.begin(), config.history.end(), by_key);
  if (options_.reference) {
    for (const ContactHistory& h : config.history) reference_history_[pair_key(h.lo, h.hi)] = h.xi;
    list_x_ = p_.x;  // unused by the reference path, which never rebuilds
    list_y_ = p_.y;
  } else if (!config.list_x.empty()) {
    // Restart: rebuild exactly the list of the interrupted run, from its build positions.
    list_x_ = config.list_x;
    list_y_ = config.list_y;
    build_pair_list(list_x_, list_y_, config.history);
  } else {
    rebuild_with(config.history);
  }
  // A new configuration needs the forces of its initial state; like LAMMPS's setup, this
  // evaluation does not advance the tangential springs.
  if (!restart) compute_forces(0.0);
  if (record_) contacts_step_ = step_;
}

double Simulation::reduced_mass(std::uint32_t i, std::uint32_t j) const {
  const bool wi = p_.body[i] != Body::kFlowing, wj = p_.body[j] != Body::kFlowing;
  // Restitution convention: a wall has infinite mass, so a wall contact bounces with e_n.
  // LAMMPS convention: the wall disk's own mass, as LAMMPS uses for a disk moved by fix move.
  if (model_.material.damping == DampingConvention::kRestitution) {
    if (wi) return p_.mass[j];
    if (wj) return p_.mass[i];
  }
  return p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]);
}

void Simulation::fail(const std::string& cause) const {
  std::ostringstream msg;
  msg << cause << " at step " << step_ << " (time " << time_ << ")";
  throw RunError(msg.str());
}

Configuration Simulation::configuration() const {
  Configuration c;
  c.cell = cell_;
  c.diameters = diameters_;
  c.density = density_;
  c.particles = p_;
  c.walls = walls_;
  c.history = history();
  c.time = time_;
  c.step = step_;
  c.rng_state = rng_state_;
  c.properties = properties_;
  c.fx = fx_;
  c.fy = fy_;
  c.torque = torque_;
  if (!options_.reference) {
    c.list_x = list_x_;
    c.list_y = list_y_;
  }
  return c;
}

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (p_.body[i] == Body::kFlowing)
      e += 0.5 * p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i]) +
           0.5 * p_.inertia[i] * p_.omega[i] * p_.omega[i];
  return e;
}

double Simulation::elastic_energy() const {
  const double kn = model_.material.stiffness, kt = kn * model_.material.stiffness_ratio;
  double e = 0.0;
  for (const ContactRecord& c : contacts_)
    e += 0.5 * kn * c.overlap * c.overlap + 0.5 * kt * c.xi * c.xi;
  return e;
}

}  // namespace granflow
