// The soft engine's steady shear, sampled like eddm's run_hard_shear.
#include <algorithm>
#include <cmath>
#include <vector>

#include "granflow/engine/measure.hpp"
#include "granflow/geometry/fields.hpp"
#include "granflow/geometry/steady_sampler.hpp"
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
/// from the contacts of the two steps ending each sample). The shared sampler's clock counts
/// time steps: spec.discard, then samples `every` steps apart.
SoftShearResult soft_shear(SoftSimulation& sim, const ShearedCrosscheckSpec& spec,
                           std::size_t bins) {
  const Cell& cell = sim.cell();
  const double rate = std::abs(sim.walls().top_vx - sim.walls().bottom_vx) / cell.flow_height();
  const double per_strain = 1.0 / (rate * sim.dt());
  const auto skip = static_cast<std::uint64_t>(std::llround(spec.discard * per_strain));
  const auto every = std::max<std::uint64_t>(2, std::llround(spec.sample_every * per_strain));
  const auto samples = static_cast<std::size_t>(std::llround(spec.strain / spec.sample_every));
  const double s = shear_sign(sim.walls());
  const std::vector<double> edges = flow_bins(cell, bins);
  const std::uint64_t start = sim.steps();
  enum Profile : std::size_t { kPhi, kU, kT, kTau, kP };
  SteadyLayout layout;
  layout.bins = bins;
  layout.profiles = {"phi", "u", "T", "tau", "P"};
  layout.coordination = true;
  double contacts = 0.0, fresh = 0.0, overlap = 0.0, overlap_max = 0.0;
  std::uint64_t done = 0;
  WallStress walls;  // averaged over the steps of the sample's interval
  auto advance = [&](std::uint64_t at) {
    sim.run(at - every - done);  // the discard (before the first sample only)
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
    walls = {sum_p / static_cast<double>(every), sum_tau / static_cast<double>(every)};
    done = at;
  };
  auto measure = [&](SteadySample& out) {
    out.walls = walls;
    for (const ContactRecord& c : sim.contacts()) {
      overlap += c.overlap;
      overlap_max = std::max(overlap_max, c.overlap);
    }
    const StripFields f = measure_strips(sim, edges);
    const StripFields c = measure_strips(sim, central_band(cell));
    out.central_p = c.sigma_yy(0);
    out.central_tau = -s * c.sigma_xy(0);
    out.central_phi = c.phi[0];
    for (std::size_t j = 0; j < bins; ++j) {
      out.profiles[kPhi][j] = f.phi[j];
      out.profiles[kU][j] = f.u[j];
      out.profiles[kT][j] = f.temperature[j];
      out.profiles[kTau][j] = -s * f.sigma_xy(j);
      out.profiles[kP][j] = f.sigma_yy(j);
    }
    out.phi_g = strip_mean(f.phi);
    out.temperature = strip_mean(f.temperature);
    out.coordination = mean_coordination(sim);
  };
  const SteadySeries series =
      sample_steady(SampleSchedule::after(skip, every, samples), layout, advance, measure);
  SoftShearResult r;
  r.steady = steady_statistics(series, layout, spec.blocks, strip_centres(edges, cell.centre_y()));
  r.steps = sim.steps() - start;
  r.contact_duration = fresh > 0.0 ? contacts * sim.dt() / fresh : 0.0;
  r.overlap_mean = contacts > 0.0 ? overlap / contacts : 0.0;
  r.overlap_max = overlap_max;
  return r;
}

}  // namespace granflow::crosscheck
