// The validation tables of the cross-check's specs (field_rule.hpp) and their checks.
#include <string>

#include "internal.hpp"

namespace granflow::crosscheck {

const std::vector<FieldRule>& gas_crosscheck_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"count", "/crosscheck/gas/N", "--n", 16, 100000, false, "16 <= N <= 100000"},
    {"packing_fractions", "/crosscheck/gas/phi/*", "--phi", 0, 0.8, true, "0 < phi <= 0.8"},
    {"stiffness", "/crosscheck/gas/stiffness/*", "--stiffness", 10, 1e12, false, "10 <= S <= 1e12, at least three rungs"},
    {"duration", "/crosscheck/gas/duration", "--duration", 0, 1e6, true, "0 < duration <= 1e6"},
    {"hard_collisions", "/crosscheck/gas/collisions", "--hard-collisions", 0, 1e7, true, "0 < collisions per disk <= 1e7"},
    {"samples", "", "--samples", 2, 1e9, false, "blocks <= samples <= 1e9"},
    {"blocks", "", "--blocks", 2, 1e6, false, "2 <= blocks <= samples"},
  };
  // clang-format on
  return rules;
}

const std::vector<FieldRule>& sheared_crosscheck_rules() {
  // clang-format off
  static const std::vector<FieldRule> rules = {
    {"count", "/crosscheck/cell/N", "--cell-n", 10, 100000, false, "10 <= N <= 100000"},
    {"length", "/crosscheck/cell/L", "--cell-length", 6, 100000, false, "6 d <= L <= 100000 d"},
    // Growth stalls at 0.8 (growth.hpp); below 0.5 the walled cell is a dilute gas.
    {"packing_fractions", "/crosscheck/cell/phi_binary/* or /crosscheck/cell/phi_dense/*", "--part2-phi or --part3-phi", 0.5, 0.8, false, "0.5 <= phi_G <= 0.8"},
    {"frictions", "/crosscheck/cell/friction/*", "--friction", 0, 10, false, "0 <= mu_p <= 10"},
    {"restitution", "/crosscheck/cell/restitution or /crosscheck/cell/restitution_binary", "--restitution", 0, 1, true, "0 < e_n <= 1"},
    {"kt_ratio", "", "--kt-ratio", 0, 10, true, "0 < k_t/k_n <= 10"},
    {"tangential_restitution", "", "--tangential-restitution", -1, 1, false, "-1 <= beta_0 <= 1"},
    {"stiffness", "/crosscheck/cell/stiffness/*", "--cell-stiffness", 10, 1e12, false, "10 <= S = k_n/(P d) <= 1e12"},
    {"tc_stiffness", "", "--tc-stiffness", 0, 1e12, false, "0 (the largest S) or 10 <= S <= 1e12"},
    {"equilibrate", "/crosscheck/cell/equilibrate", "--equilibrate-strain", 0, 1e6, true, "0 < strain <= 1e6"},
    {"strain", "/crosscheck/cell/strain or /crosscheck/cell/strain_binary", "--cell-strain", 0, 1e6, true, "0 < strain <= 1e6"},
    {"discard", "", "--discard", 0, 1e6, false, "0 <= strain <= 1e6"},
    {"sample_every", "", "--sample-every", 0, 1e6, true, "0 < strain, at most half the measured strain"},
    {"blocks", "", "--blocks", 2, 1e6, false, "2 <= blocks <= 1e6"},
    {"max_collision_rate", "", "--max-collision-rate", 0, 1e300, false, ">= 0 (0: off)"},
  };
  // clang-format on
  return rules;
}

void validate(const CrosscheckSpec& spec) {
  const auto& rules = gas_crosscheck_rules();
  auto rule = [&](const char* field) -> const FieldRule& { return rule_of(rules, field); };
  rule("count").check(static_cast<double>(spec.count));
  rule("packing_fractions").check(spec.packing_fractions);
  rule("stiffness").check(spec.stiffness, 3);
  rule("duration").check(spec.duration);
  rule("hard_collisions").check(spec.hard_collisions);
  rule("blocks").check(static_cast<double>(spec.blocks));
  rule("samples").check(static_cast<double>(spec.samples));
  if (spec.samples < spec.blocks)
    rule("samples").refuse(std::to_string(spec.samples) + " samples cannot fill " +
                           std::to_string(spec.blocks) + " blocks");
}

void validate(const ShearedCrosscheckSpec& spec, const std::vector<double>& phis) {
  const auto& rules = sheared_crosscheck_rules();
  auto rule = [&](const char* field) -> const FieldRule& { return rule_of(rules, field); };
  rule("count").check(static_cast<double>(spec.count));
  rule("length").check(spec.length);
  rule("packing_fractions").check(phis);
  rule("frictions").check(spec.frictions);
  rule("restitution").check(spec.restitution);
  rule("kt_ratio").check(spec.kt_ratio);
  rule("stiffness").check(spec.stiffness);
  rule("tc_stiffness").check(spec.tc_stiffness);
  if (spec.tc_stiffness > 0.0 && spec.tc_stiffness < 10.0)
    rule("tc_stiffness")
        .refuse(std::to_string(spec.tc_stiffness) +
                " is out of range; allowed: " + std::string(rule("tc_stiffness").allowed));
  rule("equilibrate").check(spec.equilibrate);
  rule("strain").check(spec.strain);
  rule("discard").check(spec.discard);
  rule("sample_every").check(spec.sample_every);
  if (spec.sample_every * 2.0 > spec.strain)
    rule("sample_every")
        .refuse(std::to_string(spec.sample_every) +
                " leaves fewer than two samples in the measured strain " +
                std::to_string(spec.strain));
  rule("blocks").check(static_cast<double>(spec.blocks));
  rule("max_collision_rate").check(spec.max_collision_rate);
  rule("tangential_restitution").check(beta0_of(spec));
}

}  // namespace granflow::crosscheck
