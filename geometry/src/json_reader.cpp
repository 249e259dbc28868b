// The strict reader of granflow's JSON documents (json_reader.hpp).
#include "granflow/geometry/json_reader.hpp"

#include <limits>

#include "granflow/geometry/error.hpp"

namespace granflow {

JsonReader JsonReader::operator[](const char* key) const {
  if (!has(key)) fail("is missing", std::string("/") + key);
  return {j_.at(key), source_, pointer_ + "/" + key};
}

std::size_t JsonReader::size() const {
  if (!j_.is_array()) fail("is not an array");
  return j_.size();
}

JsonReader JsonReader::operator[](std::size_t i) const {
  if (i >= size()) fail("has no element " + std::to_string(i));
  return {j_.at(i), source_, pointer_ + "/" + std::to_string(i)};
}

std::vector<std::string> JsonReader::keys() const {
  if (!j_.is_object()) fail("is not an object");
  std::vector<std::string> out;
  for (auto it = j_.begin(); it != j_.end(); ++it) out.push_back(it.key());
  return out;
}

double JsonReader::number() const {
  if (j_.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j_.is_number()) fail("is not a number");
  return j_.get<double>();
}

std::vector<double> JsonReader::numbers() const {
  std::vector<double> out;
  const std::size_t n = size();
  for (std::size_t i = 0; i < n; ++i) out.push_back((*this)[i].number());
  return out;
}

std::size_t JsonReader::count() const {
  if (!j_.is_number_unsigned()) fail("is not a count (an integer >= 0)");
  return j_.get<std::size_t>();
}

std::int64_t JsonReader::integer() const {
  if (!j_.is_number_integer()) fail("is not an integer");
  return j_.get<std::int64_t>();
}

bool JsonReader::boolean() const {
  if (!j_.is_boolean()) fail("is not true or false");
  return j_.get<bool>();
}

std::string JsonReader::text() const {
  if (!j_.is_string()) fail("is not a string");
  return j_.get<std::string>();
}

void JsonReader::fail(const std::string& what, const std::string& below) const {
  const std::string where = pointer_ + below;
  throw InputError(source_ + ": " + (where.empty() ? std::string("the document") : where) + " " +
                   what);
}

}  // namespace granflow
