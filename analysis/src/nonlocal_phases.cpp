#include "granflow/analysis/nonlocal_phases.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "fit_support.hpp"
#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/local_fits.hpp"
#include "granflow/geometry/rng.hpp"

namespace granflow::analysis {

namespace {

/// The quantities of the bootstrap, in this order.
enum Quantity : std::size_t {
  kKappaFirst,
  kKappaSecond,
  kKappaPlateau,
  kKappaChange,
  kKappaRatio,
  kDeltaMuSecond,
  kDeltaMuChange,
  kChiChange,
  kDeparture,
  kFirstDeparture,
  kQuantities
};

/// kappa at sample \a j from the cycle means of the profile channels, which start at
/// \a offset: u of every bin, then P of every bin.
double kappa_at(const std::vector<std::vector<MeanSem>>& m, std::size_t offset,
                const std::vector<double>& y, std::size_t j, double density, double band) {
  const std::size_t bins = y.size();
  std::vector<double> u(bins), e(bins), p(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    u[b] = m[offset + b][j].mean;
    e[b] = m[offset + b][j].sem;
    p[b] = m[offset + bins + b][j].mean;
  }
  return kappa_of_profile(y, u, e, p, density, band);
}

/// d chi / d a and d chi / d b of chi = a kappa / (1 + b |kappa|).
std::pair<double, double> chi_gradient(const NonlocalCollapse& chi, double kappa) {
  const double den = 1.0 + chi.b.value * std::abs(kappa);
  return {kappa / den, -chi.a.value * kappa * std::abs(kappa) / (den * den)};
}

}  // namespace

double kappa_of_profile(const std::vector<double>& y, const std::vector<double>& u,
                        const std::vector<double>& u_error, const std::vector<double>& pressure,
                        double density, double band_height) {
  // Weighted by the errors of u when every bin has one; equal weights otherwise (a bin
  // without scatter, e.g. of identical half periods, would otherwise outweigh the rest).
  const bool weighted = std::all_of(u_error.begin(), u_error.end(),
                                    [](double e) { return std::isfinite(e) && e > 0.0; });
  const ShearRateProfile g = shear_rate_profile(y, u, weighted ? u_error : std::vector<double>{});
  std::vector<double> gamma;
  gamma.reserve(g.shear_rate.size());
  for (const Estimate& e : g.shear_rate) gamma.push_back(e.value);
  if (gamma.size() != pressure.size()) return kNaN;
  const KappaFit k =
      fit_kappa(y, inertial_number_profile(gamma, pressure, density), {}, band_height);
  return k.quality.usable() ? k.kappa.value : kNaN;
}

std::vector<double> kappa_series(const ProfileCycles& profiles, double density,
                                 double band_height) {
  std::vector<std::vector<MeanSem>> m;
  for (const auto* channels : {&profiles.u, &profiles.pressure})
    for (const CycleMatrix& c : *channels) m.push_back(cycle_means(c));
  std::vector<double> kappa;
  for (std::size_t j = 0; j < profiles.times(); ++j)
    kappa.push_back(kappa_at(m, 0, profiles.y, j, density, band_height));
  return kappa;
}

std::vector<BootstrapEstimate> kappa_bootstrap(const ProfileCycles& profiles, double density,
                                               double band_height,
                                               const BootstrapOptions& options) {
  std::vector<CycleMatrix> channels;
  for (const auto* c : {&profiles.u, &profiles.pressure})
    channels.insert(channels.end(), c->begin(), c->end());
  const std::size_t times = profiles.times();
  return bootstrap_cycles(
      channels, times,
      [&](const std::vector<std::vector<MeanSem>>& m) {
        std::vector<double> kappa(times);
        for (std::size_t j = 0; j < times; ++j)
          kappa[j] = kappa_at(m, 0, profiles.y, j, density, band_height);
        return kappa;
      },
      options);
}

SecondPhaseNonlocality second_phase_nonlocality(
    const std::vector<double>& t, const CentralCycles& cycles, const ProfileCycles& profiles,
    const MuOfI& law, const NonlocalCollapse& chi, double density, double band_height,
    SampleRange first, SampleRange second, SampleRange plateau, const BootstrapOptions& options) {
  std::vector<BootstrapEstimate> e(kQuantities);
  SecondPhaseNonlocality out;
  auto result = [&] {
    out.kappa_first = e[kKappaFirst];
    out.kappa_second = e[kKappaSecond];
    out.kappa_plateau = e[kKappaPlateau];
    out.kappa_change = e[kKappaChange];
    out.kappa_ratio = e[kKappaRatio];
    out.delta_mu_second = e[kDeltaMuSecond];
    out.delta_mu_change = e[kDeltaMuChange];
    out.chi_change = e[kChiChange];
    out.departure = e[kDeparture];
    out.first_departure = e[kFirstDeparture];
    return out;
  };
  auto invalid = [&](const char* why) {
    for (BootstrapEstimate& x : e) {
      x.quality.status = FitStatus::kInvalidInput;
      x.quality.reason = why;
    }
    return result();
  };
  if (!chi.quality.usable()) return invalid("no chi(kappa) fit of the first phase");
  bool shapes = cycles.phi_c.times == t.size() && profiles.times() == t.size() &&
                profiles.cycles() == cycles.phi_c.cycles && profiles.u.size() == profiles.bins() &&
                profiles.pressure.size() == profiles.bins();
  for (const SampleRange& r : {first, second, plateau}) shapes = shapes && r.end <= t.size();
  if (!shapes)
    return invalid(
        "the profiles' half periods or times differ from the central series', or a window lies "
        "beyond them");
  if (first.size() == 0) return invalid("the first phase has no samples");
  if (second.size() == 0) return invalid("the second-phase window has no samples");
  if (plateau.size() == 0) return invalid("the plateau has no samples");

  std::vector<CycleMatrix> channels = central_channels(cycles, density);
  const std::size_t offset = channels.size();
  for (const auto* c : {&profiles.u, &profiles.pressure})
    channels.insert(channels.end(), c->begin(), c->end());
  // Each window's samples: those whose kappa the full data and every resample define (I(0)
  // resolved). A first pass of the same bootstrap (same seed: the same rows) over kappa alone
  // finds them, so the second never fails on an undefined kappa.
  const std::vector<double> full = kappa_series(profiles, density, band_height);
  std::vector<std::size_t> candidates;
  for (const SampleRange& r : {first, second, plateau})
    for (std::size_t i = r.begin; i < r.end; ++i)
      if (std::isfinite(full[i])) candidates.push_back(i);
  std::vector<bool> robust(t.size(), false);
  {
    const std::vector<CycleMatrix> kappa_channels(channels.begin() + static_cast<long>(offset),
                                                  channels.end());
    const std::vector<BootstrapEstimate> pass = bootstrap_cycles(
        kappa_channels, candidates.size(),
        [&](const std::vector<std::vector<MeanSem>>& m) {
          std::vector<double> k;
          for (std::size_t j : candidates)
            k.push_back(kappa_at(m, 0, profiles.y, j, density, band_height));
          return k;
        },
        options);
    for (std::size_t c = 0; c < candidates.size(); ++c) robust[candidates[c]] = pass[c].failed == 0;
  }
  auto defined = [&](SampleRange r) {
    std::vector<std::size_t> j;
    for (std::size_t i = r.begin; i < r.end; ++i)
      if (robust[i]) j.push_back(i);
    out.skipped_samples += r.size() - j.size();
    return j;
  };
  const std::vector<std::size_t> w1 = defined(first), w2 = defined(second), wp = defined(plateau);
  if (w1.empty() || w2.empty() || wp.empty())
    return invalid("kappa is undefined at every sample of a window (I(0) not resolved)");
  const CycleEstimator estimator = [&](const std::vector<std::vector<MeanSem>>& m) {
    const CentralSeries s = central_series(m, law, density);
    std::vector<double> kappa(t.size(), kNaN);
    for (const auto* w : {&w1, &w2, &wp})
      for (std::size_t j : *w) {
        kappa[j] = kappa_at(m, offset, profiles.y, j, density, band_height);
        if (!std::isfinite(kappa[j])) return std::vector<double>(kQuantities, kNaN);
      }
    auto mean = [](const std::vector<std::size_t>& w, auto&& f) {
      double sum = 0.0;
      for (std::size_t j : w) sum += f(j);
      return sum / static_cast<double>(w.size());
    };
    auto k = [&](std::size_t j) { return kappa[j]; };
    auto dmu = [&](std::size_t j) { return s.delta_mu[j]; };
    // The non-local law holds sample by sample: its prediction is <chi(kappa)>, not
    // chi(<kappa>) (chi is concave).
    auto chi_of = [&](std::size_t j) { return chi.at(kappa[j]); };
    // The first phase's kappa diverges where I(0) passes through 0 at the turn: its median.
    std::vector<double> k1(w1.size());
    for (std::size_t i = 0; i < w1.size(); ++i) k1[i] = kappa[w1[i]];
    std::sort(k1.begin(), k1.end());
    const std::size_t n = k1.size();
    const double first_median = n % 2 ? k1[n / 2] : 0.5 * (k1[n / 2 - 1] + k1[n / 2]);
    const double k2 = mean(w2, k), kp = mean(wp, k);
    const double d2 = mean(w2, dmu), dp = mean(wp, dmu);
    const double chi_change = mean(w2, chi_of) - mean(wp, chi_of);
    const double off_first = mean(w1, [&](std::size_t j) { return s.delta_mu[j] - chi_of(j); });
    return std::vector<double>{first_median,         k2,       kp,      k2 - kp,
                               k2 / first_median,    d2,       d2 - dp, chi_change,
                               d2 - dp - chi_change, off_first};
  };
  e = bootstrap_cycles(channels, kQuantities, estimator, options);
  // chi's parameter errors at the full data's kappa, first order with the a-b covariance:
  // the gradient of <chi>_window - <chi>_plateau.
  double ga = 0.0, gb = 0.0;
  for (const auto& [w, sign] : {std::pair{&w2, 1.0}, std::pair{&wp, -1.0}})
    for (std::size_t j : *w) {
      const auto [da, db] = chi_gradient(chi, full[j]);
      ga += sign * da / static_cast<double>(w->size());
      gb += sign * db / static_cast<double>(w->size());
    }
  const double var = ga * ga * chi.a.error * chi.a.error + gb * gb * chi.b.error * chi.b.error +
                     2.0 * ga * gb * chi.covariance_ab;
  out.chi_change_parameter_error = std::sqrt(std::max(var, 0.0));
  const double boot = e[kDeparture].standard_error;
  out.departure_error =
      std::sqrt(boot * boot + out.chi_change_parameter_error * out.chi_change_parameter_error);
  return result();
}

CollapseBootstrap bootstrap_collapse(const std::vector<CollapseSource>& points, const MuOfI& law,
                                     double band_height, const CollapseOptions& collapse_options,
                                     const BootstrapOptions& options) {
  CollapseBootstrap out;
  // Per state point its channels, resampled together: central_channels, then u and P of
  // every bin (kappa_at's layout), as second_phase_nonlocality does.
  struct Point {
    const CollapseSource* source;
    std::vector<CycleMatrix> channels;
    bool resampled;
  };
  std::vector<Point> pts;
  std::size_t resampled = 0;
  for (const CollapseSource& p : points) {
    // Not in the fit task's collapse (kappa_series defines no kappa at its times), or
    // profiles of another shape than their bins.
    if (p.profiles->times() != p.t->size() || p.profiles->u.size() != p.profiles->bins() ||
        p.profiles->pressure.size() != p.profiles->bins())
      continue;
    Point q{&p, central_channels(*p.cycles, p.density), false};
    for (const auto* channels : {&p.profiles->u, &p.profiles->pressure})
      q.channels.insert(q.channels.end(), channels->begin(), channels->end());
    const std::size_t cycles = p.cycles->phi_c.cycles;
    q.resampled =
        cycles >= 2 && p.cycles->phi_c.times == p.t->size() && p.profiles->cycles() == cycles;
    resampled += q.resampled;
    pts.push_back(std::move(q));
  }
  const std::size_t central = central_channels(CentralCycles{}, 1.0).size();
  // The estimator of the fit task on the given rows of each state point (empty: all once).
  // \a in_fit: the state points whose maximum the full data resolve, the fit's; a replicate
  // in which one of them loses its maximum fails (its fit would take other points).
  std::vector<bool> in_fit(pts.size(), true);
  auto estimate = [&](const std::vector<std::vector<std::size_t>>& rows) {
    CollapsePoints pooled;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (!in_fit[k]) continue;
      const Point& p = pts[k];
      const std::vector<std::size_t>& r =
          p.resampled && !rows.empty() ? rows[k] : std::vector<std::size_t>{};
      std::vector<std::vector<MeanSem>> m;
      for (const CycleMatrix& c : p.channels) m.push_back(cycle_means(c, r));
      const std::vector<std::vector<MeanSem>> central_means(
          m.begin(), m.begin() + static_cast<std::ptrdiff_t>(central));
      const CentralRelaxation rel = estimate_relaxation(*p.source->t, central_means, law,
                                                        p.source->density, p.source->options);
      if (!rel.fits.peak.quality.usable()) {
        if (rows.empty()) {  // the full data: not in the fit
          in_fit[k] = false;
          continue;
        }
        return NonlocalCollapse{};  // not usable: a failed replicate
      }
      // kappa where add_first_phase takes it: up to the maximum.
      const std::vector<double>& t = *p.source->t;
      std::vector<double> kappa(t.size(), kNaN);
      for (std::size_t j = rel.first_phase_start; j < t.size() && j <= rel.fits.peak.index; ++j)
        kappa[j] = kappa_at(m, central, p.source->profiles->y, j, p.source->density, band_height);
      add_first_phase(pooled, k, t, kappa, rel.series.delta_mu, rel.series.delta_mu_sem,
                      rel.fits.peak, rel.first_phase_start);
    }
    return fit_nonlocal_collapse(pooled, collapse_options);
  };
  const NonlocalCollapse full = estimate({});
  out.a = full.quality.usable() ? full.a.value : kNaN;
  out.b = full.quality.usable() ? full.b.value : kNaN;
  if (!full.quality.usable()) {
    detail::fail(out.quality, FitStatus::kTooFewPoints,
                 "the collapse of all half periods is not usable: " + full.quality.reason);
    return out;
  }
  resampled = 0;
  for (std::size_t k = 0; k < pts.size(); ++k) resampled += in_fit[k] && pts[k].resampled;
  if (resampled == 0) {
    detail::fail(out.quality, FitStatus::kTooFewPoints,
                 "no state point has 2 or more half periods to resample");
    return out;
  }
  Rng rng(options.seed);
  std::vector<std::vector<std::size_t>> rows(pts.size());
  std::vector<double> as, bs;
  for (std::size_t r = 0; r < options.resamples; ++r) {
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (!in_fit[k] || !pts[k].resampled) continue;
      const std::size_t cycles = pts[k].source->cycles->phi_c.cycles;
      rows[k].resize(cycles);
      // uniform01 < 1, so the index stays below the number of cycles.
      for (std::size_t& row : rows[k])
        row = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(cycles));
    }
    const NonlocalCollapse c = estimate(rows);
    if (c.quality.usable() && std::isfinite(c.a.value) && std::isfinite(c.b.value)) {
      as.push_back(c.a.value);
      bs.push_back(c.b.value);
    } else {
      ++out.failed;
    }
  }
  out.resamples = as.size();
  if (as.size() < 2 || static_cast<double>(out.failed) >
                           options.max_failed_fraction * static_cast<double>(options.resamples)) {
    detail::fail(out.quality, FitStatus::kIllPosed,
                 std::to_string(out.failed) + " of " + std::to_string(options.resamples) +
                     " refits failed: the collapse is unstable under resampling of the half "
                     "periods");
    return out;
  }
  const double n = static_cast<double>(as.size());
  double ma = 0.0, mb = 0.0;
  for (std::size_t i = 0; i < as.size(); ++i) {
    ma += as[i] / n;
    mb += bs[i] / n;
  }
  double saa = 0.0, sbb = 0.0, sab = 0.0;
  for (std::size_t i = 0; i < as.size(); ++i) {
    saa += (as[i] - ma) * (as[i] - ma);
    sbb += (bs[i] - mb) * (bs[i] - mb);
    sab += (as[i] - ma) * (bs[i] - mb);
  }
  out.a_error = std::sqrt(saa / (n - 1.0));
  out.b_error = std::sqrt(sbb / (n - 1.0));
  out.covariance_ab = sab / (n - 1.0);
  out.quality.status = FitStatus::kOk;
  out.quality.points = as.size();
  return out;
}

}  // namespace granflow::analysis
