#pragma once
/// \file json_reader.hpp
/// The strict reader of granflow's JSON documents (fits.json, an aggregate's steady.json, a
/// part of the cross-check): every value is reached by its key, and a missing key or a value
/// of the wrong kind is an InputError naming the document and the value's JSON pointer
/// ("w/fits.json: /state_points/1/tau2/quality/status is missing"). A document's reader reads
/// the keys it knows into its type; a key that only newer versions write is read only if
/// present (has), with the default its type documents.
///
/// Conventions shared by the documents: a NaN is written as null (nlohmann's dump) and reads
/// back as NaN; counts are integers >= 0.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace granflow {

/// A value of a document with its JSON pointer, for errors that say where. The value and
/// the source name are referenced, not copied: both must outlive the reader and every reader
/// taken from it.
class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, const std::string& source, std::string pointer = "")
      : j_(j), source_(source), pointer_(std::move(pointer)) {}

  /// True when the value is an object with \a key.
  bool has(const char* key) const { return j_.is_object() && j_.contains(key); }
  /// The member \a key; "is missing" when there is none.
  JsonReader operator[](const char* key) const;
  /// The number of elements of an array; "is not an array" otherwise.
  std::size_t size() const;
  /// Element \a i of an array.
  JsonReader operator[](std::size_t i) const;
  /// The keys of an object, in its order (nlohmann::json's: sorted); "is not an object".
  std::vector<std::string> keys() const;

  /// A number; null (a NaN when written) reads as NaN.
  double number() const;
  /// An array of numbers (each as number()).
  std::vector<double> numbers() const;
  /// An integer >= 0.
  std::size_t count() const;
  /// An integer of either sign.
  std::int64_t integer() const;
  bool boolean() const;
  std::string text() const;

  const nlohmann::json& value() const { return j_; }
  const std::string& pointer() const { return pointer_; }
  /// Throws InputError "<source>: <pointer><below> <what>" (the document itself when the
  /// pointer is empty).
  [[noreturn]] void fail(const std::string& what, const std::string& below = "") const;

 private:
  const nlohmann::json& j_;
  const std::string& source_;
  std::string pointer_;
};

}  // namespace granflow
