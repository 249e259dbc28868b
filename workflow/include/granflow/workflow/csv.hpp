#pragma once
/// \file csv.hpp
/// The small CSV tables the tasks exchange (a header line, comma-separated cells).
#include <string>
#include <vector>

namespace granflow::workflow {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of a column; InputError naming the column and \a source if absent.
  std::size_t column(const std::string& name) const;
  /// A numeric column; InputError naming the cell if one is not a number.
  std::vector<double> numbers(const std::string& name) const;
  std::string source;
};

/// \a v in the shortest %g form that reads back exactly: %g (six digits) when that is exact,
/// else as many digits as it takes (at most 17).
std::string exact_number(double v);

/// Parses CSV text (no quoting: granflow's tables hold numbers and simple names).
Table parse_csv(const std::string& text, const std::string& source);

}  // namespace granflow::workflow
