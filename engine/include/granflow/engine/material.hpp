#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/geometry/field_rule.hpp"

namespace granflow {

/// How the normal damping depends on the pair (see docs/model.md).
enum class DampingConvention {
  kRestitution,  ///< eta_n = 2 zeta sqrt(k_n m_eff): every pair, walls included, bounces with e_n
  kLammps,       ///< eta_n = m_eff gamma_n, gamma_n fixed so two mean grains bounce with e_n
};
DampingConvention parse_damping(const std::string& text, const std::string& what);
const char* to_string(DampingConvention c);

/// What the user sets: the grains' material and the time step.
struct Material {
  double stiffness = 0.0;        ///< k_n, in m_p gamma_w^2 (force per overlap length)
  double stiffness_ratio = 0.5;  ///< k_t / k_n
  double restitution = 0.5;      ///< e_n of a binary collision
  DampingConvention damping = DampingConvention::kRestitution;
  double friction = 0.4;            ///< mu_p, Coulomb coefficient
  double tangential_damping = 0.0;  ///< eta_t / eta_n (0: none)
  double dt_fraction = 1.0 / 25.0;  ///< dt / t_c

  /// Throws InputError naming the field of a value out of range (material_rules: with its
  /// manifest key and command-line option).
  void validate() const;
};

/// The validation table of Material (field_rule.hpp): Material::validate checks against it,
/// and the manifest's /material keys take their ranges from it.
const std::vector<FieldRule>& material_rules();

/// The material as task files hold it (a task's parameters, hence its identity): kn,
/// kt_ratio, restitution, damping, friction, tangential_damping, dt_fraction.
/// One field of Material in its one serial form: \a key is its JSON key and, prefixed
/// "material.", its configuration property; \a number the member it holds (nullptr for the
/// damping convention, a word: to_string / parse_damping).
struct MaterialField {
  const char* key;
  double Material::*number;
};
/// Every field, in the order a configuration stores them (kn, kt_ratio, restitution,
/// damping, friction, tangential_damping, dt_fraction): the table that material_to_json,
/// material_from_json, store_material and stored_material (protocols.hpp) all iterate.
const std::vector<MaterialField>& material_fields();

nlohmann::json material_to_json(const Material& m);
/// The inverse of material_to_json; \a where names the document in errors.
Material material_from_json(const nlohmann::json& j, const std::string& where);

/// The contact law's constants derived from a Material, for grains of mean mass 1.
struct ContactModel {
  Material material;
  double zeta = 0.0;            ///< damping ratio that gives e_n with the clip
  double collision_time = 0.0;  ///< t_c of two mean grains (m_eff = 1/2), in 1/gamma_w
  double dt = 0.0;              ///< time step, in 1/gamma_w
  double gamma_n = 0.0;         ///< lammps convention: damping per unit reduced mass, in gamma_w

  static ContactModel make(const Material& m);
  /// eta_n for a pair of reduced mass m_eff (in m_p), in m_p gamma_w.
  double normal_damping(double reduced_mass) const;
  /// Collision time of a pair of reduced mass m_eff, in 1/gamma_w.
  double pair_collision_time(double reduced_mass) const;
};

}  // namespace granflow
