#include "granflow/analysis/fabric_orientation.hpp"

#include <algorithm>
#include <cmath>

#include "granflow/geometry/fabric.hpp"

namespace granflow::analysis {

namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

/// The folded frame's fabric from its components along the drive.
Fabric folded_fabric(double shear, double normal) {
  Fabric f;
  f.contacts = 1;  // a mean tensor: any count but zero
  f.tensor << 0.5 + normal / 4.0, -shear / 4.0, -shear / 4.0, 0.5 - normal / 4.0;
  return f;
}

}  // namespace

FabricOrientation fabric_orientation(const std::vector<double>& t, const std::vector<double>& shear,
                                     const std::vector<double>& normal, double plateau_from) {
  FabricOrientation o;
  const std::size_t n = std::min({t.size(), shear.size(), normal.size()});
  if (n == 0) return o;
  for (std::size_t j = 0; j < n; ++j) {
    const Fabric f = folded_fabric(shear[j], normal[j]);
    o.anisotropy.push_back(f.anisotropy());
    double theta = f.direction() * kDegrees;
    if (j > 0)  // the axis is a line: the branch nearest the sample before
      theta += 180.0 * std::round((o.direction.back() - theta) / 180.0);
    o.direction.push_back(theta);
  }
  o.first_anisotropy = o.anisotropy.front();
  o.first_direction = o.direction.front();
  const auto lowest = std::min_element(o.anisotropy.begin(), o.anisotropy.end());
  o.min_anisotropy = *lowest;
  o.min_time = t[static_cast<std::size_t>(lowest - o.anisotropy.begin())];
  // The plateau (the last sample when no sample lies in it): the mean anisotropy, and the
  // direction of the mean fabric (a mean of angles would depend on each one's branch).
  double a = 0.0, s = 0.0, c = 0.0;
  std::size_t in = 0;
  for (std::size_t j = 0; j < n; ++j)
    if (t[j] >= plateau_from) {
      a += o.anisotropy[j];
      s += shear[j];
      c += normal[j];
      ++in;
    }
  if (in == 0) {
    a = o.anisotropy.back();
    s = shear[n - 1];
    c = normal[n - 1];
    in = 1;
  }
  const double m = static_cast<double>(in);
  o.relaxed_anisotropy = a / m;
  o.relaxed_direction = folded_fabric(s / m, c / m).direction() * kDegrees;
  for (std::size_t j = 1; j < n; ++j)
    if ((shear[j - 1] < 0.0) != (shear[j] < 0.0)) {
      const double w = shear[j - 1] / (shear[j - 1] - shear[j]);
      o.half_turn_time = t[j - 1] + w * (t[j] - t[j - 1]);
      o.half_turn_normal = normal[j - 1] + w * (normal[j] - normal[j - 1]);
      break;
    }
  return o;
}

}  // namespace granflow::analysis
