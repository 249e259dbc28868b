#pragma once
#include <random>
#include <string>

namespace granflow {

/// A distribution of disk diameters, in d. Written on the command line as
/// `mono`, `uniform:LO:HI` or `binary:D1:D2:FRACTION` (FRACTION = number fraction of D1).
struct DiameterDistribution {
  enum class Kind { kMono, kUniform, kBinary };
  Kind kind = Kind::kUniform;
  double lo = 0.5;        ///< uniform: smallest diameter; binary: D1; mono: the diameter, in d
  double hi = 1.5;        ///< uniform: largest diameter; binary: D2, in d
  double fraction = 0.5;  ///< binary: number fraction of D1

  /// Parses the command-line form; throws InputError naming `what` on a bad value.
  static DiameterDistribution parse(const std::string& text, const std::string& what);
  /// The command-line form, parse(to_string()) gives the same distribution.
  std::string to_string() const;

  double mean() const;          ///< <D>, in d
  double mean_square() const;   ///< <D^2>, in d^2 (13/12 for the paper's uniform [0.5, 1.5])
  double max_diameter() const;  ///< largest diameter that can be drawn, in d
  double mean_area() const;     ///< pi/4 <D^2>, in d^2
  /// Material density making the mean grain mass 1: rho = 1 / (pi/4 <D^2>), in m_p / d^2.
  double density() const;

  double draw(std::mt19937_64& rng) const;  ///< one diameter, in d
};

}  // namespace granflow
