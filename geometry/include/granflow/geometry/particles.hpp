#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/geometry/units.hpp"

namespace granflow {

/// The struct-of-arrays state of all disks, flowing and wall, shared by both engines.
/// Index order is internal (engines reorder disks for locality); `id` is the stable name of
/// a disk and is what files, contact histories and comparisons use.
struct Particles {
  std::vector<double> x;        ///< centre x, in d
  std::vector<double> y;        ///< centre y, in d
  std::vector<double> vx;       ///< velocity x, in d gamma_w
  std::vector<double> vy;       ///< velocity y, in d gamma_w
  std::vector<double> omega;    ///< angular velocity, counter-clockwise, in gamma_w
  std::vector<double> angle;    ///< orientation, counter-clockwise, in rad
  std::vector<double> radius;   ///< radius, in d
  std::vector<double> mass;     ///< mass, in m_p
  std::vector<double> inertia;  ///< moment of inertia m r^2 / 2, in m_p d^2
  std::vector<std::uint32_t> id;
  std::vector<Body> body;

  std::size_t size() const { return x.size(); }

  /// Appends a disk at rest; mass from the density (in m_p / d^2), inertia m r^2 / 2.
  void add(std::uint32_t disk_id, Body disk_body, double cx, double cy, double r, double density);

  /// Reorders every array so that new index k holds the disk at old index order[k].
  void permute(const std::vector<std::uint32_t>& order);

  /// Number of disks of one body.
  std::size_t count(Body b) const;

  /// Area of all disks of one body, in d^2.
  double area(Body b) const;
};

/// Moment of inertia of a uniform disk, m r^2 / 2 (a sphere would be 2/5 m r^2).
inline double disk_inertia(double mass, double radius) { return 0.5 * mass * radius * radius; }

}  // namespace granflow
