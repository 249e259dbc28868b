#pragma once
// Small string helpers shared by the workflow's sources (private to workflow/src).
#include <cctype>
#include <string>
#include <vector>

namespace granflow::workflow {

/// \a s without leading and trailing white space.
inline std::string trimmed(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

/// The strings of \a v with \a sep between them.
inline std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace granflow::workflow
