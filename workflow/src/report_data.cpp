// The report's tidy data: state_points.csv, series.csv, fits.json (report_data.hpp).
#include "granflow/workflow/report_data.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/csv.hpp"
#include "granflow/workflow/fits_document.hpp"
#include "granflow/workflow/steady_document.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

/// A number as CSV: shortest exact form; NaN (also a missing or null value) as "nan".
std::string cell(const json& v) {
  if (v.is_number_integer()) return v.dump();  // seeds: every digit
  if (!v.is_number()) return "nan";
  const double x = v.get<double>();
  return std::isfinite(x) ? exact_number(x) : "nan";
}

/// A number of a fit document as CSV: NaN (not fitted) as "nan".
std::string cell(double x) { return std::isfinite(x) ? exact_number(x) : "nan"; }

/// A text field: quoted only when it must be (RFC 4180).
std::string text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

json task_of(const std::string& dir, const FileSystem& fs) {
  return json::parse(fs.read(dir + "/task.json"));
}

/// The axes of one state point, from its preparation's parameters.
struct Axes {  // NOLINT(bugprone-exception-escape): json's noexcept move
  json prep;   ///< the prepare task's params
  double height = std::nan("");
  json half_period;  ///< the fit's (the study's protocol)
};

const char* kAxisHeader =
    "variant,cell,label,N,L,W,walls,seed,P_e,target_phi_G,kn,kt_ratio,restitution,damping,"
    "friction,tangential_damping,dt_fraction,half_period,H";

std::string axis_cells(const FitsDocument& fits, const StatePointFit& sp, const Axes& a) {
  const json& c = a.prep.at("cell");
  const json& m = a.prep.at("material");
  return text(fits.variant_name()) + "," + text(fits.manifest_cell()) + "," + text(sp.label) + "," +
         cell(c.at("N")) + "," + cell(c.at("L")) + "," + cell(c.at("W")) + "," +
         text(c.value("walls", "deposit")) + "," + cell(c.value("seed", json())) + "," +
         cell(a.prep.at("P_e")) + "," + cell(a.prep.value("target_phi_G", json())) + "," +
         cell(m.value("kn", json())) + "," + cell(m.value("kt_ratio", json())) + "," +
         cell(m.value("restitution", json())) + "," + text(m.value("damping", "")) + "," +
         cell(m.value("friction", json())) + "," + cell(m.value("tangential_damping", json())) +
         "," + cell(m.value("dt_fraction", json())) + "," + cell(a.half_period) + "," +
         cell(a.height);
}

/// value and sem of an estimate.
std::string pair(const analysis::Estimate& e) { return cell(e.value) + "," + cell(e.error); }

/// A fitted parameter with its fit's status, for data/fits.json.
json param(const analysis::Estimate& e, const analysis::FitQuality& quality) {
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"value", number(e.value)},
          {"error", number(e.error)},
          {"status", analysis::to_string(quality.status)}};
}

}  // namespace

std::string input_dir_at(const std::string& work, const std::string& dir, const std::string& kind,
                         std::size_t index, const FileSystem& fs) {
  const json t = task_of(dir, fs);
  std::size_t k = 0;
  for (const json& in : t.at("inputs"))
    if (in.at("kind") == kind && k++ == index)
      return work + "/tasks/" + in["dir"].get<std::string>();
  throw RunError(dir + ": the task has no " + kind + " input " + std::to_string(index));
}

void write_tidy_data(const std::vector<std::string>& fit_dirs, const std::string& work,
                     const std::string& out_dir, FileSystem& fs) {
  std::string points = std::string(kAxisHeader) +
                       ",steady_only,in_laws,steady_source,phi_G,phi_G_sem,phi_G_flowing,I_G,I_G_"
                       "sem,phi_c,phi_c_sem,mu_c,mu_c_sem,I_c,I_c_sem,t_max,tau1,tau1_sem,tau2,"
                       "tau2_sem,phi_c_asymptote,phi_c_asymptote_sem,I_c_at_max,I_c_at_max_sem,"
                       "mu_departure_first,mu_departure_first_sem,mu_departure_second,"
                       "mu_departure_second_sem,phi_departure_second,phi_departure_second_sem,"
                       "phi_relaxation_second,phi_relaxation_second_sem,mu_change_second,"
                       "mu_change_second_sem,kappa_second,kappa_second_sem,"
                       "delta_mu_change_second,delta_mu_change_second_sem,"
                       "chi_departure_second,chi_departure_second_sem\n";
  std::string series = std::string(kAxisHeader) +
                       ",time,phi_c,phi_c_sem,mu_c,mu_c_sem,I_c,I_c_sem,delta_mu,delta_mu_sem,"
                       "kappa,kappa_sem\n";
  json params = json::array();
  for (const std::string& fdir : fit_dirs) {
    const FitsDocument fits = read_fits_document(fs, fdir + "/fits.json");
    const json ftask = task_of(fdir, fs);
    const std::vector<StatePointFit>& sps = fits.state_points;
    std::vector<Axes> axes;
    for (std::size_t k = 0; k < sps.size(); ++k) {
      // fit <- aggregate k <- steady <- prepare
      const std::string agg = input_dir_at(work, fdir, "aggregate", k, fs);
      const std::string steady = input_dir_at(work, agg, "steady", 0, fs);
      const std::string prep = input_dir_at(work, steady, "prepare", 0, fs);
      Axes a;
      a.prep = task_of(prep, fs).at("params");
      a.height = read_aggregate_steady(fs, agg + "/steady.json").height;
      a.half_period = ftask.at("params").value("half_period", json());
      axes.push_back(a);
      const StatePointFit& sp = sps[k];
      const bool usable1 = sp.tau1.fit.quality.usable(), usable2 = sp.tau2.fit.quality.usable();
      points += axis_cells(fits, sp, a) + "," + (sp.steady_only ? "1" : "0") + "," +
                (sp.in_laws ? "1" : "0") + "," + text(sp.steady_source) + "," + pair(sp.phi_g) +
                "," + cell(sp.phi_g_flowing) + "," + pair(sp.i_g) + "," + pair(sp.phi_c) + "," +
                pair(sp.mu_c) + "," + pair(sp.i_c) + "," + cell(sp.maximum.time) + "," +
                (usable1 ? pair(sp.tau1.fit.tau) : "nan,nan") + "," +
                (usable2 ? pair(sp.tau2.fit.tau) : "nan,nan") + "," +
                (usable2 ? pair(sp.tau2.fit.offset) : "nan,nan") + "," + pair(sp.i_c_at_maximum);
      for (auto member :
           {&analysis::LawDepartures::mu_first, &analysis::LawDepartures::mu_second,
            &analysis::LawDepartures::phi_second, &analysis::LawDepartures::phi_relaxation,
            &analysis::LawDepartures::mu_relaxation}) {
        const analysis::BootstrapEstimate* b =
            sp.second_phase ? &(sp.second_phase->departures.*member) : nullptr;
        points += "," + (b ? pair({b->value, b->standard_error}) : std::string("nan,nan"));
      }
      // The second phase against chi(kappa); the departure's error includes chi's.
      const std::optional<analysis::SecondPhaseNonlocality>* n =
          sp.second_phase ? &sp.second_phase->nonlocal : nullptr;
      if (n && *n) {
        const analysis::SecondPhaseNonlocality& v = **n;
        points += "," + pair({v.kappa_second.value, v.kappa_second.standard_error}) + "," +
                  pair({v.delta_mu_change.value, v.delta_mu_change.standard_error}) + "," +
                  pair({v.departure.value, v.departure_error});
      } else {
        points += ",nan,nan,nan,nan,nan,nan";
      }
      points += "\n";
    }
    // The fit's series: state_point,label,time,phi_c,phi_c_sem,mu_c,mu_c_sem,I_c,I_c_sem,
    // delta_mu,delta_mu_sem,kappa,kappa_sem.
    const Table s = parse_csv(fs.read(fdir + "/series.csv"), fdir + "/series.csv");
    const std::vector<std::string> cols = {"time",         "phi_c", "phi_c_sem", "mu_c",
                                           "mu_c_sem",     "I_c",   "I_c_sem",   "delta_mu",
                                           "delta_mu_sem", "kappa", "kappa_sem"};
    std::vector<std::vector<double>> values;
    for (const std::string& c : cols) values.push_back(s.numbers(c));
    const std::vector<double> point = s.numbers("state_point");
    for (std::size_t r = 0; r < point.size(); ++r) {
      const auto k = static_cast<std::size_t>(point[r]);
      if (k >= axes.size()) throw InputError(fdir + "/series.csv: state point out of range");
      series += axis_cells(fits, sps[k], axes[k]);
      for (const auto& v : values) series += "," + cell(v[r]);
      series += "\n";
    }
    const SteadyLaws& st = fits.steady;
    json p = {{"variant", fits.variant_name()}, {"cell", fits.manifest_cell()}};
    p["mu1"] = param(st.mu_of_i.mu1, st.mu_of_i.quality);
    p["mu2"] = param(st.mu_of_i.mu2, st.mu_of_i.quality);
    p["I0"] = param(st.mu_of_i.i0, st.mu_of_i.quality);
    p["phi_star"] = param(st.phi_of_i.phi_max, st.phi_of_i.quality);
    p["m"] = param(st.phi_of_i.slope_m, st.phi_of_i.quality);
    p["phi_star_G"] = param(st.phi_g_of_i_g.phi_max, st.phi_g_of_i_g.quality);
    p["m_G"] = param(st.phi_g_of_i_g.slope_m, st.phi_g_of_i_g.quality);
    if (fits.laws.fitted)
      for (const auto& [name, l] : {std::pair<std::string, const analysis::LineFit*>{
                                        "tau1_law", &fits.laws.tau1_vs_distance},
                                    {"tau2_law", &fits.laws.tau2_vs_distance_3_2}}) {
        p[name + "_slope"] = param(l->slope, l->quality);
        p[name + "_intercept"] = param(l->intercept, l->quality);
      }
    const analysis::NonlocalCollapse& c = fits.collapse.fit;
    p["chi_linear_slope"] = param(c.linear_slope, c.linear_quality);
    p["chi_a"] = param(c.a, c.quality);
    p["chi_b"] = param(c.b, c.quality);
    params.push_back(p);
  }
  fs.write_atomic(out_dir + "/state_points.csv", points);
  fs.write_atomic(out_dir + "/series.csv", series);
  fs.write_atomic(out_dir + "/fits.json", json({{"cells", params}}).dump(2) + "\n");
}

}  // namespace granflow::workflow
