// The fit task of a cell: the paper's fits over the cell's state points (docs/report.md).
#include "granflow/workflow/fit_task.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "granflow/analysis/bootstrap.hpp"
#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/local_fits.hpp"
#include "granflow/analysis/relaxation.hpp"
#include "granflow/analysis/scaling.hpp"
#include "granflow/analysis/steady_fits.hpp"
#include "granflow/workflow/csv.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;
namespace an = granflow::analysis;

json est(const an::Estimate& e) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"value", num(e.value)}, {"error", num(e.error)}};
}

json quality(const an::FitQuality& q) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"status", an::to_string(q.status)},
          {"usable", q.usable()},
          {"reason", q.reason},
          {"points", q.points},
          {"dof", q.dof},
          {"r_squared", num(q.r_squared)},
          {"rms_residual", num(q.rms_residual)},
          {"errors_scaled", q.errors_scaled}};
}

json boot(const an::BootstrapEstimate& b) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"value", num(b.value)},        {"standard_error", num(b.standard_error)},
          {"lower", num(b.lower)},        {"upper", num(b.upper)},
          {"resamples", b.resamples},     {"failed", b.failed},
          {"quality", quality(b.quality)}};
}

an::Estimate mean_of(const json& j) { return {j["mean"].get<double>(), j["sem"].get<double>()}; }

std::string put(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// One state point's aggregate, read back.
struct Point {
  std::string label;
  double density = 0.0;
  an::Estimate phi_g, i_g, phi_c, mu_c, i_c;
  Table central, profiles, halves;
};

/// kappa(t) at every sample time from the mean profiles: shear rate from local quadratic
/// fits of u(y), I(y) = gamma / sqrt(P / rho), then the even quartic fit over the band.
std::vector<double> kappa_series(const Point& p, double band) {
  const auto ti = p.profiles.numbers("time_index"), y = p.profiles.numbers("y"),
             u = p.profiles.numbers("u"), u_sem = p.profiles.numbers("u_sem"),
             P = p.profiles.numbers("P");
  std::map<std::size_t, std::vector<std::size_t>> rows;
  for (std::size_t r = 0; r < ti.size(); ++r) rows[static_cast<std::size_t>(ti[r])].push_back(r);
  std::vector<double> kappa;
  for (const auto& [t, idx] : rows) {
    std::vector<double> yy, uu, ue, pp;
    for (std::size_t r : idx) {
      yy.push_back(y[r]);
      uu.push_back(u[r]);
      ue.push_back(u_sem[r] > 0 ? u_sem[r] : 1e-12);
      pp.push_back(P[r]);
    }
    const an::ShearRateProfile g = an::shear_rate_profile(yy, uu, ue);
    std::vector<double> gamma;
    for (const an::Estimate& e : g.shear_rate) gamma.push_back(e.value);
    const std::vector<double> inertial = an::inertial_number_profile(gamma, pp, p.density);
    kappa.push_back(an::fit_kappa(yy, inertial, {}, band).kappa.value);
  }
  return kappa;
}

/// Per-half-period Delta mu(t) and phi_c(t) as cycle matrices, for the bootstrap.
void half_matrices(const Point& p, const an::MuOfI& law, an::CycleMatrix& dmu,
                   an::CycleMatrix& phi) {
  const std::size_t cs = p.halves.column("sample");
  const auto ti = p.halves.numbers("time_index"), ph = p.halves.numbers("phi_c"),
             P = p.halves.numbers("P_c"), tau = p.halves.numbers("tau_c"),
             gamma = p.halves.numbers("gamma_c");
  std::map<std::string, std::map<std::size_t, std::size_t>> by_half;
  std::size_t times = 0;
  for (std::size_t r = 0; r < ti.size(); ++r) {
    by_half[p.halves.rows[r][cs]][static_cast<std::size_t>(ti[r])] = r;
    times = std::max(times, static_cast<std::size_t>(ti[r]) + 1);
  }
  dmu = {by_half.size(), times, {}};
  phi = {by_half.size(), times, {}};
  for (const auto& [half, rows] : by_half)
    for (std::size_t t = 0; t < times; ++t) {
      const auto it = rows.find(t);
      const std::size_t r = it == rows.end() ? 0 : it->second;
      const double i = an::inertial_number(gamma[r], P[r], p.density);
      dmu.values.push_back(
          it == rows.end() ? an::kNaN : an::delta_mu(law, i, P[r] > 0 ? tau[r] / P[r] : an::kNaN));
      phi.values.push_back(it == rows.end() ? an::kNaN : ph[r]);
    }
}

}  // namespace

void run_fit_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& params = task["params"];
  const std::string work = task["work"].get<std::string>();
  std::vector<Point> points;
  for (const json& in : task["inputs"]) {
    const std::string d = work + "/tasks/" + in["dir"].get<std::string>();
    const json s = json::parse(fs.read(d + "/steady.json"));
    Point p;
    p.label = s["label"].get<std::string>();
    p.density = s["density"].get<double>();
    p.phi_g = mean_of(s["steady"]["global"]["phi_G"]);
    p.i_g = mean_of(s["steady"]["global"]["I_G"]);
    p.phi_c = mean_of(s["steady"]["central"]["phi"]);
    p.mu_c = mean_of(s["steady"]["central"]["mu"]);
    p.i_c = mean_of(s["steady"]["central"]["I"]);
    p.central = parse_csv(fs.read(d + "/central.csv"), d + "/central.csv");
    p.profiles = parse_csv(fs.read(d + "/profiles.csv"), d + "/profiles.csv");
    p.halves = parse_csv(fs.read(d + "/halves.csv"), d + "/halves.csv");
    points.push_back(std::move(p));
  }
  // Steady state over the state points: mu(I), phi_c(I_c), phi_G(I_G).
  std::vector<double> ic, icv, mu, mue, phic, phice, ig, phig, phige;
  for (const Point& p : points) {
    ic.push_back(p.i_c.value);
    mu.push_back(p.mu_c.value);
    mue.push_back(p.mu_c.error);
    phic.push_back(p.phi_c.value);
    phice.push_back(p.phi_c.error);
    ig.push_back(p.i_g.value);
    phig.push_back(p.phi_g.value);
    phige.push_back(p.phi_g.error);
  }
  const an::MuOfIFit mu_fit = an::fit_mu_of_i(ic, mu, mue);
  const an::PackingLawFit phi_fit = an::fit_packing_law(ic, phic, phice);
  const an::PackingLawFit phig_fit = an::fit_packing_law(ig, phig, phige);
  const bool own_law = mu_fit.quality.usable();
  const an::MuOfI law = own_law ? mu_fit.law : an::MuOfI{};  // the paper's law if the fit failed
  json out;
  out["cell"] = params["cell"];
  out["steady"] = {
      {"mu_of_I",
       {{"mu1", est(mu_fit.mu1)},
        {"mu2", est(mu_fit.mu2)},
        {"I0", est(mu_fit.i0)},
        {"quality", quality(mu_fit.quality)}}},
      {"phi_of_I",
       {{"phi_star", est(phi_fit.phi_max)},
        {"m", est(phi_fit.slope_m)},
        {"quality", quality(phi_fit.quality)}}},
      {"phi_G_of_I_G",
       {{"phi_star_G", est(phig_fit.phi_max)},
        {"m_G", est(phig_fit.slope_m)},
        {"quality", quality(phig_fit.quality)}}},
      {"delta_mu_law", own_law ? "fitted mu(I)" : "the paper's mu(I) (the fit is not usable)"}};
  // Per state point: Delta mu(t), the first phase (tau_1), the maximum, the tail (tau_2).
  an::CollapsePoints collapse;
  std::string series =
      "state_point,label,time,phi_c,phi_c_sem,mu_c,mu_c_sem,I_c,I_c_sem,delta_mu,delta_mu_sem,"
      "kappa\n";
  std::vector<double> tau1, tau1e, tau2, tau2e, phig_ok1, phig_ok2;
  std::vector<double> t1_phig, t1, t1e, t2_phig, t2, t2e;
  out["state_points"] = json::array();
  an::BootstrapOptions bopt;
  bopt.resamples = params["bootstrap"].get<std::size_t>();
  bopt.seed = params["seed"].get<std::uint64_t>();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Point& p = points[k];
    const auto t = p.central.numbers("time"), pc = p.central.numbers("phi_c"),
               pce = p.central.numbers("phi_c_sem"), mc = p.central.numbers("mu_c"),
               mce = p.central.numbers("mu_c_sem"), icc = p.central.numbers("I_c"),
               ice = p.central.numbers("I_c_sem");
    std::vector<double> dmu, dmue;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const an::Estimate d = an::delta_mu(law, {icc[i], ice[i]}, {mc[i], mce[i]});
      dmu.push_back(d.value);
      dmue.push_back(d.error);
    }
    const std::vector<double> kappa = kappa_series(p, params["kappa_band"].get<double>());
    // The first phase starts once the centre flows the new way (shear_turned_index: before,
    // mu(I_c) is on the other branch of the odd law and Delta mu jumps by ~2 mu1 / mu).
    an::RelaxationOptions ropt;
    ropt.first_phase_start = an::shear_turned_index(icc, mc, an::find_maximum(t, pc).index);
    const an::RelaxationFits rel = an::fit_relaxation(t, dmu, pc, p.phi_c.value, dmue, pce, ropt);
    json sp = {
        {"label", p.label},
        {"phi_G", est(p.phi_g)},
        {"I_G", est(p.i_g)},
        {"phi_c", est(p.phi_c)},
        {"mu_c", est(p.mu_c)},
        {"I_c", est(p.i_c)},
        {"first_phase_start",
         ropt.first_phase_start < t.size() ? json(t[ropt.first_phase_start]) : json(nullptr)},
        {"maximum",
         {{"time", rel.peak.time},
          {"value", rel.peak.value},
          {"quality", quality(rel.peak.quality)}}},
        {"tau1",
         {{"tau", est(rel.tau1.tau)},
          {"amplitude", est(rel.tau1.amplitude)},
          {"quality", quality(rel.tau1.quality)}}},
        {"tau2",
         {{"tau", est(rel.tau2.tau)},
          {"amplitude", est(rel.tau2.amplitude)},
          {"quality", quality(rel.tau2.quality)}}}};
    if (bopt.resamples > 0 && rel.peak.quality.usable()) {
      an::CycleMatrix dm, ph;
      half_matrices(p, law, dm, ph);
      const an::RelaxationBootstrap b =
          an::bootstrap_relaxation_times(t, dm, ph, p.phi_c.value, ropt, bopt);
      sp["bootstrap"] = {
          {"tau1", boot(b.tau1)}, {"tau2", boot(b.tau2)}, {"peak_time", boot(b.peak_time)}};
    }
    // The paper's rule: a half period longer than 10 tau_2, so each relaxation is complete
    // before the next reversal. A state point that breaks it keeps its own fits but enters
    // neither law (its next reversal starts from an unrelaxed state).
    const double half = params["half_period"].get<double>();
    const bool complete = !rel.tau2.quality.usable() || 10.0 * rel.tau2.tau.value <= half;
    sp["in_laws"] = complete;
    if (!complete) {
      char why[128];
      std::snprintf(why, sizeof why, "half period %g < 10 tau_2 = %.3g: relaxation incomplete",
                    half, 10.0 * rel.tau2.tau.value);
      sp["not_in_laws"] = why;
    }
    if (complete && rel.tau1.quality.usable()) {
      t1_phig.push_back(p.phi_g.value);
      t1.push_back(rel.tau1.tau.value);
      t1e.push_back(rel.tau1.tau.error);
    }
    if (complete && rel.tau2.quality.usable()) {
      t2_phig.push_back(p.phi_g.value);
      t2.push_back(rel.tau2.tau.value);
      t2e.push_back(rel.tau2.tau.error);
    }
    if (rel.peak.quality.usable() && kappa.size() == t.size())
      an::add_first_phase(collapse, k, t, kappa, dmu, dmue, rel.peak, ropt.first_phase_start);
    for (std::size_t i = 0; i < t.size(); ++i) {
      series += std::to_string(k) + "," + p.label;
      for (double v : {t[i], pc[i], pce[i], mc[i], mce[i], icc[i], ice[i], dmu[i], dmue[i],
                       i < kappa.size() ? kappa[i] : an::kNaN}) {
        series += ',';
        series += put(v);
      }
      series += '\n';
    }
    out["state_points"].push_back(sp);
  }
  // Across state points: tau_1 and tau_2 against the distance to phi*_G; the collapse.
  const double phi_star_g = phig_fit.phi_max.value;
  if (phig_fit.quality.usable()) {
    const an::LineFit l1 = an::fit_tau1_law(t1_phig, t1, t1e, phi_star_g);
    const an::LineFit l2 = an::fit_tau2_law(t2_phig, t2, t2e, phi_star_g);
    out["laws"] = {{"tau1_vs_distance",
                    {{"intercept", est(l1.intercept)},
                     {"slope", est(l1.slope)},
                     {"quality", quality(l1.quality)}}},
                   {"tau2_vs_distance_3_2",
                    {{"intercept", est(l2.intercept)},
                     {"slope", est(l2.slope)},
                     {"quality", quality(l2.quality)}}}};
  } else {
    out["laws"] = {{"reason", "phi*_G could not be fitted: " + phig_fit.quality.reason}};
  }
  const an::NonlocalCollapse c = an::fit_nonlocal_collapse(collapse);
  out["collapse"] = {{"points", collapse.kappa.size()},
                     {"linear_slope", est(c.linear_slope)},
                     {"linear_max_kappa",
                      std::isfinite(c.linear_max_kappa) ? json(c.linear_max_kappa) : json(nullptr)},
                     {"linear_quality", quality(c.linear_quality)},
                     {"a", est(c.a)},
                     {"b", est(c.b)},
                     {"quality", quality(c.quality)},
                     {"scatter", std::isfinite(c.scatter) ? json(c.scatter) : json(nullptr)}};
  fs.write_atomic(dir + "/fits.json", out.dump(2) + "\n");
  fs.write_atomic(dir + "/series.csv", series);
}

}  // namespace granflow::workflow
