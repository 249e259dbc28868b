#include "granflow/analysis/nonlocal_phases.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/local_fits.hpp"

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

/// The mean of f over the samples of \a r where it is finite (NaN without any).
template <class F>
double finite_mean(SampleRange r, F&& f) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t j = r.begin; j < r.end; ++j) {
    const double v = f(j);
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : kNaN;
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
  const CycleEstimator estimator = [&](const std::vector<std::vector<MeanSem>>& m) {
    const CentralSeries s = central_series(m, law, density);
    auto kappa = [&](std::size_t j) {
      return kappa_at(m, offset, profiles.y, j, density, band_height);
    };
    auto dmu = [&](std::size_t j) { return s.delta_mu[j]; };
    const double k1 = finite_mean(first, kappa), k2 = finite_mean(second, kappa),
                 kp = finite_mean(plateau, kappa);
    const double d2 = finite_mean(second, dmu), dp = finite_mean(plateau, dmu);
    const double chi_change = chi.at(k2) - chi.at(kp);
    const double off_first = finite_mean(first, [&](std::size_t j) {
      const double k = kappa(j);
      return std::isfinite(k) ? s.delta_mu[j] - chi.at(k) : kNaN;
    });
    return std::vector<double>{
        k1, k2, kp, k2 - kp, k2 / k1, d2, d2 - dp, chi_change, d2 - dp - chi_change, off_first};
  };
  e = bootstrap_cycles(channels, kQuantities, estimator, options);
  // chi's parameter errors at the full sample's kappa, first order with the a-b covariance.
  const double k2 = e[kKappaSecond].value, kp = e[kKappaPlateau].value;
  const auto [a2, b2] = chi_gradient(chi, k2);
  const auto [ap, bp] = chi_gradient(chi, kp);
  const double ga = a2 - ap, gb = b2 - bp;
  const double var = ga * ga * chi.a.error * chi.a.error + gb * gb * chi.b.error * chi.b.error +
                     2.0 * ga * gb * chi.covariance_ab;
  out.chi_change_parameter_error = std::sqrt(std::max(var, 0.0));
  const double boot = e[kDeparture].standard_error;
  out.departure_error =
      std::sqrt(boot * boot + out.chi_change_parameter_error * out.chi_change_parameter_error);
  return result();
}

}  // namespace granflow::analysis
