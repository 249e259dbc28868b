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

const std::vector<FieldRule>& material_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"stiffness", "/material/kn", "--kn", 0, 1e14, true, "0 < k_n <= 1e14"},
    {"stiffness_ratio", "/material/kt_ratio", "--kt-ratio", 0, 10, false, "0 <= k_t/k_n <= 10"},
    {"restitution", "/material/restitution", "--restitution", 0, 1, true, "0 < e_n <= 1"},
    {"friction", "/material/friction", "--friction", 0, 10, false, "0 <= mu_p <= 10"},
    {"tangential_damping", "/material/tangential_damping", "--tangential-damping", 0, 10, false, "0 <= eta_t/eta_n <= 10"},
    // A time step above t_c / 5 no longer resolves a collision of the two smallest grains.
    {"dt_fraction", "/material/dt_fraction", "--dt-fraction", 0, 0.2, true, "0 < dt/t_c <= 0.2"},
  };
  // clang-format on
  return rules;
}

void Material::validate() const {
  const auto& rules = material_rules();
  rule_of(rules, "stiffness").check(stiffness);
  rule_of(rules, "stiffness_ratio").check(stiffness_ratio);
  rule_of(rules, "restitution").check(restitution);
  rule_of(rules, "friction").check(friction);
  rule_of(rules, "tangential_damping").check(tangential_damping);
  rule_of(rules, "dt_fraction").check(dt_fraction);
}

const std::vector<MaterialField>& material_fields() {
  static const std::vector<MaterialField> fields = {
      {"kn", &Material::stiffness},
      {"kt_ratio", &Material::stiffness_ratio},
      {"restitution", &Material::restitution},
      {"damping", nullptr},
      {"friction", &Material::friction},
      {"tangential_damping", &Material::tangential_damping},
      {"dt_fraction", &Material::dt_fraction},
  };
  return fields;
}

nlohmann::json material_to_json(const Material& m) {
  nlohmann::json out = nlohmann::json::object();
  for (const MaterialField& f : material_fields()) {
    if (f.number != nullptr)
      out[f.key] = m.*f.number;
    else
      out[f.key] = to_string(m.damping);
  }
  return out;
}

Material material_from_json(const nlohmann::json& j, const std::string& where) {
  Material out;
  for (const MaterialField& f : material_fields()) {
    if (f.number != nullptr)
      out.*f.number = j.at(f.key).get<double>();
    else
      out.damping = parse_damping(j.at(f.key).get<std::string>(), where + "." + std::string(f.key));
  }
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
