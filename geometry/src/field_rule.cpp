#include "granflow/geometry/field_rule.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "granflow/geometry/error.hpp"

namespace granflow {

std::string rule_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string FieldRule::name() const {
  std::string out(field), also;
  if (!manifest.empty()) also += "manifest " + std::string(manifest);
  if (!option.empty())
    also += (also.empty() ? "" : ", ") + std::string("option ") + std::string(option);
  return also.empty() ? out : out + " (" + also + ")";
}

bool FieldRule::admits(double v) const {
  if (std::isnan(v) || v > max) return false;
  return min_exclusive ? v > min : v >= min;
}

void FieldRule::check(double v) const {
  if (!admits(v)) refuse(rule_number(v) + " is out of range; allowed: " + std::string(allowed));
}

void FieldRule::refuse(const std::string& why) const { throw InputError(name() + ": " + why); }

void FieldRule::check(const std::vector<double>& values, std::size_t min_size) const {
  if (values.size() < min_size)
    refuse("needs at least " + std::to_string(min_size) + (min_size == 1 ? " value" : " values") +
           ", got " + std::to_string(values.size()));
  for (double v : values) check(v);
}

const FieldRule& rule_of(const std::vector<FieldRule>& table, std::string_view field) {
  for (const FieldRule& r : table)
    if (r.field == field) return r;
  throw std::logic_error("no validation rule for the field " + std::string(field));
}

}  // namespace granflow
