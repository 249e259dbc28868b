#pragma once
#include <cstddef>
#include <vector>

#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/fabric.hpp"
#include "granflow/geometry/fields.hpp"

namespace granflow {

/// Measures the strip fields from the simulation's last step. Needs the contacts of that step
/// (Simulation::record_contacts(true) before it); throws std::logic_error otherwise.
/// Contact stress is resolved in y along each branch vector (the share of its y-extent in a
/// strip), so summing the strips gives the total exactly; in a periodic box disks and
/// branch vectors that cross the y boundary count with their periodic images.
StripFields measure_strips(const Simulation& sim, const std::vector<double>& edges);

/// Wall stresses at the last step (units.hpp): pressure and shear stress along the drive,
/// averaged over both walls, in m_p gamma_w^2.
WallStress wall_stress(const Simulation& sim);

/// Stress of the whole cell: kinetic (about the mean velocity) plus all contacts, over the
/// flowing area. Meant for periodic boxes, where it is the exact virial pressure tensor.
StressTensor global_stress(const Simulation& sim);

/// Slope du/dy (in gamma_w) by least squares (GSL) over the strips whose centres (in d) lie
/// in [lo, hi]; 0 with fewer than two strips there.
double shear_rate_in(const std::vector<double>& centres, const std::vector<double>& u, double lo,
                     double hi);

/// The contact fabric (fabric.hpp) of the contacts of the last recorded step whose
/// midpoint lies in [y0, y1) (the central band: central_band(cell); in a periodic box the
/// midpoint is taken into [0, box height)), wall contacts included;
/// the normal is the branch vector's direction. Needs the contacts of that step
/// (Simulation::record_contacts(true)); throws std::logic_error otherwise.
Fabric contact_fabric(const Simulation& sim, double y0, double y1);
/// contact_fabric of every strip [edges[k], edges[k+1]) in one pass over the contacts
/// (edges increasing, at least two).
std::vector<Fabric> strip_fabrics(const Simulation& sim, const std::vector<double>& edges);

/// Contacts per flowing disk over the whole cell (wall contacts count for the flowing partner).
double mean_coordination(const Simulation& sim);

}  // namespace granflow
