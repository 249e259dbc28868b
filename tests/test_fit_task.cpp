// The fit task on synthetic aggregates with known answers (synthetic_relaxation.hpp): six
// state points whose steady values lie on the paper's mu(I), phi(I) and a phi_G(I_G) line,
// whose tau_1 and tau_2 follow linear laws in phi*_G - phi_G and (phi*_G - phi_G)^(3/2), and
// whose first phase has Delta mu = chi kappa with a known slope, written in the aggregate
// task's formats. The fit task must give every answer back within its errors, take the
// steady values from the relaxed plateaus (not from the steady run, made off by several of
// its errors here), and every analysis option of the manifest must change its output.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fake_file_system.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"
#include "granflow/workflow/fit_task.hpp"
#include "granflow/workflow/fits_document.hpp"
#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/manifest.hpp"
#include "granflow/workflow/steady_document.hpp"
#include "synthetic_relaxation.hpp"

using namespace granflow;
using namespace granflow::workflow;
using granflow::test::FakeFileSystem;
using granflow::test::SyntheticPoint;
using json = nlohmann::json;

namespace {

constexpr double kPhiStarG = 0.805, kMG = 0.5;        // phi_G = phi*_G - m_G I_G
constexpr double kTau1At = 0.058, kTau1Slope = 3.35;  // tau_1 = a + b (phi*_G - phi_G)
constexpr double kTau2At = 0.27, kTau2Slope = 130.0;  // tau_2 = a + b (phi*_G - phi_G)^1.5
constexpr double kChi = 0.06;                         // kappa = kChi exp(-t / tau_1)
constexpr double kHalfPeriod = 15.0, kHeight = 18.0;
const std::vector<double> kInertialG = {0.15, 0.05, 0.03, 0.02, 0.01, 0.005};  // first: loose

struct Truth {
  SyntheticPoint s;
  double phi_g = 0.0, i_g = 0.0;
};

Truth truth_of(std::size_t k) {
  Truth t;
  t.i_g = kInertialG[k];
  t.phi_g = kPhiStarG - kMG * t.i_g;
  const double d = kPhiStarG - t.phi_g;
  t.s.pressure = t.s.density / (t.i_g * t.i_g);  // I_G = gamma_w d / sqrt(P / rho), gamma_w = 1
  t.s.inertial = 0.8 * t.i_g;
  t.s.tau1 = k == 0 ? 0.2 : kTau1At + kTau1Slope * d;
  t.s.tau2 = k == 0 ? 1.0 : kTau2At + kTau2Slope * std::pow(d, 1.5);
  return t;
}

constexpr double kFabricSteady = 0.3, kFabricNoise = 0.05;  // a_s: from -0.3 to +0.3

/// A steady.json (steady_document.hpp) of a state point at height kHeight whose central
/// band, global values and phi_G_flowing the caller sets: what the fit task reads besides the
/// profiles y, sigma_xx and P given here; the walls, the central P and tau, the global T and
/// the profiles' errors (which it does not read) zero.
AggregateSteady steady_document(const std::string& label, double density, std::size_t half_periods,
                                const std::vector<double>& y, const std::vector<double>& sigma_xx,
                                const std::vector<double>& p) {
  AggregateSteady d;
  d.label = label;
  d.height = kHeight;
  d.density = density;
  d.half_periods = half_periods;
  d.steady.y = y;
  const std::vector<double> zeros(y.size(), 0.0);
  d.steady.profiles = {{"sigma_xx", sigma_xx, zeros}, {"P", p, zeros}};
  return d;
}

/// Writes the aggregate of state point k under /w/tasks/aggregate-k; with a finite
/// \a tau_fabric its halves carry the band's fabric a_s(t) = c - 2 c exp(-t / tau_F) with
/// correlated noise (an aggregate of a granflow that records the contact fabric), and its
/// normal component a_n(t) = -sqrt(c^2 - a_s(t)^2) without noise at the mean: the major axis
/// turns from +45 to 135 degrees through the vertical at constant anisotropy c, passing 90
/// (a_s = 0) at t = tau_F ln 2.
void write_aggregate(std::size_t k, FakeFileSystem& fs, std::uint64_t seed,
                     double tau_fabric = std::nan("")) {
  const Truth tr = truth_of(k);
  const SyntheticPoint& s = tr.s;
  const auto t = granflow::test::log_sample_times(0.01, kHalfPeriod, 80);
  Rng rng(seed);
  const analysis::CentralCycles c = granflow::test::synthetic_cycles(s, t, 48, rng);
  const std::string dir = "/w/tasks/aggregate-" + std::to_string(k);
  const bool fabric = std::isfinite(tau_fabric);
  std::string halves = std::string("sample,chunk,half,time_index,time,phi_c,P_c,tau_c,gamma_c,") +
                       "wall_P,wall_tau" + (fabric ? ",fabric_n_c,fabric_c\n" : "\n");
  for (std::size_t h = 0; h < c.phi_c.cycles; ++h) {
    const std::vector<double> noise =
        fabric ? granflow::test::correlated_noise(t, 0.2, rng) : std::vector<double>(t.size(), 0.0);
    for (std::size_t j = 0; j < t.size(); ++j) {
      const std::string chunk = std::to_string(h / 12), half = std::to_string(h % 12);
      halves += chunk + "#" + half + "," + chunk + "," + half + "," + std::to_string(j);
      for (double v : {t[j], c.phi_c.at(h, j), c.pressure.at(h, j), c.shear_stress.at(h, j),
                       c.shear_rate.at(h, j), c.wall_pressure.at(h, j), 0.0})
        halves += "," + exact_text(v);
      if (fabric) {
        const double shear = kFabricSteady * (1.0 - 2.0 * std::exp(-t[j] / tau_fabric));
        const double normal =
            -std::sqrt(std::max(0.0, kFabricSteady * kFabricSteady - shear * shear));
        // Half periods in pairs of opposite noise: the mean of a_n is exact.
        halves += "," + exact_text(normal + kFabricNoise * (h % 2 ? -1.0 : 1.0) * noise[j]) + "," +
                  exact_text(shear + kFabricNoise * noise[j]);
      }
      halves += "\n";
    }
  }
  fs.write_atomic(dir + "/halves.csv", halves);
  // Mean profiles: u(y) = gamma_c sinh(q y) / q, so gamma(y) = gamma_c cosh(q y) and, at
  // constant P, kappa = d^2 I'' / I = q^2 at the centre, q^2 = kChi exp(-t / tau_1).
  std::string prof =
      "time_index,time,bin,y,phi,phi_sem,u,u_sem,P,P_sem,tau,tau_sem,T,T_sem,Z,Z_sem\n";
  for (std::size_t j = 0; j < t.size(); ++j) {
    const double q = std::sqrt(kChi * std::exp(-t[j] / s.tau1));
    for (std::size_t b = 0; b < 18; ++b) {
      const double y = -0.5 * kHeight + (static_cast<double>(b) + 0.5) * kHeight / 18.0;
      prof += std::to_string(j) + "," + exact_text(t[j]) + "," + std::to_string(b) + "," +
              exact_text(y) + ",0.8,0," + exact_text(s.shear_rate() * std::sinh(q * y) / q) +
              ",0.001," + exact_text(s.pressure) + ",0,0,0,0,0,0,0\n";
    }
  }
  fs.write_atomic(dir + "/profiles.csv", prof);
  // Every half period's profiles: the mean profiles' u and P in each (no noise: kappa exact).
  std::string half_profiles = "chunk,half,time_index,bin,u,P\n";
  for (std::size_t h = 0; h < c.phi_c.cycles; ++h)
    for (std::size_t j = 0; j < t.size(); ++j) {
      const double q = std::sqrt(kChi * std::exp(-t[j] / s.tau1));
      for (std::size_t b = 0; b < 18; ++b) {
        const double y = -0.5 * kHeight + (static_cast<double>(b) + 0.5) * kHeight / 18.0;
        half_profiles += std::to_string(h / 12) + "," + std::to_string(h % 12) + "," +
                         std::to_string(j) + "," + std::to_string(b) + "," +
                         exact_text(s.shear_rate() * std::sinh(q * y) / q) + "," +
                         exact_text(s.pressure) + "\n";
      }
    }
  fs.write_atomic(dir + "/half_profiles.csv", half_profiles);
  // The steady run before the reversals: off the plateau by several of its errors.
  std::vector<double> y, xx, yy;
  for (std::size_t b = 0; b < 18; ++b) {
    y.push_back(-0.5 * kHeight + (static_cast<double>(b) + 0.5) * kHeight / 18.0);
    xx.push_back(0.9 * s.pressure);
    yy.push_back(s.pressure);
  }
  AggregateSteady steady = steady_document("H1/P_e=" + std::to_string(k), s.density, 48, y, xx, yy);
  steady.phi_g_flowing = tr.phi_g - 0.01;
  steady.steady.central.phi = {s.phi_inf() + 0.003, 5e-4};
  steady.steady.central.mu = {s.mu_inf() + 0.02, 0.004};
  steady.steady.central.I = MeanSem{s.inertial * 1.2, 1e-3};
  steady.steady.global.phi_G = {tr.phi_g, 1e-5};
  steady.steady.global.I_G = MeanSem{tr.i_g * 1.2, 1e-4};
  fs.write_atomic(dir + "/steady.json", to_json(steady).dump());
}

/// The fit task's parameters as the graph derives them from a manifest with \a analysis.
json fit_params(const json& analysis) {
  json m = {{"schema", 1},
            {"study", "synthetic"},
            {"cells", {{{"name", "H1"}, {"N", 800}}}},
            {"state_points", {{"P_e", {1, 2, 3, 4, 5, 6}}}},
            {"protocol", {{"half_period", kHalfPeriod}}},
            {"analysis", analysis}};
  const TaskGraph g = build_graph(parse_manifest(m.dump(), "synthetic.json"));
  for (const Task& t : g.tasks)
    if (t.kind == "fit") return t.params;
  FAIL("no fit task");
  return {};
}

/// Runs the fit task on the synthetic aggregates and returns fits.json.
json run_fits(const json& analysis, FakeFileSystem& fs) {
  json task = {{"kind", "fit"}, {"work", "/w"}, {"params", fit_params(analysis)}};
  task["params"]["cell"] = "H1";
  task["inputs"] = json::array();
  for (std::size_t k = 0; k < kInertialG.size(); ++k)
    task["inputs"].push_back({{"kind", "aggregate"}, {"dir", "aggregate-" + std::to_string(k)}});
  run_fit_task(task, "/w/partial/fit", fs);
  return json::parse(fs.read("/w/partial/fit/fits.json"));
}

FakeFileSystem synthetic_work() {
  FakeFileSystem fs;
  for (std::size_t k = 0; k < kInertialG.size(); ++k) write_aggregate(k, fs, 100 + k);
  return fs;
}

double value(const json& e) { return e["value"].get<double>(); }
double error(const json& e) { return e["error"].get<double>(); }

/// |estimate - truth| within \a n errors.
bool within(const json& e, double truth, double n = 3.0) {
  return e["value"].is_number() && std::abs(value(e) - truth) <= n * error(e);
}

}  // namespace

TEST_CASE("the fit task recovers the known answers of synthetic relaxations", "[fit]") {
  FakeFileSystem fs = synthetic_work();
  const json f = run_fits({{"bootstrap", 100}, {"loose_points_in_mu_fit", true}}, fs);
  const json& sps = f["state_points"];
  REQUIRE(sps.size() == kInertialG.size());
  // The typed document holds all of it: read back and written again, the same document.
  CHECK(to_json(fits_document_from_json(f, "fits.json")) == f);
  for (std::size_t k = 0; k < sps.size(); ++k) {
    const Truth tr = truth_of(k);
    const json& sp = sps[k];
    INFO("state point " << k << ": tau1 " << sp["tau1"]["tau"] << " (truth " << tr.s.tau1
                        << "), tau2 " << sp["tau2"]["tau"] << " (truth " << tr.s.tau2 << ")");
    REQUIRE(sp["tau1"]["quality"]["usable"].get<bool>());
    REQUIRE(sp["tau2"]["quality"]["usable"].get<bool>());
    // The weighted fits carry their chi^2 probability, which passed the shape test.
    CHECK(sp["tau1"]["quality"]["p_value"].get<double>() >= 1e-3);
    CHECK(sp["tau2"]["quality"]["p_value"].get<double>() >= 1e-3);
    // The reported errors of tau are the bootstrap's (the fit's own treat the samples along t
    // as independent and cover far less: test_analysis_central.cpp).
    CHECK(within(sp["tau1"]["tau"], tr.s.tau1));
    CHECK(within(sp["tau2"]["tau"], tr.s.tau2));
    CHECK(error(sp["tau1"]["tau"]) == sp["bootstrap"]["tau1"]["standard_error"].get<double>());
    CHECK(value(sp["tau2"]["tau"]) == sp["bootstrap"]["tau2"]["value"].get<double>());
    CHECK(within(sp["tau2"]["asymptote"], tr.s.phi_inf()));
    // Steady values from the relaxed plateaus, not from the (off) steady run.
    CHECK(sp["steady_source"] == "plateau");
    CHECK(within(sp["phi_c"], tr.s.phi_inf()));
    CHECK(within(sp["mu_c"], tr.s.mu_inf()));
    CHECK(within(sp["I_c"], tr.s.inertial, 4.0));
    CHECK(within(sp["I_G"], tr.i_g, 4.0));
    CHECK(std::abs(value(sp["steady_run"]["phi_c"]) - value(sp["phi_c"])) > 0.002);
    CHECK(sp["phi_G_flowing"].get<double>() == Approx(tr.phi_g - 0.01));
    CHECK(value(sp["I_c_mean_normal_stress"]) == Approx(value(sp["I_c"]) * std::sqrt(1.0 / 0.95)));
    CHECK(sp["in_phi_G_range"].get<bool>() == (k != 0));
    CHECK(sp["in_laws"].get<bool>() == (k != 0));
    // I_c at the maximum: the synthetic I_c is constant. The second phase against the laws:
    // mu_c on mu(I) (Delta mu has died out), phi_c off phi(I) by all of its relaxation
    // (I_c does not move, so phi(I_c) explains none of it).
    CHECK(within(sp["maximum"]["I_c"], tr.s.inertial, 4.0));
    const json& q = sp["second_phase"];
    INFO("second phase " << q);
    const double from = sp["tail_start"].get<double>();
    CHECK(q["from"].get<double>() == from);
    CHECK(q["to"].get<double>() == Approx(from + 2.0 * value(sp["tau2"]["tau"])));
    CHECK(q["samples"].get<std::size_t>() > 3);
    auto d = [&](const char* key) {
      return json{{"value", q[key]["value"]}, {"error", q[key]["standard_error"]}};
    };
    CHECK(within(d("mu"), 0.0));
    CHECK(value(d("mu_first")) < -5.0 * error(d("mu_first")));  // mu_c below mu(I)
    CHECK(value(d("phi")) > 3.0 * error(d("phi")));
    CHECK(within(d("phi"), value(d("phi_relaxation"))));
    // Against chi(kappa): here Delta mu = (D / kChi) kappa at every time, the non-local law
    // holds in the second phase too, so the departure from it vanishes within its errors;
    // kappa over the window is the mean of kChi exp(-t / tau_1) over its samples (the
    // sinh profile's local fits and quartic fit to a few per cent).
    const json& n = q["nonlocal"];
    const auto t = granflow::test::log_sample_times(0.01, kHalfPeriod, 80);
    double kappa = 0.0, samples = 0.0;
    for (double v : t)
      if (v >= q["from"].get<double>() && v < q["to"].get<double>()) {
        kappa += kChi * std::exp(-v / tr.s.tau1);
        samples += 1.0;
      }
    CHECK(n["kappa"]["value"].get<double>() == Approx(kappa / samples).epsilon(0.05));
    CHECK(n["kappa_ratio"]["value"].get<double>() < 0.2);
    const double departure = n["departure"]["value"].get<double>();
    CHECK(std::abs(departure) <= 3.0 * n["departure_error"].get<double>());  // six points
    CHECK(n["skipped_samples"].get<std::size_t>() == 0);  // I(0) resolved in every window
    // The first phase lies on the chi fitted to all of them.
    CHECK(std::abs(n["first_departure"]["value"].get<double>()) <=
          3.0 * n["first_departure"]["standard_error"].get<double>());
  }
  CHECK(sps[0]["not_in_laws"].get<std::string>().find("fit range") != std::string::npos);
  const json& st = f["steady"];
  CHECK(within(st["mu_of_I"]["mu1"], 0.277));
  CHECK(within(st["mu_of_I"]["mu2"], 0.85));
  CHECK(within(st["mu_of_I"]["I0"], 0.364));
  CHECK(within(st["phi_of_I"]["phi_star"], 0.813));
  CHECK(within(st["phi_of_I"]["m"], 0.28));
  CHECK(within(st["phi_G_of_I_G"]["phi_star_G"], kPhiStarG));
  CHECK(within(st["phi_G_of_I_G"]["m_G"], kMG));
  // With P the mean normal stress (sigma_xx = 0.9 sigma_yy here) I_c grows by sqrt(1/0.95).
  CHECK(value(st["phi_of_I_mean_normal_stress"]["m"]) ==
        Approx(value(st["phi_of_I"]["m"]) * std::sqrt(0.95)).epsilon(1e-4));
  const json& laws = f["laws"];
  CHECK(within(laws["tau1_vs_distance"]["slope"], kTau1Slope));
  CHECK(within(laws["tau1_vs_distance"]["intercept"], kTau1At));
  CHECK(within(laws["tau2_vs_distance_3_2"]["slope"], kTau2Slope));
  CHECK(within(laws["tau2_vs_distance_3_2"]["intercept"], kTau2At));
  // The first phase: Delta mu = D exp(-t / tau_1) = (D / kChi) kappa.
  const double slope = SyntheticPoint{}.delta0 / kChi;
  CHECK(value(f["collapse"]["linear_slope"]) == Approx(slope).epsilon(0.1));
  // fig. 4c's points are the collapse fit's, first phase only.
  const std::string collapse = fs.read("/w/partial/fit/collapse.csv");
  CHECK(static_cast<std::size_t>(std::count(collapse.begin(), collapse.end(), '\n')) ==
        1 + f["collapse"]["points"].get<std::size_t>());
  // a and b bootstrapped over half periods: the same estimator on all of them gives the fit.
  const json& cb = f["collapse"]["bootstrap"];
  INFO(cb);
  CHECK(cb["quality"]["usable"] == true);
  CHECK(cb["a"].get<double>() == value(f["collapse"]["a"]));
  CHECK(cb["b"].get<double>() == value(f["collapse"]["b"]));
  CHECK(cb["resamples"].get<std::size_t>() + cb["failed"].get<std::size_t>() == 100);
  CHECK(cb["a_error"].get<double>() > 0.0);
}

TEST_CASE("every analysis option of the manifest changes the fit task's output", "[fit]") {
  FakeFileSystem fs = synthetic_work();
  const json base = {{"bootstrap", 40}};
  const json ref = run_fits(base, fs);
  auto with = [&](const char* key, const json& v) {
    json a = base;
    a[key] = v;
    return run_fits(a, fs);
  };
  auto sp = [](const json& f, std::size_t k, const char* a, const char* b) {
    return f["state_points"][k][a][b];
  };
  // bootstrap: the number of resamples.
  CHECK(with("bootstrap", 20)["state_points"][3]["bootstrap"]["tau2"]["resamples"] == 20);
  CHECK(with("bootstrap", 0)["state_points"][3].count("bootstrap") == 0);
  const json b20 = with("bootstrap", 20)["collapse"]["bootstrap"];  // the collapse's too
  CHECK(b20["resamples"].get<std::size_t>() + b20["failed"].get<std::size_t>() == 20);
  CHECK(with("bootstrap", 0)["collapse"].count("bootstrap") == 0);
  // ... and kappa's error per sample (series.csv kappa_sem: NaN without a bootstrap).
  auto last_column = [&](const std::string& csv) {  // of the first row
    const std::size_t begin = csv.find('\n') + 1, end = csv.find('\n', begin);
    const std::string row = csv.substr(begin, end - begin);
    return row.substr(row.rfind(',') + 1);
  };
  CHECK(last_column(fs.read("/w/partial/fit/series.csv")) == "nan");
  with("bootstrap", 20);
  CHECK(last_column(fs.read("/w/partial/fit/series.csv")) != "nan");
  // tail_delay: where the tail fit starts, and so tau_2.
  const json early = with("tail_delay", 1.0);
  CHECK(early["state_points"][3]["tail_start"] != ref["state_points"][3]["tail_start"]);
  CHECK(sp(early, 3, "tau2", "tau") != sp(ref, 3, "tau2", "tau"));
  // second_phase_window: the window of the second phase's departures from the laws.
  const json longer = with("second_phase_window", 4.0);
  CHECK(longer["state_points"][3]["second_phase"]["to"] >
        ref["state_points"][3]["second_phase"]["to"]);
  CHECK(sp(longer, 3, "second_phase", "phi")["value"] !=
        sp(ref, 3, "second_phase", "phi")["value"]);
  CHECK(sp(longer, 3, "second_phase", "mu_first") == sp(ref, 3, "second_phase", "mu_first"));
  // ... and of kappa against chi(kappa) there (the first phase's kappa stays).
  auto nonlocal = [](const json& f, const char* key) {
    return f["state_points"][3]["second_phase"]["nonlocal"][key]["value"];
  };
  CHECK(nonlocal(longer, "kappa") != nonlocal(ref, "kappa"));
  CHECK(nonlocal(longer, "kappa_first") == nonlocal(ref, "kappa_first"));
  // A window longer than the time to the plateau ends where the plateau starts.
  const json capped = with("second_phase_window", 50.0);
  CHECK(capped["state_points"][3]["second_phase"]["to"] ==
        capped["state_points"][3]["plateau"]["from"]);
  // An unrelaxed plateau is no steady reference: no second phase.
  CHECK(with("plateau_min_tau2", 20.0)["state_points"][3].count("second_phase") == 0);
  // tail_asymptote: tau_2 towards the plateau, whose error enters tau_2's.
  const json plateau = with("tail_asymptote", "plateau");
  CHECK(sp(plateau, 3, "tau2", "asymptote")["value"] == sp(ref, 3, "phi_c", "value"));
  CHECK(sp(plateau, 3, "tau2", "tau") != sp(ref, 3, "tau2", "tau"));
  // kappa_band: kappa of a cosh profile depends on the band of the quartic fit.
  const json band = with("kappa_band", 6.0);
  CHECK(band["collapse"]["linear_slope"] != ref["collapse"]["linear_slope"]);
  CHECK(nonlocal(band, "kappa") != nonlocal(ref, "kappa"));
  // plateau_from and steady_values: the steady values.
  CHECK(sp(with("plateau_from", 0.9), 3, "phi_c", "value") != sp(ref, 3, "phi_c", "value"));
  // plateau_min_tau2: a plateau that starts too few tau_2 after the reversal is not used.
  const json strict = with("plateau_min_tau2", 20.0);
  CHECK(strict["state_points"][3]["steady_source"] == "steady_run");
  CHECK(strict["state_points"][3]["plateau"]["relaxed"] == false);
  CHECK(strict["state_points"][5]["steady_source"] == "plateau");
  const json run = with("steady_values", "steady_run");
  CHECK(run["state_points"][3]["steady_source"] == "steady_run");
  CHECK(sp(run, 3, "phi_c", "value") == sp(run, 3, "steady_run", "phi_c")["value"]);
  // phi_G_range: which state points enter phi(I) and the tau laws.
  const json narrow = with("phi_G_range", {0.79, 0.809});
  CHECK(narrow["steady"]["phi_of_I"]["quality"]["points"] == 4);
  CHECK(ref["steady"]["phi_of_I"]["quality"]["points"] == 5);
  CHECK(narrow["state_points"][1]["in_laws"] == false);
  // loose_points_in_mu_fit: the loose state point enters mu(I).
  CHECK(ref["steady"]["mu_of_I"]["quality"]["points"] == 5);
  CHECK(with("loose_points_in_mu_fit", true)["steady"]["mu_of_I"]["quality"]["points"] == 6);
}

TEST_CASE("a bad phi_G range is refused naming the key", "[fit][manifest]") {
  const json m = {{"schema", 1},
                  {"study", "s"},
                  {"cells", {{{"name", "H1"}, {"N", 800}}}},
                  {"state_points", {{"P_e", {100}}}},
                  {"analysis", {{"phi_G_range", {0.8, 0.78}}}}};
  CHECK_THROWS_WITH(parse_manifest(m.dump(), "m.json"),
                    Catch::Contains("/analysis/phi_G_range") && Catch::Contains("low < high"));
  json bad = m;
  bad["analysis"] = {{"tail_asymptote", "steady"}};
  CHECK_THROWS_WITH(parse_manifest(bad.dump(), "m.json"),
                    Catch::Contains("/analysis/tail_asymptote") && Catch::Contains("fit|plateau"));
}

TEST_CASE("a state point at or beyond the fitted phi*_G enters neither tau law", "[fit]") {
  // The densest synthetic point's phi_G moved past phi*_G (a dense-end target can land there,
  // phi*_G being extrapolated to I_G -> 0): it has no distance to phi*_G. Both laws leave it
  // out with the reason, and the tau_2 law, whose (phi*_G - phi_G)^(3/2) is undefined there,
  // is still fitted over the other points (before: the whole law failed, and the tau_1 law
  // took a negative distance).
  FakeFileSystem fs = synthetic_work();
  const json analysis = {{"bootstrap", 0}, {"phi_G_range", {0.767, 0.82}}};
  const json before = run_fits(analysis, fs);
  const std::string path = "/w/tasks/aggregate-5/steady.json";
  AggregateSteady d = aggregate_steady_from_json(json::parse(fs.read(path)), path);
  d.steady.global.phi_G = {0.815, 1e-5};  // in the phi_G range: only phi*_G leaves it out
  fs.write_atomic(path, to_json(d).dump());
  const json f = run_fits(analysis, fs);
  const double phi_star_g = value(f["steady"]["phi_G_of_I_G"]["phi_star_G"]);
  REQUIRE(phi_star_g < 0.815);  // the line takes it up in part
  const json& sp = f["state_points"][5];
  CHECK(sp["in_laws"] == false);
  INFO(sp["not_in_laws"]);
  CHECK(sp["not_in_laws"].get<std::string>().find("beyond phi*_G") != std::string::npos);
  CHECK(sp["tau2"]["quality"]["usable"] == true);  // its own fits stay
  for (const char* law : {"tau1_vs_distance", "tau2_vs_distance_3_2"}) {
    INFO(law);
    const json& l = f["laws"][law];
    CHECK(l["quality"]["usable"] == true);
    CHECK(l["quality"]["points"].get<int>() ==
          before["laws"][law]["quality"]["points"].get<int>() - 1);
  }
}

TEST_CASE("steady-only state points enter the steady laws, not the tau laws", "[fit]") {
  // Two more points, exactly on the synthetic truth (SyntheticPoint's phi* and m, the
  // paper's mu(I), phi_G = kPhiStarG - kMG I_G), with no half periods: an aggregate of a
  // steady-only state point.
  FakeFileSystem fs = synthetic_work();
  const SyntheticPoint law;
  json task = {{"kind", "fit"}, {"work", "/w"}, {"params", fit_params({{"bootstrap", 0}})}};
  task["inputs"] = json::array();
  for (std::size_t k = 0; k < kInertialG.size(); ++k)
    task["inputs"].push_back({{"kind", "aggregate"}, {"dir", "aggregate-" + std::to_string(k)}});
  run_fit_task(task, "/w/partial/fit", fs);
  const json without = json::parse(fs.read("/w/partial/fit/fits.json"));
  for (double i_g : {0.004, 0.008}) {
    const double i_c = 0.8 * i_g, phi_g = kPhiStarG - kMG * i_g;
    const std::string dir = "/w/tasks/steady-" + exact_text(i_g);
    fs.write_atomic(dir + "/halves.csv",
                    "sample,chunk,half,time_index,time,phi_c,P_c,tau_c,gamma_c,wall_P,wall_tau\n");
    fs.write_atomic(
        dir + "/profiles.csv",
        "time_index,time,bin,y,phi,phi_sem,u,u_sem,P,P_sem,tau,tau_sem,T,T_sem,Z,Z_sem\n");
    fs.write_atomic(dir + "/half_profiles.csv", "chunk,half,time_index,bin,u,P\n");
    AggregateSteady steady =
        steady_document("H1/P_e=steady" + exact_text(i_g), law.density, 0, {0.0}, {0.9}, {1.0});
    steady.phi_g_flowing = phi_g - 0.01;
    steady.steady.central.phi = {law.phi_star - law.m * i_c, 2e-4};
    steady.steady.central.mu = {analysis::mu_of_i(analysis::kPaperMuOfI, i_c), 0.002};
    steady.steady.central.I = MeanSem{i_c, 1e-5};
    steady.steady.global.phi_G = {phi_g, 1e-5};
    steady.steady.global.I_G = MeanSem{i_g, 1e-5};
    fs.write_atomic(dir + "/steady.json", to_json(steady).dump());
    task["inputs"].push_back({{"kind", "aggregate"}, {"dir", "steady-" + exact_text(i_g)}});
  }
  run_fit_task(task, "/w/partial/fit", fs);
  const json with = json::parse(fs.read("/w/partial/fit/fits.json"));
  REQUIRE(with["state_points"].size() == kInertialG.size() + 2);
  CHECK(to_json(fits_document_from_json(with, "fits.json")) == with);  // steady-only entries
  for (std::size_t k = kInertialG.size(); k < kInertialG.size() + 2; ++k) {
    const json& sp = with["state_points"][k];
    CHECK(sp["steady_only"] == true);
    CHECK(sp["in_laws"] == false);
    CHECK(sp["steady_source"] == "steady_run");
    CHECK(sp["tau2"]["quality"]["usable"] == false);
    CHECK(sp["in_phi_G_range"] == true);
  }
  // Two more points in each steady law, none in the tau laws; the laws stay on the truth.
  const json &a = without["steady"], &b = with["steady"];
  CHECK(b["phi_of_I"]["quality"]["points"] == a["phi_of_I"]["quality"]["points"].get<int>() + 2);
  CHECK(b["mu_of_I"]["quality"]["points"] == a["mu_of_I"]["quality"]["points"].get<int>() + 2);
  CHECK(b["phi_G_of_I_G"]["quality"]["points"] ==
        a["phi_G_of_I_G"]["quality"]["points"].get<int>() + 2);
  CHECK(with["laws"]["tau2_vs_distance_3_2"]["quality"]["points"] ==
        without["laws"]["tau2_vs_distance_3_2"]["quality"]["points"]);
  CHECK(within(b["phi_of_I"]["phi_star"], law.phi_star));
  CHECK(within(b["phi_G_of_I_G"]["phi_star_G"], kPhiStarG));
  CHECK(error(b["phi_G_of_I_G"]["phi_star_G"]) < error(a["phi_G_of_I_G"]["phi_star_G"]));
  // The series has no rows for them.
  CHECK(fs.read("/w/partial/fit/series.csv").find("steady0.004") == std::string::npos);
}

TEST_CASE("the fabric's relaxation time: recovered from synthetic half periods, absent without",
          "[fit][fabric]") {
  // Each state point's band fabric relaxes from -c to +c with a known tau_F (here 0.3, 0.6,
  // ... and noise correlated over 0.2), written as an aggregate that records the fabric.
  FakeFileSystem fs;
  for (std::size_t k = 0; k < kInertialG.size(); ++k)
    write_aggregate(k, fs, 100 + k, 0.3 * static_cast<double>(k + 1));
  const json f = run_fits({{"bootstrap", 100}}, fs);
  CHECK(to_json(fits_document_from_json(f, "fits.json")) == f);
  const std::string csv = fs.read("/w/partial/fit/fabric.csv");
  CHECK(csv.rfind("state_point,label,time,fabric_c,fabric_c_sem,anisotropy,direction\n", 0) == 0);
  for (std::size_t k = 0; k < kInertialG.size(); ++k) {
    const json& fab = f["state_points"][k]["fabric"];
    INFO("state point " << k << ": " << fab.dump());
    REQUIRE(fab["quality"]["usable"].get<bool>());
    CHECK(fab["error_source"] == "bootstrap");
    CHECK(within(fab["tau"], 0.3 * static_cast<double>(k + 1)));
    CHECK(within(fab["asymptote"], kFabricSteady));
    CHECK(fab["first"].get<double>() < 0.0);  // still the old orientation
    // The principal axes: the turn through the vertical at tau_F ln 2, the relaxed axis at
    // -45 degrees, the anisotropy c throughout (up to the noise of a_s).
    const json& o = fab["orientation"];
    const double tau_f = 0.3 * static_cast<double>(k + 1);
    CHECK(o["relaxed_direction"].get<double>() == Approx(-45.0).margin(3.0));
    CHECK(o["relaxed_anisotropy"].get<double>() == Approx(kFabricSteady).epsilon(0.05));
    // At the first sample (t = 0.01) the axis has turned by what a_s and a_n say already:
    // theta = atan2(-a_s, a_n) / 2 (the closed form of a 2x2 fabric's major axis).
    const double s0 = kFabricSteady * (1.0 - 2.0 * std::exp(-0.01 / tau_f));
    const double n0 = -std::sqrt(kFabricSteady * kFabricSteady - s0 * s0);
    CHECK(o["first_direction"].get<double>() ==
          Approx(std::atan2(-s0, n0) / 2.0 * 180.0 / 3.14159265358979323846).margin(3.0));
    const json& turn = o["bootstrap"]["half_turn_time"];
    CHECK(within({{"value", turn["value"]}, {"error", turn["standard_error"]}},
                 tau_f * std::log(2.0), 4.0));
    CHECK(o["half_turn_normal"].get<double>() < -0.5 * kFabricSteady);  // vertical
  }
  // An aggregate without every half period's profiles (before aggregate revision 5): the
  // error says so.
  FakeFileSystem older = synthetic_work();
  older.remove_all("/w/tasks/aggregate-2/half_profiles.csv");
  CHECK_THROWS_WITH(run_fits({{"bootstrap", 0}}, older),
                    Catch::Contains("aggregate-2/half_profiles.csv is missing: the aggregate "
                                    "was made by a granflow before aggregate revision 5"));
  // Without the column (an aggregate of an older granflow): no fabric, an empty table.
  FakeFileSystem old = synthetic_work();
  const json g = run_fits({{"bootstrap", 0}}, old);
  for (const json& sp : g["state_points"]) CHECK_FALSE(sp.contains("fabric"));
  CHECK(old.read("/w/partial/fit/fabric.csv") ==
        "state_point,label,time,fabric_c,fabric_c_sem,anisotropy,direction\n");
  // The column of a new aggregate over samples of an older granflow: all NaN, no fabric
  // either (and one NaN among numbers, chunks of both kinds, the same).
  for (bool all : {true, false}) {
    FakeFileSystem mixed;
    for (std::size_t k = 0; k < kInertialG.size(); ++k) {
      write_aggregate(k, mixed, 100 + k, 0.5);
      const std::string path = "/w/tasks/aggregate-" + std::to_string(k) + "/halves.csv";
      std::string h = mixed.read(path);
      for (std::size_t at = h.find('\n'), n = 0; at != std::string::npos && at + 1 < h.size();
           at = h.find('\n', at + 1), ++n) {
        if (!all && n != 7) continue;
        const std::size_t end = h.find('\n', at + 1), comma = h.rfind(',', end);
        h.replace(comma + 1, end - comma - 1, "nan");
      }
      mixed.write_atomic(path, h);
    }
    const json m = run_fits({{"bootstrap", 0}}, mixed);
    for (const json& sp : m["state_points"]) CHECK_FALSE(sp.contains("fabric"));
  }
}

TEST_CASE("steady.json as a type: the smoke study's documents read back byte for byte",
          "[fit][aggregate]") {
  // The report fixture's steady.json are the smoke study's aggregate documents.
  FakeFileSystem disk;
  for (const char* dir : {"aggregate-S_P_e_20-7bbe3d500ad3", "aggregate-S_P_e_60-dce44624737d",
                          "aggregate-S_P_e_180-303f43a56338"}) {
    const std::string file =
        GRANFLOW_SOURCE_DIR "/tests/data/report/study/tasks/" + std::string(dir) + "/steady.json";
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    disk.write_atomic("/a/steady.json", text.str());
    const AggregateSteady s = read_aggregate_steady(disk, "/a/steady.json");
    CHECK(to_json(s).dump(2) + "\n" == text.str());  // what the aggregate task writes
    CHECK(s.label.rfind("S/P_e=", 0) == 0);
    CHECK(s.half_periods == 8);
    CHECK(s.steady.central.I.has_value());
    CHECK(s.steady.global.I_G.has_value());
    CHECK(s.steady.profile("sigma_xx").mean.size() == s.steady.y.size());
  }
  const json good = json::parse(disk.read("/a/steady.json"));
  auto refusal = [&](const json& j) {
    try {
      aggregate_steady_from_json(j, "a/steady.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  json j = good;
  j["steady"]["central"].erase("mu");
  CHECK(refusal(j) == "a/steady.json: /steady/central/mu is missing");
  j = good;
  j["profiles"]["P"].erase("sem");
  CHECK(refusal(j) == "a/steady.json: /profiles/P/sem is missing");
  j = good;
  j.erase("H");
  CHECK(refusal(j) == "a/steady.json: /H is missing");
  j = good;
  j["half_periods"] = 1.5;
  CHECK(refusal(j) == "a/steady.json: /half_periods is not a count (an integer >= 0)");
  // A document from before phi_G_flowing was written reads it as NaN (not measured).
  j = good;
  j.erase("phi_G_flowing");
  CHECK(std::isnan(aggregate_steady_from_json(j, "old").phi_g_flowing));
  // The fit task needs what the type keeps optional: refused naming the file and the key.
  FakeFileSystem fs = synthetic_work();
  json task = {{"kind", "fit"}, {"work", "/w"}, {"params", fit_params({{"bootstrap", 0}})}};
  task["inputs"] = json::array();
  for (std::size_t k = 0; k < kInertialG.size(); ++k)
    task["inputs"].push_back({{"kind", "aggregate"}, {"dir", "aggregate-" + std::to_string(k)}});
  json without_i = json::parse(fs.read("/w/tasks/aggregate-2/steady.json"));
  without_i["steady"]["central"].erase("I");
  fs.write_atomic("/w/tasks/aggregate-2/steady.json", without_i.dump());
  CHECK_THROWS_WITH(run_fit_task(task, "/w/partial/fit", fs),
                    "/w/tasks/aggregate-2/steady.json: /steady/central/I is missing");
}
