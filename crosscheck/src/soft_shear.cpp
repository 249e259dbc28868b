// The soft engine's steady shear, sampled like eddm's run_hard_shear.
#include <algorithm>
#include <cmath>
#include <vector>

#include "granflow/eddm/sheared_cell.hpp"
#include "granflow/engine/measure.hpp"
#include "granflow/geometry/fields.hpp"
#include "granflow/geometry/statistics.hpp"
#include "internal.hpp"

namespace granflow::crosscheck {

namespace {

/// Contact pairs (by ids) of the soft engine's last recorded step.
std::vector<std::uint64_t> contact_pairs(const SoftSimulation& sim) {
  std::vector<std::uint64_t> out;
  const Particles& p = sim.particles();
  for (const ContactRecord& c : sim.contacts()) {
    const std::uint64_t a = p.id[c.i], b = p.id[c.j];
    out.push_back(std::min(a, b) << 32 | std::max(a, b));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

/// Steady shear of the soft engine measured like run_hard_shear: the wall stresses averaged
/// over every step (an instantaneous wall force of stiff disks is a few spikes), the profiles,
/// the central band and the coordination sampled every spec.sample_every, and the mean contact
/// duration by Little's law (mean number of contacts over the rate at which new ones appear,
/// from the contacts of the two steps ending each sample).
nlohmann::json soft_shear(SoftSimulation& sim, const ShearedCrosscheckSpec& spec,
                          std::size_t bins) {
  const Cell& cell = sim.cell();
  const double rate = std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / cell.flow_height();
  const double per_strain = 1.0 / (rate * sim.dt());
  const auto skip = static_cast<std::uint64_t>(std::llround(spec.discard * per_strain));
  const auto every = std::max<std::uint64_t>(2, std::llround(spec.sample_every * per_strain));
  const auto samples = static_cast<std::size_t>(std::llround(spec.strain / spec.sample_every));
  const std::size_t nb = std::min(spec.blocks, samples);
  const double s = shear_sign(sim.walls());
  const std::vector<double> edges = flow_bins(cell, bins);
  const std::uint64_t start = sim.steps();
  sim.run(skip);
  std::vector<double> wall_p, wall_tau, cp, ctau, cphi, phi_g, temp, z;
  std::vector<std::vector<double>> phi(bins), u(bins), T(bins), tau(bins), P(bins);
  double contacts = 0.0, fresh = 0.0, overlap = 0.0, overlap_max = 0.0;
  for (std::size_t k = 0; k < samples; ++k) {
    double sum_p = 0.0, sum_tau = 0.0;
    for (std::uint64_t n = 0; n < every; ++n) {
      const bool record = n + 2 >= every;
      sim.record_contacts(record);
      sim.step();
      const WallStress w = wall_stress(sim);
      sum_p += w.pressure;
      sum_tau += w.shear;
      if (n + 2 == every) {
        const std::vector<std::uint64_t> before = contact_pairs(sim);
        sim.record_contacts(true);
        sim.step();
        const WallStress w2 = wall_stress(sim);
        sum_p += w2.pressure;
        sum_tau += w2.shear;
        const std::vector<std::uint64_t> after = contact_pairs(sim);
        contacts += static_cast<double>(after.size());
        for (std::uint64_t key : after)
          fresh += !std::binary_search(before.begin(), before.end(), key);
        break;
      }
    }
    sim.record_contacts(false);
    wall_p.push_back(sum_p / static_cast<double>(every));
    wall_tau.push_back(sum_tau / static_cast<double>(every));
    for (const ContactRecord& c : sim.contacts()) {
      overlap += c.overlap;
      overlap_max = std::max(overlap_max, c.overlap);
    }
    const StripFields f = measure_strips(sim, edges);
    const StripFields c = measure_strips(sim, central_band(cell));
    cp.push_back(c.sigma_yy(0));
    ctau.push_back(-s * c.sigma_xy(0));
    cphi.push_back(c.phi[0]);
    double phi_sum = 0.0, t_sum = 0.0;
    for (std::size_t j = 0; j < bins; ++j) {
      phi[j].push_back(f.phi[j]);
      u[j].push_back(f.u[j]);
      T[j].push_back(f.temperature[j]);
      tau[j].push_back(-s * f.sigma_xy(j));
      P[j].push_back(f.sigma_yy(j));
      phi_sum += f.phi[j];
      t_sum += f.temperature[j];
    }
    phi_g.push_back(phi_sum / static_cast<double>(bins));
    temp.push_back(t_sum / static_cast<double>(bins));
    z.push_back(mean_coordination(sim));
  }
  auto ratio = [](double a, double b) { return a / b; };
  nlohmann::json out;
  out["walls"] = {{"P", to_json(block_average(wall_p, nb))},
                  {"tau", to_json(block_average(wall_tau, nb))},
                  {"mu", to_json(block_ratio(wall_tau, wall_p, nb, ratio))}};
  out["central"] = {{"P", to_json(block_average(cp, nb))},
                    {"tau", to_json(block_average(ctau, nb))},
                    {"mu", to_json(block_ratio(ctau, cp, nb, ratio))},
                    {"phi", to_json(block_average(cphi, nb))}};
  out["global"] = {{"phi_G", to_json(block_average(phi_g, nb))},
                   {"T", to_json(block_average(temp, nb))},
                   {"Z", to_json(block_average(z, nb))}};
  out["profiles"] = eddm::profile_json(
      cell, edges, {{"phi", &phi}, {"u", &u}, {"T", &T}, {"tau", &tau}, {"P", &P}}, nb);
  out["steps"] = sim.steps() - start;
  out["contact_duration"] = fresh > 0.0 ? contacts * sim.dt() / fresh : 0.0;
  out["overlap"] = {{"mean", contacts > 0.0 ? overlap / contacts : 0.0}, {"max", overlap_max}};
  return out;
}

}  // namespace granflow::crosscheck
