#include "granflow/eddm/eos.hpp"

namespace granflow::eddm {

double hard_disk_z(double eta) {
  const double u = 1.0 - eta;
  const double e2 = eta * eta;
  return (1.0 + e2 / 8.0) / (u * u) - e2 * e2 / (64.0 * u * u * u * u);
}

double hard_disk_z_virial(double eta) {
  // B_k / B_2^{k-1} for k = 2..10 (B_3 = 4/3 - sqrt(3)/pi, B_4 = 2 - 9 sqrt(3)/(2 pi) + 10/pi^2).
  static constexpr double kReduced[] = {1.0,       0.78200443, 0.53223180, 0.33355604, 0.1988425,
                                        0.1148728, 0.0649930,  0.0362193,  0.0199537};
  const double x = 2.0 * eta;
  double z = 1.0, power = 1.0;
  for (double b : kReduced) {
    power *= x;
    z += b * power;
  }
  return z;
}

double mixture_z(double eta, double mean_diameter, double mean_square_diameter) {
  const double ideal = 1.0 / (1.0 - eta);
  const double ratio = mean_diameter * mean_diameter / mean_square_diameter;
  return ideal + ratio * (hard_disk_z(eta) - ideal);
}

}  // namespace granflow::eddm
