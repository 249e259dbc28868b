// Event-driven hard disks against the hard-disk equation of state: elastic gases in periodic
// boxes, compressibility factor Z = P A / (N k T) from the collisional virial.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/eddm/eos.hpp"
#include "granflow/eddm/gas.hpp"
#include "granflow/geometry/units.hpp"

using namespace granflow;
using namespace granflow::eddm;

namespace {

nlohmann::json elastic_gas(double phi, const char* diameters, std::size_t n,
                           std::uint64_t collisions) {
  HardGasSpec s;
  s.count = n;
  s.packing_fraction = phi;
  s.diameters = DiameterDistribution::parse(diameters, "test");
  s.collisions = collisions;
  s.equilibrate = 100.0;  // the random start of a mixture relaxes slowly
  s.seed = 3;
  return run_hard_gas(s);
}

/// Statistical error (3 sem of the block average) plus 1.5e-3 Z for the accuracy of the
/// reference equation (~1e-3 in the fluid) and the O(1/N) finite-size shift.
void check_z(const nlohmann::json& r, double z_ref) {
  const double z = r["Z"]["mean"].get<double>(), sem = r["Z"]["sem"].get<double>();
  INFO("Z = " << z << " +- " << sem << ", reference " << z_ref);
  CHECK(std::abs(z - z_ref) < 3.0 * sem + 1.5e-3 * z_ref);
  CHECK(sem < 3e-3 * z_ref);  // the run is long enough to mean something
  CHECK(std::abs(r["energy_drift"].get<double>()) < 1e-11);
  CHECK(r["max_overlap"].get<double>() < 1e-12);
}

}  // namespace

TEST_CASE("the reference equations agree where both are accurate", "[eddm][eos]") {
  // Henderson-Luding vs the virial series (Clisby & McCoy 2006) up to eta = 0.4, where the
  // tail beyond B_10 is ~1e-3 (~0.5 % at 0.5).
  for (double eta : {0.1, 0.2, 0.3})
    CHECK(hard_disk_z(eta) == Approx(hard_disk_z_virial(eta)).epsilon(3e-4));
  CHECK(hard_disk_z(0.4) == Approx(hard_disk_z_virial(0.4)).epsilon(1.5e-3));
  CHECK(hard_disk_z(0.5) == Approx(4.1094).epsilon(1e-4));
  // The mixture form reduces to the one-size law and has the exact B_2 of a mixture:
  // Z = 1 + eta (1 + <s>^2/<s^2>) + O(eta^2).
  CHECK(mixture_z(0.4, 1.0, 1.0) == Approx(hard_disk_z(0.4)));
  const double m1 = 1.0, m2 = 13.0 / 12.0, eta = 1e-5;
  CHECK((mixture_z(eta, m1, m2) - 1.0) / eta == Approx(1.0 + m1 * m1 / m2).epsilon(1e-4));
}

TEST_CASE("elastic monodisperse disks follow the hard-disk equation of state", "[eddm][eos]") {
  // Henderson, Mol. Phys. 30, 971 (1975) with Luding's correction, PRE 63, 042201 (2001).
  for (double phi : {0.2, 0.35, 0.5}) {
    INFO("phi = " << phi);
    check_z(elastic_gas(phi, "mono", 500, 100000), hard_disk_z(phi));
  }
}

TEST_CASE("elastic mixtures follow the Santos-Yuste-Lopez de Haro equation of state",
          "[eddm][eos]") {
  // Santos, Yuste & Lopez de Haro, Mol. Phys. 96, 1 (1999), 2D form (eos.hpp), with the
  // moments of the 500 diameters drawn (Z_eos; those of the law differ by ~1 %).
  for (const char* d : {"uniform:0.5:1.5", "binary:1:1.4:0.5"}) {
    INFO(d);
    const auto r = elastic_gas(0.45, d, 500, 100000);
    const auto m = r["diameter_moments"];
    CHECK(r["Z_eos"].get<double>() ==
          Approx(mixture_z(0.45, m[0].get<double>(), m[1].get<double>())));
    check_z(r, r["Z_eos"].get<double>());
  }
}

TEST_CASE("collision rate and pressure agree through the contact value g(sigma)", "[eddm][eos]") {
  // In equilibrium both are exact in the contact value of the pair distribution (2D):
  // Z = 1 + 2 eta g(sigma) and the collision frequency per disk
  // omega = 2 n sigma g(sigma) sqrt(pi T / m) (Enskog; e.g. Luding, PRE 63, 042201).
  // collision_rate is collisions per disk per time, omega / 2.
  const double phi = 0.4;
  const auto r = elastic_gas(phi, "mono", 500, 100000);
  const double g = (r["Z"]["mean"].get<double>() - 1.0) / (2.0 * phi);
  const double n = phi / (kPi / 4.0), T = r["T_final"].get<double>();  // m = sigma = 1
  const double omega = 2.0 * n * g * std::sqrt(kPi * T);
  CHECK(2.0 * r["collision_rate"]["mean"].get<double>() == Approx(omega).epsilon(0.01));
}
