#include "granflow/engine/material.hpp"

#include <cmath>

#include "granflow/engine/damping.hpp"
#include "granflow/geometry/error.hpp"

namespace granflow {

DampingConvention parse_damping(const std::string& text, const std::string& what) {
  if (text == "restitution") return DampingConvention::kRestitution;
  if (text == "lammps") return DampingConvention::kLammps;
  throw InputError(what + ": '" + text +
                   "' is not a damping convention; allowed: restitution, lammps");
}

const char* to_string(DampingConvention c) {
  return c == DampingConvention::kLammps ? "lammps" : "restitution";
}

void Material::validate(const std::string& prefix) const {
  auto need = [&](bool ok, const char* name, const char* allowed, double v) {
    if (!ok)
      throw InputError(prefix + name + ": " + std::to_string(v) +
                       " is out of range; allowed: " + allowed);
  };
  need(stiffness > 0.0 && std::isfinite(stiffness), "kn", "k_n > 0", stiffness);
  need(stiffness_ratio >= 0.0 && stiffness_ratio <= 10.0, "kt-ratio", "0 <= k_t/k_n <= 10",
       stiffness_ratio);
  need(restitution > 0.0 && restitution <= 1.0, "restitution", "0 < e_n <= 1", restitution);
  need(friction >= 0.0 && friction <= 10.0, "friction", "0 <= mu_p <= 10", friction);
  need(tangential_damping >= 0.0 && tangential_damping <= 10.0, "tangential-damping",
       "0 <= eta_t/eta_n <= 10", tangential_damping);
  // A time step above t_c / 5 no longer resolves a collision of the two smallest grains.
  need(dt_fraction > 0.0 && dt_fraction <= 0.2, "dt-fraction", "0 < dt/t_c <= 0.2", dt_fraction);
}

nlohmann::json material_to_json(const Material& m) {
  return {{"kn", m.stiffness},
          {"kt_ratio", m.stiffness_ratio},
          {"restitution", m.restitution},
          {"damping", to_string(m.damping)},
          {"friction", m.friction},
          {"tangential_damping", m.tangential_damping},
          {"dt_fraction", m.dt_fraction}};
}

Material material_from_json(const nlohmann::json& j, const std::string& where) {
  Material out;
  out.stiffness = j.at("kn").get<double>();
  out.stiffness_ratio = j.at("kt_ratio").get<double>();
  out.restitution = j.at("restitution").get<double>();
  out.damping = parse_damping(j.at("damping").get<std::string>(), where + ".damping");
  out.friction = j.at("friction").get<double>();
  out.tangential_damping = j.at("tangential_damping").get<double>();
  out.dt_fraction = j.at("dt_fraction").get<double>();
  return out;
}

ContactModel ContactModel::make(const Material& m) {
  ContactModel model;
  model.material = m;
  model.zeta = damping_ratio_for_restitution(m.restitution);
  const double mean_reduced_mass = 0.5;  // two grains of mean mass m_p = 1
  const double omega0 = std::sqrt(m.stiffness / mean_reduced_mass);
  model.collision_time = clipped_collision(model.zeta).duration / omega0;
  model.dt = m.dt_fraction * model.collision_time;
  model.gamma_n = 2.0 * model.zeta * omega0;
  return model;
}

double ContactModel::normal_damping(double reduced_mass) const {
  if (material.damping == DampingConvention::kLammps) return reduced_mass * gamma_n;
  return 2.0 * zeta * std::sqrt(material.stiffness * reduced_mass);
}

double ContactModel::pair_collision_time(double reduced_mass) const {
  const double omega0 = std::sqrt(material.stiffness / reduced_mass);
  const double pair_zeta =
      normal_damping(reduced_mass) / (2.0 * std::sqrt(material.stiffness * reduced_mass));
  return clipped_collision(pair_zeta).duration / omega0;
}

}  // namespace granflow
