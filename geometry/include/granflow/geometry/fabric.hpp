#pragma once
/// \file fabric.hpp
/// The contact-fabric tensor of a set of contacts (Oda 1982; Rothenburg & Bathurst,
/// Geotechnique 39, 601 (1989)): F = <n n^T> over the contacts' unit normals n, trace 1.
/// Its eigen-decomposition (Eigen's SelfAdjointEigenSolver) gives the anisotropy
/// a = 2 (lambda_1 - lambda_2) of the Rothenburg-Bathurst distribution
/// E(theta) = [1 + a cos 2(theta - theta_a)] / (2 pi), whose fabric has the eigenvalues
/// 1/2 +- a/4, and the principal direction theta_a of the major eigenvalue. Both engines'
/// contacts and any configuration can be measured with it; the soft engine's is
/// `contact_fabric` (engine/measure.hpp).
#include <Eigen/Core>
#include <cstddef>

namespace granflow {

struct Fabric {
  Eigen::Matrix2d tensor = Eigen::Matrix2d::Zero();  ///< <n n^T>; zero without contacts
  std::size_t contacts = 0;

  /// a = 2 (lambda_1 - lambda_2), in [0, 2]: 0 isotropic, 2 all normals along one line.
  double anisotropy() const;
  /// theta_a, the direction of the major principal axis from +x, in radians, in
  /// (-pi/2, pi/2]; 0 for an isotropic fabric.
  double direction() const;
};

/// Accumulates normals (any length: each is normalised) into a fabric.
class FabricSum {
 public:
  /// Adds the contact whose branch vector is (lx, ly); a zero vector is skipped.
  void add(double lx, double ly);
  Fabric result() const;

 private:
  Eigen::Matrix2d sum_ = Eigen::Matrix2d::Zero();
  std::size_t n_ = 0;
};

}  // namespace granflow
