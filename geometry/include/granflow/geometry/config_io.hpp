#pragma once
#include <string>

#include "granflow/geometry/configuration.hpp"

namespace granflow {

/// Version of the granflow configuration format written by this code. Readers accept
/// exactly the versions they know and reject others with a message naming the version.
inline constexpr int kConfigFormatVersion = 1;

/// The granflow configuration format: a line-oriented text file, every double written with
/// 17 significant digits (so it reads back bit-identically), ending with an `end` line so a
/// truncated file is detected. It holds everything a restart needs (configuration.hpp).
std::string format_configuration(const Configuration& config);
/// Parses the granflow format; throws InputError naming `source`, the line and the problem.
Configuration parse_configuration(const std::string& text, const std::string& source);

/// Atomic save (temporary file + rename) and load of the granflow format.
void save_configuration(const Configuration& config, const std::string& path);
Configuration load_configuration(const std::string& path);

}  // namespace granflow
