#include "granflow/analysis/central_relaxation.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "granflow/geometry/statistics.hpp"

namespace granflow::analysis {

namespace {

enum Channel : std::size_t { kPhi, kPressure, kStress, kRate, kMuHalf, kInertialHalf, kChannels };

/// The per-half ratios as the aggregate task forms them (0 where P <= 0).
double ratio_mu(double tau, double p) { return p > 0.0 ? tau / p : 0.0; }
double ratio_inertial(double gamma, double p, double density) {
  return p > 0.0 ? gamma / std::sqrt(p / density) : 0.0;
}

}  // namespace

std::vector<CycleMatrix> central_channels(const CentralCycles& c, double density) {
  CycleMatrix mu{c.pressure.cycles, c.pressure.times, {}}, inertial = mu;
  const std::size_t n = c.pressure.values.size();
  mu.values.resize(n);
  inertial.values.resize(n);
  for (std::size_t k = 0;
       k < n && k < c.shear_stress.values.size() && k < c.shear_rate.values.size(); ++k) {
    mu.values[k] = ratio_mu(c.shear_stress.values[k], c.pressure.values[k]);
    inertial.values[k] = ratio_inertial(c.shear_rate.values[k], c.pressure.values[k], density);
  }
  return {c.phi_c, c.pressure, c.shear_stress, c.shear_rate, mu, inertial};
}

CentralSeries central_series(const std::vector<std::vector<MeanSem>>& m, const MuOfI& law,
                             double density) {
  CentralSeries s;
  if (m.size() < kChannels) return s;
  const std::size_t times = m[kPhi].size();
  for (std::size_t j = 0; j < times; ++j) {
    const double p = m[kPressure][j].mean;
    const double mu = p > 0.0 ? m[kStress][j].mean / p : 0.0;
    const double inertial = p > 0.0 ? m[kRate][j].mean / std::sqrt(p / density) : 0.0;
    s.phi.push_back(m[kPhi][j].mean);
    s.phi_sem.push_back(m[kPhi][j].sem);
    s.mu.push_back(mu);
    s.mu_sem.push_back(m[kMuHalf][j].sem);
    s.inertial.push_back(inertial);
    s.inertial_sem.push_back(m[kInertialHalf][j].sem);
    const Estimate d = delta_mu(law, {inertial, m[kInertialHalf][j].sem}, {mu, m[kMuHalf][j].sem});
    s.delta_mu.push_back(d.value);
    s.delta_mu_sem.push_back(d.error);
  }
  return s;
}

namespace {

/// Weights of a weighted fit must be positive and finite; a sample with a zero error (one
/// half period, or identical values) falls back to an unweighted fit of the whole series.
std::vector<double> usable_errors(const std::vector<double>& e) {
  for (double v : e)
    if (!(v > 0.0) || !std::isfinite(v)) return {};
  return e;
}

}  // namespace

CentralRelaxation estimate_relaxation(const std::vector<double>& t,
                                      const std::vector<std::vector<MeanSem>>& means,
                                      const MuOfI& law, double density,
                                      const RelaxationOptions& options) {
  CentralRelaxation out;
  out.series = central_series(means, law, density);
  const CentralSeries& s = out.series;
  if (s.phi.size() != t.size()) {
    out.fits.peak.quality.status = FitStatus::kInvalidInput;
    out.fits.peak.quality.reason = "the series and the sample times differ in size";
    out.fits.tau1.quality = out.fits.tau2.quality = out.fits.peak.quality;
    return out;
  }
  RelaxationOptions o = options;
  o.first_phase_start = shear_turned_index(s.inertial, s.mu, find_maximum(t, s.phi).index);
  out.first_phase_start = o.first_phase_start;
  // Delta mu is NaN where mu(I_c) = 0; such samples before the turn are skipped by the fit's
  // start, later ones make the fit fail with kInvalidInput (as they should).
  out.fits = fit_relaxation(t, s.delta_mu, s.phi, usable_errors(s.delta_mu_sem),
                            usable_errors(s.phi_sem), o);
  return out;
}

CentralRelaxation estimate_relaxation(const std::vector<double>& t, const CentralCycles& cycles,
                                      const MuOfI& law, double density,
                                      const RelaxationOptions& options) {
  std::vector<std::vector<MeanSem>> means;
  for (const CycleMatrix& m : central_channels(cycles, density)) means.push_back(cycle_means(m));
  return estimate_relaxation(t, means, law, density, options);
}

RelaxationBootstrap bootstrap_relaxation(const std::vector<double>& t, const CentralCycles& cycles,
                                         const MuOfI& law, double density,
                                         const RelaxationOptions& fit_options,
                                         const BootstrapOptions& options) {
  // The replicates' fits are the same fits without the shape test: it judges the full-data
  // fit (a label, not part of the value), and applied to the replicates it would keep only
  // the smoother resamples and shrink the error it is meant to measure.
  RelaxationOptions replicate = fit_options;
  replicate.first_phase = fit_options.first_phase.without_shape_test();
  replicate.tail = fit_options.tail.without_shape_test();
  const CycleEstimator estimator = [&](const std::vector<std::vector<MeanSem>>& m) {
    const RelaxationFits f = estimate_relaxation(t, m, law, density, replicate).fits;
    return std::vector<double>{f.tau1.tau.value, f.tau2.tau.value, f.peak.time};
  };
  std::vector<BootstrapEstimate> e(3);
  if (cycles.phi_c.times == t.size()) {
    e = bootstrap_cycles(central_channels(cycles, density), 3, estimator, options);
  } else {
    for (auto& x : e) {
      x.quality.status = FitStatus::kInvalidInput;
      x.quality.reason = "matrix columns differ from the times";
    }
  }
  // The value is the reported fit's: where that fit failed its gate, so does the bootstrap.
  const RelaxationFits main = estimate_relaxation(t, cycles, law, density, fit_options).fits;
  const FitQuality* gates[3] = {&main.tau1.quality, &main.tau2.quality, &main.peak.quality};
  for (std::size_t q = 0; q < 3; ++q)
    if (!gates[q]->usable() && e[q].quality.usable()) {
      e[q].value = kNaN;
      e[q].quality.status = gates[q]->status;
      e[q].quality.reason = "the fit of all half periods failed: " + gates[q]->reason;
    }
  return {e[0], e[1], e[2]};
}

SampleRange samples_between(const std::vector<double>& t, double from, double to) {
  const auto begin = std::lower_bound(t.begin(), t.end(), from);
  const auto end = std::lower_bound(begin, t.end(), to);
  return {static_cast<std::size_t>(begin - t.begin()), static_cast<std::size_t>(end - t.begin())};
}

LawDepartures law_departures(const std::vector<double>& t, const CentralCycles& cycles,
                             const LocalLaws& laws, double density, SampleRange first,
                             SampleRange second, SampleRange plateau,
                             const BootstrapOptions& options) {
  constexpr std::size_t kQuantities = 7;
  std::vector<BootstrapEstimate> e(kQuantities);
  auto result = [&e] { return LawDepartures{e[0], e[1], e[2], e[3], e[4], e[5], e[6]}; };
  for (const SampleRange& r : {first, second, plateau})
    if (r.end > t.size() || cycles.phi_c.times != t.size()) {
      for (BootstrapEstimate& x : e) {
        x.quality.status = FitStatus::kInvalidInput;
        x.quality.reason = "a window beyond the series, or columns differ from the times";
      }
      return result();
    }
  const CycleEstimator estimator = [&](const std::vector<std::vector<MeanSem>>& m) {
    const CentralSeries s = central_series(m, laws.mu, density);
    auto mean = [&](SampleRange r, auto&& f) {
      if (r.size() == 0) return kNaN;
      double sum = 0.0;
      for (std::size_t j = r.begin; j < r.end; ++j) sum += f(j);
      return sum / static_cast<double>(r.size());
    };
    auto off_mu = [&](std::size_t j) { return s.mu[j] - mu_of_i(laws.mu, s.inertial[j]); };
    auto off_phi = [&](std::size_t j) {
      return s.phi[j] - (laws.phi_star - laws.m * s.inertial[j]);
    };
    auto mu = [&](std::size_t j) { return s.mu[j]; };
    auto phi = [&](std::size_t j) { return s.phi[j]; };
    const double mu_steady = mean(plateau, off_mu);
    const double d_mu1 = mean(first, off_mu) - mu_steady;
    const double d_mu2 = mean(second, off_mu) - mu_steady;
    const double d_phi = mean(second, off_phi) - mean(plateau, off_phi);
    const double r_phi = mean(second, phi) - mean(plateau, phi);
    const double r_mu = mean(second, mu) - mean(plateau, mu);
    return std::vector<double>{d_mu1, d_mu2, d_phi, r_phi, r_mu, d_mu2 / d_mu1, d_phi / r_phi};
  };
  e = bootstrap_cycles(central_channels(cycles, density), kQuantities, estimator, options);
  // An empty window: its estimates say which window, not that the estimator failed.
  const bool no_first = first.size() == 0, no_second = second.size() == 0,
             no_plateau = plateau.size() == 0;
  for (std::size_t q = 0; q < kQuantities; ++q) {
    const bool uses_first = q == 0 || q == 5;
    const char* empty = no_plateau               ? "the plateau has no samples"
                        : no_second && q != 0    ? "the second-phase window has no samples"
                        : no_first && uses_first ? "the first phase has no samples"
                                                 : nullptr;
    if (empty) {
      e[q].quality.status = FitStatus::kInvalidInput;
      e[q].quality.reason = empty;
    }
  }
  return result();
}

FitQuality consistent_with_zero(const std::vector<Estimate>& estimates, std::size_t fitted) {
  FitQuality q;
  double chi2 = 0.0;
  for (const Estimate& e : estimates)
    if (std::isfinite(e.value) && std::isfinite(e.error) && e.error > 0.0) {
      chi2 += (e.value / e.error) * (e.value / e.error);
      ++q.points;
    }
  if (q.points <= fitted) {
    q.status = FitStatus::kTooFewPoints;
    q.reason = q.points == 0
                   ? "no estimate with an error"
                   : std::to_string(q.points) + (q.points == 1 ? " estimate" : " estimates") +
                         " with an error for " + std::to_string(fitted) + " fitted parameters";
    return q;
  }
  q.status = FitStatus::kOk;
  q.dof = q.points - fitted;
  q.chi_squared = chi2;
  q.p_value = gsl_cdf_chisq_Q(chi2, static_cast<double>(q.dof));
  return q;
}

RelaxedPlateau relaxed_plateau(const std::vector<double>& t, const CentralCycles& c, double from,
                               double density, double wall_shear_rate) {
  RelaxedPlateau out;
  out.from = from;
  out.halves = c.phi_c.cycles;
  std::vector<std::size_t> window;
  for (std::size_t j = 0; j < t.size() && j < c.phi_c.times; ++j)
    if (t[j] >= from) window.push_back(j);
  out.samples = window.size();
  if (!out.usable()) return out;
  const bool walls = c.wall_pressure.values.size() == c.phi_c.values.size();
  // Per half period: the mean over the window.
  std::vector<double> phi, p, tau, gamma, wall;
  for (std::size_t h = 0; h < out.halves; ++h) {
    double sums[5] = {0, 0, 0, 0, 0};
    for (std::size_t j : window) {
      sums[0] += c.phi_c.at(h, j);
      sums[1] += c.pressure.at(h, j);
      sums[2] += c.shear_stress.at(h, j);
      sums[3] += c.shear_rate.at(h, j);
      if (walls) sums[4] += c.wall_pressure.at(h, j);
    }
    const double n = static_cast<double>(window.size());
    phi.push_back(sums[0] / n);
    p.push_back(sums[1] / n);
    tau.push_back(sums[2] / n);
    gamma.push_back(sums[3] / n);
    wall.push_back(sums[4] / n);
  }
  out.blocks = std::min<std::size_t>(16, out.halves);
  const std::size_t nb = out.blocks;
  out.phi_c = block_average(phi, nb);
  out.pressure_c = block_average(p, nb);
  out.mu_c = block_ratio(tau, p, nb, ratio_mu);
  out.inertial_c = block_ratio(
      gamma, p, nb, [density](double g, double pc) { return ratio_inertial(g, pc, density); });
  if (walls) {
    out.wall_pressure = block_average(wall, nb);
    out.inertial_g = block_ratio(wall, wall, nb, [density, wall_shear_rate](double pw, double) {
      return ratio_inertial(wall_shear_rate, pw, density);
    });
  } else {
    out.wall_pressure = out.inertial_g = {kNaN, 0.0};
  }
  return out;
}

}  // namespace granflow::analysis
