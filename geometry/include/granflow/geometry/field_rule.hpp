#pragma once
/// \file field_rule.hpp
/// One validation table per spec, shared by the library, the manifest and the command line:
/// each rule names a field of a spec in every spelling a user may have written it (the
/// library's member, the manifest key, the command-line option) with the range allowed. The
/// library checks values against it, the manifest schema takes its ranges from it, and an
/// error names the field in all three spellings, whichever front end the value came from.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace granflow {

struct FieldRule {
  std::string_view field;     ///< the spec's member, e.g. "count"
  std::string_view manifest;  ///< its manifest key(s), "" if none, e.g. "/crosscheck/cell/N"
  std::string_view option;    ///< its command-line option(s), "" if none, e.g. "--cell-n"
  double min = -1e300;        ///< smallest allowed value (of each element for a list)
  double max = 1e300;         ///< largest allowed value
  bool min_exclusive = false;
  std::string_view allowed;  ///< the range in words, e.g. "10 <= N <= 100000"

  /// "count (manifest /crosscheck/cell/N, option --cell-n)".
  std::string name() const;
  /// True if \a v lies in the range (NaN never does).
  bool admits(double v) const;
  /// Throws InputError "<name>: <v> is out of range; allowed: <allowed>" unless admits(v).
  void check(double v) const;
  /// Throws InputError "<name>: <why>": for a condition the range alone cannot state.
  [[noreturn]] void refuse(const std::string& why) const;
  /// check() for every element, and at least \a min_size of them ("needs at least ...").
  void check(const std::vector<double>& values, std::size_t min_size = 1) const;
};

/// \a v as the rules' messages print values (6 significant digits), for refuse() texts.
std::string rule_number(double v);

/// The rule of \a field in \a table; throws std::logic_error if there is none (a typo in
/// the caller, not bad input).
const FieldRule& rule_of(const std::vector<FieldRule>& table, std::string_view field);

}  // namespace granflow
