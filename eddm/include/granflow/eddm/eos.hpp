#pragma once
/// \file eos.hpp
/// Reference equations of state of the hard-disk fluid, for validation. eta is the area
/// fraction; Z = P A / (N k T) the compressibility factor.

namespace granflow::eddm {

/// Henderson's equation (Mol. Phys. 30, 971 (1975)), Z = (1 + eta^2/8) / (1 - eta)^2, with
/// Luding's correction (S. Luding, Phys. Rev. E 63, 042201 (2001): contact value
/// g = (1 - 7 eta/16)/(1 - eta)^2 - eta^3 / (128 (1 - eta)^4), Z = 1 + 2 eta g):
/// Z = Z_H - eta^4 / (64 (1 - eta)^4). Accurate to ~1e-3 in the fluid, eta <= 0.65.
double hard_disk_z(double eta);

/// The virial series to the tenth coefficient, Z = 1 + sum_k (B_k / B_2^{k-1}) (2 eta)^{k-1}
/// (B_2 rho = 2 eta): B_3, B_4 exact, B_5..B_10 of Clisby & McCoy, J. Stat. Phys. 122, 15
/// (2006), table 1. The truncation is below 1e-3 up to eta = 0.4 and ~0.5 % at eta = 0.5.
double hard_disk_z_virial(double eta);

/// A mixture of disks with diameter moments <s> and <s^2> (number averages, in d): Santos,
/// Yuste & Lopez de Haro, Mol. Phys. 96, 1 (1999), their 2D form
///   Z = 1/(1 - eta) + (<s>^2/<s^2>) [Z_mono(eta) - 1/(1 - eta)],
/// with Z_mono = hard_disk_z. Exact second virial coefficient, equal to Z_mono for one size.
double mixture_z(double eta, double mean_diameter, double mean_square_diameter);

}  // namespace granflow::eddm
