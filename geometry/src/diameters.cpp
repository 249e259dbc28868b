#include "granflow/geometry/diameters.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "granflow/geometry/error.hpp"
#include "granflow/geometry/rng.hpp"
#include "granflow/geometry/units.hpp"

namespace granflow {
namespace {

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

double positive_number(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(v > 0.0) || !std::isfinite(v))
    throw InputError(what + ": '" + text + "' is not a positive number");
  return v;
}

}  // namespace

DiameterDistribution DiameterDistribution::parse(const std::string& text, const std::string& what) {
  const auto parts = split(text, ':');
  const std::string allowed =
      "allowed: mono, mono:D, uniform:LO:HI (0 < LO <= HI), binary:D1:D2:FRACTION (0 < FRACTION < "
      "1)";
  DiameterDistribution d;
  if (parts.empty()) throw InputError(what + ": empty; " + allowed);
  if (parts[0] == "mono" && parts.size() <= 2) {
    d.kind = Kind::kMono;
    d.lo = d.hi = parts.size() == 2 ? positive_number(parts[1], what) : 1.0;
  } else if (parts[0] == "uniform" && parts.size() == 3) {
    d.kind = Kind::kUniform;
    d.lo = positive_number(parts[1], what);
    d.hi = positive_number(parts[2], what);
    if (d.hi < d.lo) throw InputError(what + ": '" + text + "' has HI < LO; " + allowed);
  } else if (parts[0] == "binary" && parts.size() == 4) {
    d.kind = Kind::kBinary;
    d.lo = positive_number(parts[1], what);
    d.hi = positive_number(parts[2], what);
    d.fraction = positive_number(parts[3], what);
    if (d.fraction >= 1.0) throw InputError(what + ": FRACTION must be below 1; " + allowed);
  } else {
    throw InputError(what + ": '" + text + "' is not a diameter distribution; " + allowed);
  }
  // Within what a cell grid and one time step can serve (a 1e-200 d grain passed the
  // time-step check through an underflow and hung the wall deposition).
  const double smallest = std::min(d.lo, d.hi), largest = std::max(d.lo, d.hi);
  if (smallest < 1e-3 || largest > 1e3 || largest > 100.0 * smallest)
    throw InputError(what + ": '" + text +
                     "' is out of range; allowed: diameters from 0.001 to 1000 d, the largest "
                     "at most 100 times the smallest");
  return d;
}

std::string DiameterDistribution::to_string() const {
  std::ostringstream out;
  out.precision(17);
  switch (kind) {
    case Kind::kMono:
      out << "mono:" << lo;
      break;
    case Kind::kUniform:
      out << "uniform:" << lo << ':' << hi;
      break;
    case Kind::kBinary:
      out << "binary:" << lo << ':' << hi << ':' << fraction;
      break;
  }
  return out.str();
}

double DiameterDistribution::mean() const {
  switch (kind) {
    case Kind::kMono:
      return lo;
    case Kind::kUniform:
      return 0.5 * (lo + hi);
    case Kind::kBinary:
      return fraction * lo + (1.0 - fraction) * hi;
  }
  return lo;
}

double DiameterDistribution::mean_square() const {
  switch (kind) {
    case Kind::kMono:
      return lo * lo;
    // <D^2> of a uniform law on [a, b] is (a^2 + a b + b^2) / 3: 13/12 for [0.5, 1.5].
    case Kind::kUniform:
      return (lo * lo + lo * hi + hi * hi) / 3.0;
    case Kind::kBinary:
      return fraction * lo * lo + (1.0 - fraction) * hi * hi;
  }
  return lo * lo;
}

double DiameterDistribution::max_diameter() const { return kind == Kind::kMono ? lo : hi; }
double DiameterDistribution::mean_area() const { return 0.25 * kPi * mean_square(); }
double DiameterDistribution::density() const { return 1.0 / mean_area(); }

double DiameterDistribution::draw(std::mt19937_64& rng) const {
  switch (kind) {
    case Kind::kMono:
      return lo;
    case Kind::kUniform:
      return lo + (hi - lo) * uniform01(rng);
    case Kind::kBinary:
      return uniform01(rng) < fraction ? lo : hi;
  }
  return lo;
}

}  // namespace granflow
