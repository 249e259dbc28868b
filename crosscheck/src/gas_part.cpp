// Part 1 of the stiff-limit cross-check: the elastic frictionless gas, Z(S) against eddm.
#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>

#include <algorithm>
#include <cmath>

#include "granflow/crosscheck/crosscheck.hpp"
#include "granflow/eddm/eos.hpp"
#include "granflow/eddm/gas.hpp"
#include "granflow/eddm/measure.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/engine/measure.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/statistics.hpp"
#include "internal.hpp"

namespace granflow::crosscheck {
namespace {

/// The common start: a hard-disk gas at T = 1, equilibrated by eddm, synchronized.
Configuration common_start(const CrosscheckSpec& spec, double phi) {
  eddm::HardGasSpec g;
  g.count = spec.count;
  g.packing_fraction = phi;
  g.diameters = spec.diameters;
  g.seed = spec.seed;
  HardSimulation sim(eddm::make_hard_gas(g), CollisionModel{});
  sim.run_collisions(
      static_cast<std::uint64_t>(spec.equilibrate * static_cast<double>(spec.count)));
  sim.synchronize();
  return sim.configuration();
}

/// Z of the hard disks from the start, over spec.samples intervals of equal collision count.
MeanSem hard_z(const CrosscheckSpec& spec, const Configuration& start) {
  HardSimulation sim(start, CollisionModel{});
  const auto per = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(spec.hard_collisions * static_cast<double>(spec.count) /
                                    static_cast<double>(spec.samples)));
  std::vector<double> z;
  for (std::size_t s = 0; s < spec.samples; ++s) {
    const eddm::CollisionTotals a = sim.totals();
    sim.run_collisions(per);
    z.push_back(interval_averages(sim, a, sim.totals())
                    .compressibility(sim.cell().flow_area(), sim.flowing_count()));
  }
  return block_average(z, spec.blocks);
}

/// Translational temperature of the soft engine's disks about their mean velocity.
double soft_temperature(const SoftSimulation& sim) {
  const Particles& p = sim.particles();
  double m = 0.0, px = 0.0, py = 0.0, e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    m += p.mass[i];
    px += p.mass[i] * p.vx[i];
    py += p.mass[i] * p.vy[i];
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
  }
  return (e - 0.5 * (px * px + py * py) / m) / static_cast<double>(p.size());
}

/// One rung of the ladder: the soft engine, elastic and frictionless, at S = k_n d^2 / kT.
nlohmann::json soft_rung(const CrosscheckSpec& spec, const Configuration& start, double S) {
  Material m;
  m.stiffness = S;  // kT = 1, d = 1
  m.restitution = 1.0;
  m.friction = 0.0;
  SimulationOptions options;
  options.max_overlap = 0.5;  // soft rungs overlap by ~sqrt(kT / k_n), more in fast collisions
  SoftSimulation sim(start, ContactModel::make(m), options);
  // One sample per collision time: the contacts of successive samples are then mostly new,
  // and the noisy instantaneous virial of stiff disks is averaged over every contact.
  const auto steps = static_cast<std::uint64_t>(std::ceil(spec.duration / sim.dt()));
  const auto every =
      std::max<std::uint64_t>(1, std::llround(sim.model().collision_time / sim.dt()));
  const std::uint64_t samples = std::max<std::uint64_t>(spec.blocks, steps / every);
  std::vector<double> pressure, temperature;
  double overlap_sum = 0.0, overlap_max = 0.0;
  std::size_t contacts = 0;
  const double area = sim.cell().flow_area();
  for (std::uint64_t s = 0; s < samples; ++s) {
    sim.run(every - 1);
    sim.record_contacts(true);
    sim.step();
    sim.record_contacts(false);
    pressure.push_back(global_stress(sim).pressure());
    temperature.push_back(soft_temperature(sim));
    for (const ContactRecord& c : sim.contacts()) {
      overlap_sum += c.overlap;
      overlap_max = std::max(overlap_max, c.overlap);
    }
    contacts += sim.contacts().size();
  }
  const double n = static_cast<double>(sim.flowing_count());
  const MeanSem z = block_ratio(pressure, temperature, spec.blocks,
                                [&](double p, double t) { return p * area / (n * t); });
  double t_mean = 0.0;
  for (double t : temperature) t_mean += t / static_cast<double>(temperature.size());
  return {{"S", S},
          {"kn", m.stiffness},
          {"dt", sim.dt()},
          {"steps", sim.steps()},
          {"Z", to_json(z)},
          {"T", t_mean},
          {"mean_overlap", contacts ? overlap_sum / static_cast<double>(contacts) : 0.0},
          {"max_overlap", overlap_max}};
}

/// Weighted least squares of y on the columns of x (rows: rungs); coefficients and their sems,
/// and chi^2 per degree of freedom.
nlohmann::json weighted_fit(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                            const std::vector<double>& w) {
  const std::size_t n = y.size(), p = x.front().size();
  gsl_matrix* X = gsl_matrix_alloc(n, p);
  gsl_matrix* cov = gsl_matrix_alloc(p, p);
  gsl_vector *Y = gsl_vector_alloc(n), *W = gsl_vector_alloc(n), *c = gsl_vector_alloc(p);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < p; ++j) gsl_matrix_set(X, i, j, x[i][j]);
    gsl_vector_set(Y, i, y[i]);
    gsl_vector_set(W, i, w[i]);
  }
  double chi2 = 0.0;
  gsl_multifit_linear_workspace* work = gsl_multifit_linear_alloc(n, p);
  gsl_multifit_wlinear(X, W, Y, c, cov, &chi2, work);
  nlohmann::json out;
  out["coefficients"] = nlohmann::json::array();
  out["sems"] = nlohmann::json::array();
  for (std::size_t j = 0; j < p; ++j) {
    out["coefficients"].push_back(gsl_vector_get(c, j));
    out["sems"].push_back(std::sqrt(gsl_matrix_get(cov, j, j)));
  }
  out["chi2_per_dof"] = n > p ? chi2 / static_cast<double>(n - p) : 0.0;
  gsl_multifit_linear_free(work);
  gsl_vector_free(c);
  gsl_vector_free(W);
  gsl_vector_free(Y);
  gsl_matrix_free(cov);
  gsl_matrix_free(X);
  return out;
}

/// Z(S) = Z_inf + a S^(-1/2) + b S^(-1) (a: the leading correction), weighted by the sems;
/// and the exponent of |Z - Z_hard| in S over the rungs resolved from Z_hard.
void fit_ladder(nlohmann::json& part) {
  const double z_hard = part["Z_hard"]["mean"].get<double>();
  const double sem_hard = part["Z_hard"]["sem"].get<double>();
  std::vector<std::vector<double>> x;
  std::vector<double> y, w, lx, ly;
  for (const auto& r : part["ladder"]) {
    const double S = r["S"].get<double>(), sem = std::max(r["Z"]["sem"].get<double>(), 1e-12);
    x.push_back({1.0, 1.0 / std::sqrt(S), 1.0 / S});
    y.push_back(r["Z"]["mean"].get<double>());
    w.push_back(1.0 / (sem * sem));
    const double dz = std::abs(y.back() - z_hard);
    if (dz > 3.0 * std::hypot(sem, sem_hard)) {
      lx.push_back(std::log(S));
      ly.push_back(std::log(dz));
    }
  }
  if (y.size() < 4) return;
  const nlohmann::json f = weighted_fit(x, y, w);
  const double z_inf = f["coefficients"][0].get<double>(), z_sem = f["sems"][0].get<double>();
  part["fit"] = {{"model", "Z = Z_inf + a S^(-1/2) + b S^(-1)"},
                 {"Z_inf", z_inf},
                 {"Z_inf_sem", z_sem},
                 {"a", f["coefficients"][1]},
                 {"a_sem", f["sems"][1]},
                 {"b", f["coefficients"][2]},
                 {"b_sem", f["sems"][2]},
                 {"chi2_per_dof", f["chi2_per_dof"]},
                 {"deviation_sigma", (z_inf - z_hard) / std::hypot(z_sem, sem_hard)}};
  if (lx.size() >= 2) {
    double c0 = 0.0, c1 = 0.0, v00 = 0.0, v01 = 0.0, v11 = 0.0, ss = 0.0;
    gsl_fit_linear(lx.data(), 1, ly.data(), 1, lx.size(), &c0, &c1, &v00, &v01, &v11, &ss);
    part["exponent"] = {{"value", c1}, {"sem", std::sqrt(v11)}, {"points", lx.size()}};
  }
}

}  // namespace

nlohmann::json run_crosscheck(const CrosscheckSpec& spec) {
  validate(spec);
  nlohmann::json out;
  out["N"] = spec.count;
  out["diameters"] = spec.diameters.to_string();
  out["parts"] = nlohmann::json::array();
  const double total =
      static_cast<double>(spec.packing_fractions.size() * (1 + spec.stiffness.size()));
  double done = 0.0;
  for (double phi : spec.packing_fractions) {
    const Configuration start = common_start(spec, phi);
    nlohmann::json part;
    part["phi"] = phi;
    part["N"] = spec.count;
    part["Z_hard"] = to_json(hard_z(spec, start));
    part["Z_eos"] = eddm::mixture_z(phi, spec.diameters.mean(), spec.diameters.mean_square());
    if (spec.progress) spec.progress(++done / total);
    part["ladder"] = nlohmann::json::array();
    for (double S : spec.stiffness) {
      part["ladder"].push_back(soft_rung(spec, start, S));
      if (spec.progress) spec.progress(++done / total);
    }
    fit_ladder(part);
    out["parts"].push_back(part);
  }
  return out;
}

}  // namespace granflow::crosscheck
