#pragma once
#include <random>
#include <sstream>
#include <string>

namespace granflow {

/// The one random generator of granflow: 64-bit Mersenne twister, seeded explicitly.
using Rng = std::mt19937_64;

/// The generator's full state as text (std's stream form), for restarts.
inline std::string rng_to_string(const Rng& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

/// Restores a state written by rng_to_string.
inline Rng rng_from_string(const std::string& text) {
  Rng rng;
  std::istringstream in(text);
  in >> rng;
  return rng;
}

/// Uniform double in [0, 1) from 53 random bits; unlike std::uniform_real_distribution
/// its result is fixed by the standard generator alone, the same with every library.
inline double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace granflow
