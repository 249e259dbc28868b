#include "granflow/geometry/fabric.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace granflow {

double Fabric::anisotropy() const {
  if (contacts == 0) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(tensor);
  const Eigen::Vector2d l = eig.eigenvalues();  // increasing
  return 2.0 * (l(1) - l(0));
}

double Fabric::direction() const {
  if (contacts == 0) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(tensor);
  if (eig.eigenvalues()(1) - eig.eigenvalues()(0) <= 1e-14) return 0.0;
  const Eigen::Vector2d v = eig.eigenvectors().col(1);  // of the major eigenvalue
  double theta = std::atan2(v(1), v(0));
  // A principal axis is a line: fold into (-pi/2, pi/2].
  if (theta > M_PI / 2.0) theta -= M_PI;
  if (theta <= -M_PI / 2.0) theta += M_PI;
  return theta;
}

void FabricSum::add(double lx, double ly) {
  const double len2 = lx * lx + ly * ly;
  if (!(len2 > 0.0)) return;
  const Eigen::Vector2d n(lx, ly);
  sum_ += n * n.transpose() / len2;
  ++n_;
}

Fabric FabricSum::result() const {
  Fabric f;
  f.contacts = n_;
  if (n_ > 0) f.tensor = sum_ / static_cast<double>(n_);
  return f;
}

}  // namespace granflow
