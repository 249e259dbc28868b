// The fit task of a cell: the paper's fits over the cell's state points (docs/report.md).
#include "granflow/workflow/fit_task.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "granflow/analysis/bootstrap.hpp"
#include "granflow/analysis/central_relaxation.hpp"
#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/local_fits.hpp"
#include "granflow/analysis/nonlocal_phases.hpp"
#include "granflow/analysis/relaxation.hpp"
#include "granflow/analysis/scaling.hpp"
#include "granflow/analysis/steady_fits.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"
#include "granflow/workflow/csv.hpp"
#include "granflow/workflow/fits_document.hpp"
#include "granflow/workflow/steady_document.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;
namespace an = granflow::analysis;

an::Estimate estimate_of(const MeanSem& m) { return {m.mean, m.sem}; }

/// One state point's aggregate, read back.
struct Point {
  std::string label;
  double density = 0.0;
  an::Estimate phi_g;              ///< all disk area between the wall faces (the steady run)
  double phi_g_flowing = 0.0;      ///< N <a> / (L H) of the flowing disks
  double normal_ratio = an::kNaN;  ///< sigma_yy / ((sigma_xx + sigma_yy) / 2) in the band
  an::Estimate run_i_g, run_phi_c, run_mu_c, run_i_c;  ///< the steady run before the reversals
  Table profiles;
  std::vector<double> times;  ///< sample times since the reversal
  an::CentralCycles cycles;   ///< per half period, in the order they were run
  /// The band's fabric shear component a_s per half period (no cycles: an aggregate of an
  /// older granflow, without it).
  an::CycleMatrix fabric;
  /// Its normal component a_n (no cycles: an aggregate that did not record it).
  an::CycleMatrix fabric_normal;
  /// Every half period's profiles u(y) and P(y), rows as in \a cycles (kappa and its
  /// bootstrap).
  an::ProfileCycles profile_cycles;
  /// The row of each half period (chunk, half) in \a cycles and \a profile_cycles.
  std::map<std::pair<double, double>, std::size_t> half_rows;
  /// A steady-only state point (/state_points/steady_only): no half periods.
  bool steady_only() const { return cycles.phi_c.cycles == 0; }
};

/// The half periods of halves.csv as cycle matrices, ordered by (chunk, half).
void read_halves(const Table& h, Point& p) {
  const auto chunk = h.numbers("chunk"), half = h.numbers("half"), ti = h.numbers("time_index"),
             time = h.numbers("time"), phi = h.numbers("phi_c"), P = h.numbers("P_c"),
             tau = h.numbers("tau_c"), gamma = h.numbers("gamma_c"), wall = h.numbers("wall_P");
  std::map<std::pair<double, double>, std::size_t>& index = p.half_rows;
  std::size_t times = 0;
  for (std::size_t r = 0; r < ti.size(); ++r) {
    index.emplace(std::make_pair(chunk[r], half[r]), 0);
    times = std::max(times, static_cast<std::size_t>(ti[r]) + 1);
  }
  std::size_t k = 0;
  for (auto& [key, i] : index) i = k++;
  const std::size_t n = index.size();
  p.times.assign(times, an::kNaN);
  an::CycleMatrix empty{n, times, std::vector<double>(n * times, an::kNaN)};
  p.cycles = {empty, empty, empty, empty, empty};
  for (std::size_t r = 0; r < ti.size(); ++r) {
    const std::size_t j = static_cast<std::size_t>(ti[r]);
    const std::size_t at = index[{chunk[r], half[r]}] * times + j;
    p.times[j] = time[r];
    p.cycles.phi_c.values[at] = phi[r];
    p.cycles.pressure.values[at] = P[r];
    p.cycles.shear_stress.values[at] = tau[r];
    p.cycles.shear_rate.values[at] = gamma[r];
    p.cycles.wall_pressure.values[at] = wall[r];
  }
  // The fabric's components, when the aggregate recorded them; samples of an older granflow
  // within the chunks (NaN) leave the point without them.
  auto component = [&](const char* column, an::CycleMatrix& m) {
    if (std::find(h.header.begin(), h.header.end(), column) == h.header.end()) return;
    const auto v = h.numbers(column);
    m = empty;
    for (std::size_t r = 0; r < ti.size(); ++r)
      m.values[index[{chunk[r], half[r]}] * times + static_cast<std::size_t>(ti[r])] = v[r];
    if (std::any_of(m.values.begin(), m.values.end(), [](double x) { return std::isnan(x); }))
      m = {};
  };
  component("fabric_c", p.fabric);
  component("fabric_n_c", p.fabric_normal);
  if (p.fabric.cycles == 0) p.fabric_normal = {};
  for (double v : p.cycles.phi_c.values)
    if (std::isnan(v))
      throw InputError(h.source +
                       ": a half period lacks a sample time; the aggregate is "
                       "incomplete (rerun its task)");
}

/// The half periods' profiles of half_profiles.csv as one cycle matrix per bin and field,
/// rows as read_halves() ordered them; bin positions from the mean profiles (profiles.csv).
void read_half_profiles(const Table& h, Point& p) {
  const auto chunk = h.numbers("chunk"), half = h.numbers("half"), ti = h.numbers("time_index"),
             bin = h.numbers("bin"), u = h.numbers("u"), P = h.numbers("P");
  const auto pti = p.profiles.numbers("time_index"), pbin = p.profiles.numbers("bin"),
             py = p.profiles.numbers("y");
  std::map<std::size_t, double> y_of_bin;
  for (std::size_t r = 0; r < pti.size(); ++r)
    if (pti[r] == 0) y_of_bin[static_cast<std::size_t>(pbin[r])] = py[r];
  an::ProfileCycles& c = p.profile_cycles;
  for (const auto& [b, y] : y_of_bin) c.y.push_back(y);
  const std::size_t n = p.cycles.phi_c.cycles, times = p.times.size(), bins = c.y.size();
  const an::CycleMatrix empty{n, times, std::vector<double>(n * times, an::kNaN)};
  c.u.assign(bins, empty);
  c.pressure.assign(bins, empty);
  for (std::size_t r = 0; r < ti.size(); ++r) {
    const auto row = p.half_rows.find({chunk[r], half[r]});
    const auto b = static_cast<std::size_t>(bin[r]), j = static_cast<std::size_t>(ti[r]);
    if (row == p.half_rows.end() || b >= bins || j >= times)
      throw InputError(h.source + ": row " + std::to_string(r + 2) +
                       " names a half period, bin or time that halves.csv and profiles.csv "
                       "do not have; the aggregate is inconsistent (rerun its task)");
    c.u[b].values[row->second * times + j] = u[r];
    c.pressure[b].values[row->second * times + j] = P[r];
  }
  for (const auto* field : {&c.u, &c.pressure})
    for (const an::CycleMatrix& m : *field)
      for (double v : m.values)
        if (std::isnan(v))
          throw InputError(h.source +
                           ": a half period lacks a bin at a sample time; the aggregate is "
                           "incomplete (rerun its task)");
}

/// A member of steady.json that the fit needs and its type keeps optional (a steady run of
/// the soft engine always writes it); \a pointer names it in the error.
const MeanSem& needed(const std::optional<MeanSem>& m, const std::string& path,
                      const char* pointer) {
  if (!m) throw InputError(path + ": " + pointer + " is missing");
  return *m;
}
const std::vector<double>& needed_profile(const SteadyShearResult& s, const std::string& name,
                                          const std::string& path) {
  for (const SteadyShearResult::Profile& p : s.profiles)
    if (p.name == name) {
      if (p.mean.size() != s.y.size())
        throw InputError(path + ": /profiles/" + name + "/mean has not one value per y");
      return p.mean;
    }
  throw InputError(path + ": /profiles/" + name + " is missing");
}

/// sigma_yy / P_mean over the bins of the central band |y| <= H/6, P_mean = (xx + yy) / 2,
/// from the steady run's profiles: what changes I_c when P is the mean normal stress.
double band_normal_ratio(const SteadyShearResult& s, double height, const std::string& path) {
  const std::vector<double>& y = s.y;
  const std::vector<double>& xx = needed_profile(s, "sigma_xx", path);
  const std::vector<double>& yy = needed_profile(s, "P", path);
  double sxx = 0.0, syy = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k)
    if (std::abs(y[k]) <= height / 6.0) {
      sxx += xx[k];
      syy += yy[k];
    }
  return sxx + syy > 0.0 ? syy / (0.5 * (sxx + syy)) : an::kNaN;
}

Point read_point(const std::string& d, FileSystem& fs) {
  const std::string path = d + "/steady.json";
  const AggregateSteady s = read_aggregate_steady(fs, path);
  Point p;
  p.label = s.label;
  p.density = s.density;
  p.phi_g = estimate_of(s.steady.global.phi_G);
  p.phi_g_flowing = s.phi_g_flowing;
  p.normal_ratio = band_normal_ratio(s.steady, s.height, path);
  p.run_i_g = estimate_of(needed(s.steady.global.I_G, path, "/steady/global/I_G"));
  p.run_phi_c = estimate_of(s.steady.central.phi);
  p.run_mu_c = estimate_of(s.steady.central.mu);
  p.run_i_c = estimate_of(needed(s.steady.central.I, path, "/steady/central/I"));
  p.profiles = parse_csv(fs.read(d + "/profiles.csv"), d + "/profiles.csv");
  read_halves(parse_csv(fs.read(d + "/halves.csv"), d + "/halves.csv"), p);
  const std::string half_profiles = d + "/half_profiles.csv";
  if (!fs.exists(half_profiles))
    throw InputError(half_profiles +
                     " is missing: the aggregate was made by a granflow before aggregate "
                     "revision 5 (kept by --accept-code aggregate?); rerun the aggregate task");
  read_half_profiles(parse_csv(fs.read(half_profiles), half_profiles), p);
  return p;
}

/// The steady values of a state point that the fits use, and where they come from.
struct Steady {
  an::Estimate phi_c, mu_c, i_c, i_g;
  std::string source;
  an::RelaxedPlateau plateau;
  bool relaxed = false;          ///< the plateau starts after plateau_min_tau2 tau_2
  double first_tau2 = an::kNaN;  ///< the tau_2 that decided it
  bool in_range = false;         ///< phi_G in analysis.phi_G_range
  an::Estimate i_c_mean;         ///< I_c with P the band's mean normal stress
};

/// The relaxation options of the manifest (without a given asymptote).
an::RelaxationOptions relaxation_options(const json& params) {
  an::RelaxationOptions o;
  o.tail_delay = params["tail_delay"].get<double>();
  return o;
}

/// The plateau gives the steady values when it starts after plateau_min_tau2 tau_2, tau_2
/// from a first estimate with the paper's mu(I) (tau_2 hardly depends on the law: only its
/// tail start moves with tau_1); a state point still relaxing there takes the steady run's.
Steady steady_values(const Point& p, const json& params) {
  Steady s;
  s.in_range = p.phi_g.value >= params["phi_G_range"][0].get<double>() &&
               p.phi_g.value <= params["phi_G_range"][1].get<double>();
  if (!p.steady_only()) {  // (a steady-only point has no half periods: its steady run's values)
    const double from = params["plateau_from"].get<double>() * params["half_period"].get<double>();
    s.plateau = an::relaxed_plateau(p.times, p.cycles, from, p.density, 1.0);
    const an::ExponentialFit tail = an::estimate_relaxation(p.times, p.cycles, an::MuOfI{},
                                                            p.density, relaxation_options(params))
                                        .fits.tau2;
    const double need = params["plateau_min_tau2"].get<double>();
    s.relaxed = tail.quality.usable() && from >= need * tail.tau.value;
    s.first_tau2 = tail.quality.usable() ? tail.tau.value : an::kNaN;
  }
  if (!p.steady_only() && params["steady_values"] == "plateau" && s.plateau.usable() && s.relaxed) {
    const an::RelaxedPlateau& q = s.plateau;
    s.phi_c = {q.phi_c.mean, q.phi_c.sem};
    s.mu_c = {q.mu_c.mean, q.mu_c.sem};
    s.i_c = {q.inertial_c.mean, q.inertial_c.sem};
    s.i_g = {q.inertial_g.mean, q.inertial_g.sem};
    s.source = "plateau";
  } else {
    s.phi_c = p.run_phi_c;
    s.mu_c = p.run_mu_c;
    s.i_c = p.run_i_c;
    s.i_g = p.run_i_g;
    s.source = "steady_run";
  }
  s.i_c_mean = {s.i_c.value * std::sqrt(p.normal_ratio), s.i_c.error};
  return s;
}

/// The steady part of a state point's entry in fits.json (a steady-only point's plateau is
/// the empty default: no window, no half periods).
StatePointFit steady_entry(const Point& p, const Steady& s) {
  StatePointFit e;
  e.label = p.label;
  e.phi_g = p.phi_g;
  e.phi_g_flowing = p.phi_g_flowing;
  e.i_g = s.i_g;
  e.phi_c = s.phi_c;
  e.mu_c = s.mu_c;
  e.i_c = s.i_c;
  e.i_c_mean_normal_stress = s.i_c_mean;
  e.steady_source = s.source;
  e.steady_run = {p.run_phi_c, p.run_mu_c, p.run_i_c, p.run_i_g};
  e.plateau = {s.plateau.from,    s.relaxed,        s.first_tau2,
               s.plateau.samples, s.plateau.halves, s.plateau.blocks};
  e.in_phi_g_range = s.in_range;
  return e;
}

/// The relaxation against the steady laws (SecondPhase): the first phase from the turn of
/// the centre to the maximum, the second-phase window from the tail fit's start to
/// second_phase_window tau_2 later but before the plateau, the relaxed plateau as the steady
/// reference. Without a maximum, a tail fit, a phi(I) fit or a relaxed plateau (one that
/// starts plateau_min_tau2 tau_2 after the reversal): no entry.
std::optional<SecondPhase> second_phase(const Point& p, const an::CentralRelaxation& rel,
                                        const Steady& s, const an::LocalLaws& laws,
                                        bool phi_law_usable, const json& params,
                                        const an::BootstrapOptions& bopt) {
  const an::RelaxationFits& f = rel.fits;
  if (!f.peak.quality.usable() || !f.tau2.quality.usable() || !phi_law_usable ||
      !s.plateau.usable() || !s.relaxed)
    return std::nullopt;
  SecondPhase q;
  q.from = f.tail_start;
  q.to = std::min(f.tail_start + params["second_phase_window"].get<double>() * f.tau2.tau.value,
                  s.plateau.from);
  const an::SampleRange second = an::samples_between(p.times, q.from, q.to);
  q.samples = second.size();
  q.departures = an::law_departures(p.times, p.cycles, laws, p.density,
                                    {rel.first_phase_start, f.peak.index + 1}, second,
                                    an::samples_between(p.times, s.plateau.from, HUGE_VAL), bopt);
  return q;
}

/// The fabric's relaxation after the reversal: the band's a_s(t) averaged over the half
/// periods, fitted from the first sample by a_s = A exp(-t / tau_F) + c (t from the
/// reversal: A the decaying part at the reversal, c the steady value), weighted by the
/// half periods' standard errors (\a means: cycle_means of p.fabric); tau_F's error from a
/// bootstrap over half periods when there is one.
FabricRelaxation fabric_relaxation(const Point& p, const std::vector<MeanSem>& means,
                                   const an::BootstrapOptions& bopt, double plateau_from) {
  an::ExponentialOptions eo;
  eo.offset = true;
  auto fit = [&p](const std::vector<MeanSem>& m, const an::ExponentialOptions& options) {
    std::vector<double> y, e;
    bool weighted = true;
    for (const MeanSem& v : m) {
      y.push_back(v.mean);
      e.push_back(v.sem);
      weighted = weighted && v.sem > 0.0;
    }
    return an::fit_exponential(p.times, y, weighted ? e : std::vector<double>{}, options);
  };
  FabricRelaxation f;
  f.time.fit = fit(means, eo);
  f.time.fit_error = f.time.fit.tau.error;
  f.time.error_source = "fit";
  f.first = means.empty() ? an::kNaN : means.front().mean;
  if (bopt.resamples > 0 && p.fabric.cycles >= 2 && f.time.fit.quality.usable()) {
    f.bootstrap = an::bootstrap_cycles(
        {p.fabric}, 1,
        [&](const std::vector<std::vector<MeanSem>>& m) {
          // The replicates skip the shape test, as the relaxation's do
          // (an::bootstrap_relaxation).
          const an::ExponentialFit r = fit(m[0], eo.without_shape_test());
          return std::vector<double>{r.quality.usable() ? r.tau.value : an::kNaN};
        },
        bopt)[0];
    if (f.bootstrap->quality.usable()) {
      f.time.fit.tau.error = f.bootstrap->standard_error;
      f.time.error_source = "bootstrap";
    }
  }
  if (p.fabric_normal.cycles > 0) {
    std::vector<double> shear, normal;
    for (const MeanSem& m : means) shear.push_back(m.mean);
    for (const MeanSem& m : an::cycle_means(p.fabric_normal)) normal.push_back(m.mean);
    f.orientation = an::fabric_orientation(p.times, shear, normal, plateau_from);
    if (bopt.resamples > 0 && p.fabric.cycles >= 2) {
      const std::vector<an::BootstrapEstimate> b = an::bootstrap_cycles(
          {p.fabric, p.fabric_normal}, 2,
          [&](const std::vector<std::vector<MeanSem>>& m) {
            std::vector<double> s, c;
            for (const MeanSem& v : m[0]) s.push_back(v.mean);
            for (const MeanSem& v : m[1]) c.push_back(v.mean);
            const an::FabricOrientation r = an::fabric_orientation(p.times, s, c, plateau_from);
            return std::vector<double>{r.half_turn_time, r.half_turn_normal};
          },
          bopt);
      f.orientation_bootstrap = std::array<an::BootstrapEstimate, 2>{b[0], b[1]};
    }
  }
  return f;
}

}  // namespace

void run_fit_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& params = task["params"];
  const std::string work = task["work"].get<std::string>();
  std::vector<Point> points;
  for (const json& in : task["inputs"])
    points.push_back(read_point(work + "/tasks/" + in["dir"].get<std::string>(), fs));
  const double range_lo = params["phi_G_range"][0].get<double>(),
               range_hi = params["phi_G_range"][1].get<double>();
  const bool loose_in_mu = params["loose_points_in_mu_fit"].get<bool>();
  // Steady state over the state points: mu(I), phi_c(I_c), phi_G(I_G), from the points in the
  // phi_G range (and, if asked, the looser ones in mu(I) only).
  std::vector<Steady> steady;
  std::vector<an::SteadyLawPoint> law_points;
  for (const Point& p : points) {
    steady.push_back(steady_values(p, params));
    const Steady& s = steady.back();
    law_points.push_back({s.i_c, s.mu_c, s.phi_c, s.i_c_mean, s.i_g, p.phi_g, s.in_range,
                          !s.in_range && loose_in_mu && p.phi_g.value < range_lo});
  }
  const an::SteadyLawFits laws = an::fit_steady_laws(law_points);
  const an::MuOfIFit& mu_fit = laws.mu_of_i;
  const an::PackingLawFit& phi_fit = laws.phi_of_i;
  const an::PackingLawFit& phi_fit_mean = laws.phi_of_i_mean_normal;
  const an::PackingLawFit& phig_fit = laws.phi_g_of_i_g;
  const bool own_law = mu_fit.quality.usable();
  const an::MuOfI law = own_law ? mu_fit.law : an::MuOfI{};  // the paper's law if the fit failed
  FitsDocument out;
  out.cell = params["cell"].get<std::string>();
  out.variant = params["variant"].get<std::string>();
  out.cell_name = params["cell_name"].get<std::string>();
  out.steady.mu_of_i = mu_fit;
  out.steady.phi_of_i = phi_fit;
  out.steady.phi_of_i_mean_normal = phi_fit_mean;
  out.steady.phi_g_of_i_g = phig_fit;
  out.steady.phi_g_range = {range_lo, range_hi};
  out.steady.loose_points_in_mu_fit = loose_in_mu;
  out.steady.delta_mu_law = own_law ? "fitted mu(I)" : "the paper's mu(I) (the fit is not usable)";
  // Per state point: the estimator over all half periods, its bootstrap, kappa(t).
  an::CollapsePoints collapse;
  std::string series =
      "state_point,label,time,phi_c,phi_c_sem,mu_c,mu_c_sem,I_c,I_c_sem,delta_mu,delta_mu_sem,"
      "kappa,kappa_sem\n";
  std::string collapse_csv = "state_point,label,kappa,delta_mu,delta_mu_sem,kappa_sem\n";
  std::string fabric_csv = "state_point,label,time,fabric_c,fabric_c_sem,anisotropy,direction\n";
  std::vector<double> t1_phig, t1, t1e, t2_phig, t2, t2e;
  an::BootstrapOptions bopt;
  bopt.resamples = params["bootstrap"].get<std::size_t>();
  bopt.seed = params["seed"].get<std::uint64_t>();
  const double half = params["half_period"].get<double>();
  // The windows of the state points with a second-phase entry, for the test against chi(kappa)
  // once the collapse is fitted.
  struct Windows {
    std::size_t point, entry;
    an::SampleRange first, second, plateau;
  };
  std::vector<Windows> windows;
  std::vector<an::CollapseSource> collapse_sources;  // for the collapse's bootstrap
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Point& p = points[k];
    const Steady& s = steady[k];
    if (p.steady_only()) {  // its steady values only: no relaxation to fit
      StatePointFit sp = steady_entry(p, s);
      sp.steady_only = true;
      sp.maximum.quality.reason = "a steady-only state point: no reversals";
      sp.tau1.fit.quality.reason = sp.tau2.fit.quality.reason = sp.maximum.quality.reason;
      sp.in_laws = false;
      sp.not_in_laws = "steady-only state point (no reversals)";
      out.state_points.push_back(sp);
      continue;
    }
    an::RelaxationOptions ropt = relaxation_options(params);
    if (params["tail_asymptote"] == "plateau") {
      ropt.asymptote = an::TailAsymptote::kGiven;
      ropt.given_asymptote = s.plateau.usable()
                                 ? an::Estimate{s.plateau.phi_c.mean, s.plateau.phi_c.sem}
                                 : an::Estimate{};
    }
    const an::CentralRelaxation rel =
        an::estimate_relaxation(p.times, p.cycles, law, p.density, ropt);
    collapse_sources.push_back({&p.times, &p.cycles, &p.profile_cycles, p.density, ropt});
    const an::CentralSeries& cs = rel.series;
    const std::vector<double>& t = p.times;
    // kappa(t), with the bootstrap's error at every sample where there is one.
    const double band = params["kappa_band"].get<double>();
    std::vector<double> kappa = an::kappa_series(p.profile_cycles, p.density, band);
    std::vector<double> kappa_sem(kappa.size(), an::kNaN);
    if (bopt.resamples > 0 && p.profile_cycles.cycles() >= 2) {
      const std::vector<an::BootstrapEstimate> b =
          an::kappa_bootstrap(p.profile_cycles, p.density, band, bopt);
      for (std::size_t j = 0; j < b.size() && j < kappa.size(); ++j)
        if (b[j].quality.usable() && std::isfinite(kappa[j])) kappa_sem[j] = b[j].standard_error;
    }
    const bool in_range = s.in_range;
    StatePointFit sp = steady_entry(p, s);
    sp.first_phase_start = rel.first_phase_start < t.size() ? t[rel.first_phase_start] : an::kNaN;
    sp.maximum = rel.fits.peak;
    sp.tau1.fit = rel.fits.tau1;
    sp.tau2.fit = rel.fits.tau2;
    sp.tail_start = rel.fits.tail_start;
    // The error of tau_1 and tau_2: the bootstrap's standard error over half periods when
    // there is one (the fit's own error treats the samples along t as independent, and they
    // are not: test_analysis_central.cpp measures 18 % and 57 % coverage for it), else the
    // fit's. Both are kept.
    for (RelaxationTime* r : {&sp.tau1, &sp.tau2}) {
      r->fit_error = r->fit.tau.error;
      r->error_source = "fit";
    }
    if (bopt.resamples > 0 && rel.fits.peak.quality.usable()) {
      sp.bootstrap = an::bootstrap_relaxation(t, p.cycles, law, p.density, ropt, bopt);
      for (auto [r, bs] :
           {std::pair<RelaxationTime*, const an::BootstrapEstimate*>{&sp.tau1, &sp.bootstrap->tau1},
            {&sp.tau2, &sp.bootstrap->tau2}})
        if (bs->quality.usable()) {
          r->fit.tau.error = bs->standard_error;
          r->error_source = "bootstrap";
        }
    }
    const an::Estimate tau1 = sp.tau1.fit.tau, tau2 = sp.tau2.fit.tau;
    // The paper's rule: a half period longer than 10 tau_2, so each relaxation is complete
    // before the next reversal. A state point that breaks it keeps its own fits but enters
    // neither law (its next reversal starts from an unrelaxed state); so does one outside
    // the phi_G range.
    // Nor does one at or beyond the fitted phi*_G (a dense-end target can land there, as
    // phi*_G is extrapolated to I_G -> 0): it has no distance to phi*_G, and
    // (phi*_G - phi_G)^(3/2) is undefined. Left in, it would fail the whole tau_2 law and give
    // the tau_1 law a negative distance.
    const an::ExponentialFit& tail = rel.fits.tau2;
    const bool complete = !tail.quality.usable() || 10.0 * tail.tau.value <= half;
    const bool below = !phig_fit.quality.usable() || p.phi_g.value < phig_fit.phi_max.value;
    sp.in_laws = complete && in_range && below;
    if (!complete) {
      char why[128];
      std::snprintf(why, sizeof why, "half period %g < 10 tau_2 = %.3g: relaxation incomplete",
                    half, 10.0 * tail.tau.value);
      sp.not_in_laws = why;
    } else if (!in_range) {
      char why[128];
      std::snprintf(why, sizeof why, "phi_G outside the fit range [%g, %g]", range_lo, range_hi);
      sp.not_in_laws = why;
    } else if (!below) {
      char why[128];
      std::snprintf(why, sizeof why, "phi_G = %.5g at or beyond phi*_G = %.5g: no distance to it",
                    p.phi_g.value, phig_fit.phi_max.value);
      sp.not_in_laws = why;
    }
    if (sp.in_laws && rel.fits.tau1.quality.usable()) {
      t1_phig.push_back(p.phi_g.value);
      t1.push_back(tau1.value);
      t1e.push_back(tau1.error);
    }
    if (sp.in_laws && tail.quality.usable()) {
      t2_phig.push_back(p.phi_g.value);
      t2.push_back(tau2.value);
      t2e.push_back(tau2.error);
    }
    if (rel.fits.peak.quality.usable() && kappa.size() == t.size()) {
      const std::size_t before = collapse.kappa.size();
      an::add_first_phase(collapse, k, t, kappa, cs.delta_mu, cs.delta_mu_sem, rel.fits.peak,
                          rel.first_phase_start);
      // The points the collapse fit takes (the first phase), for fig. 4c.
      for (std::size_t i = before; i < collapse.kappa.size(); ++i) {
        collapse_csv += std::to_string(k) + "," + p.label;
        for (double v : {collapse.kappa[i], collapse.delta_mu[i],
                         collapse.delta_mu_error.empty() ? an::kNaN : collapse.delta_mu_error[i],
                         kappa_sem[collapse.sample[i]]}) {
          collapse_csv += ',';
          collapse_csv += exact_text(v);
        }
        collapse_csv += '\n';
      }
    }
    for (std::size_t i = 0; i < t.size(); ++i) {
      series += std::to_string(k) + "," + p.label;
      for (double v : {t[i], cs.phi[i], cs.phi_sem[i], cs.mu[i], cs.mu_sem[i], cs.inertial[i],
                       cs.inertial_sem[i], cs.delta_mu[i], cs.delta_mu_sem[i],
                       i < kappa.size() ? kappa[i] : an::kNaN,
                       i < kappa_sem.size() ? kappa_sem[i] : an::kNaN}) {
        series += ',';
        series += exact_text(v);
      }
      series += '\n';
    }
    if (rel.fits.peak.quality.usable()) {
      const std::size_t top = rel.fits.peak.index;
      sp.i_c_at_maximum = {cs.inertial[top], cs.inertial_sem[top]};
    }
    sp.second_phase = second_phase(p, rel, s, {law, phi_fit.phi_max.value, phi_fit.slope_m.value},
                                   phi_fit.quality.usable(), params, bopt);
    if (sp.second_phase)
      windows.push_back({k, out.state_points.size(),
                         an::SampleRange{rel.first_phase_start, rel.fits.peak.index + 1},
                         an::samples_between(t, sp.second_phase->from, sp.second_phase->to),
                         an::samples_between(t, s.plateau.from, HUGE_VAL)});
    if (p.fabric.cycles > 0) {
      const std::vector<MeanSem> m = an::cycle_means(p.fabric);
      sp.fabric = fabric_relaxation(p, m, bopt, s.plateau.from);
      const an::FabricOrientation* o = sp.fabric->orientation ? &*sp.fabric->orientation : nullptr;
      for (std::size_t i = 0; i < t.size(); ++i) {
        fabric_csv += std::to_string(k) + "," + p.label;
        for (double v : {t[i], m[i].mean, m[i].sem, o ? o->anisotropy[i] : an::kNaN,
                         o ? o->direction[i] : an::kNaN}) {
          fabric_csv += ',';
          fabric_csv += exact_text(v);
        }
        fabric_csv += '\n';
      }
    }
    out.state_points.push_back(sp);
  }
  // Across state points: tau_1 and tau_2 against the distance to phi*_G; the collapse.
  const double phi_star_g = phig_fit.phi_max.value;
  if (phig_fit.quality.usable()) {
    out.laws.fitted = true;
    out.laws.tau1_vs_distance = an::fit_tau1_law(t1_phig, t1, t1e, phi_star_g);
    out.laws.tau2_vs_distance_3_2 = an::fit_tau2_law(t2_phig, t2, t2e, phi_star_g);
  } else {
    out.laws.reason = "phi*_G could not be fitted: " + phig_fit.quality.reason;
  }
  out.collapse = {collapse.kappa.size(), an::fit_nonlocal_collapse(collapse), std::nullopt};
  // The errors of a and b over half periods, for comparisons of cells (the fit's own treat
  // the first-phase samples along t as independent).
  if (bopt.resamples > 0 && out.collapse.fit.quality.usable())
    out.collapse.bootstrap =
        an::bootstrap_collapse(collapse_sources, law, params["kappa_band"].get<double>(), {}, bopt);
  // The second phase against the first phase's chi(kappa): the paper's "first phase only".
  if (out.collapse.fit.quality.usable())
    for (const Windows& w : windows) {
      const Point& p = points[w.point];
      out.state_points[w.entry].second_phase->nonlocal = an::second_phase_nonlocality(
          p.times, p.cycles, p.profile_cycles, law, out.collapse.fit, p.density,
          params["kappa_band"].get<double>(), w.first, w.second, w.plateau, bopt);
    }
  fs.write_atomic(dir + "/fits.json", to_json(out).dump(2) + "\n");
  fs.write_atomic(dir + "/series.csv", series);
  fs.write_atomic(dir + "/collapse.csv", collapse_csv);
  fs.write_atomic(dir + "/fabric.csv", fabric_csv);
}

}  // namespace granflow::workflow
