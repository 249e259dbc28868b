#pragma once
/// \file
/// The one number format of every file granflow writes: 17 significant digits (%.17g),
/// which reads back to the same double (round trip), so a configuration, a sample file or a
/// result document written and read again gives the same bits.
#include <cstdio>
#include <string>

namespace granflow {

/// \a v with 17 significant digits.
inline std::string exact_text(double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.17g", v);
  return std::string(buf, static_cast<std::size_t>(n));
}

/// Appends exact_text(\a v) to \a out.
inline void append_exact(std::string& out, double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.17g", v);
  out.append(buf, static_cast<std::size_t>(n));
}

}  // namespace granflow
