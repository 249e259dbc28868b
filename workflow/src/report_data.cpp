// The report's tidy data: state_points.csv, series.csv, fits.json (report_data.hpp).
#include "granflow/workflow/report_data.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/csv.hpp"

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
struct Axes {
  json prep;  ///< the prepare task's params
  double height = std::nan("");
  json half_period;  ///< the fit's (the study's protocol)
};

const char* kAxisHeader =
    "variant,cell,label,N,L,W,walls,seed,P_e,target_phi_G,kn,kt_ratio,restitution,damping,"
    "friction,tangential_damping,dt_fraction,half_period,H";

std::string axis_cells(const json& fits, const json& sp, const Axes& a) {
  const json& c = a.prep.at("cell");
  const json& m = a.prep.at("material");
  const std::string variant = fits.value("variant", "");
  return text(variant.empty() ? "default" : variant) + "," +
         text(fits.value("cell_name", fits.value("cell", ""))) + "," +
         text(sp.at("label").get<std::string>()) + "," + cell(c.at("N")) + "," + cell(c.at("L")) +
         "," + cell(c.at("W")) + "," + text(c.value("walls", "deposit")) + "," +
         cell(c.value("seed", json())) + "," + cell(a.prep.at("P_e")) + "," +
         cell(a.prep.value("target_phi_G", json())) + "," + cell(m.value("kn", json())) + "," +
         cell(m.value("kt_ratio", json())) + "," + cell(m.value("restitution", json())) + "," +
         text(m.value("damping", "")) + "," + cell(m.value("friction", json())) + "," +
         cell(m.value("tangential_damping", json())) + "," + cell(m.value("dt_fraction", json())) +
         "," + cell(a.half_period) + "," + cell(a.height);
}

/// value and sem of an estimate {value, error}.
std::string pair(const json& e) {
  return cell(e.is_object() ? e.value("value", json()) : json()) + "," +
         cell(e.is_object() ? e.value("error", json()) : json());
}

json param(const json& e, const json& quality) {
  return {{"value", e.is_object() ? e.value("value", json()) : json()},
          {"error", e.is_object() ? e.value("error", json()) : json()},
          {"status", quality.value("status", "")}};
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
                       "tau2_sem,phi_c_asymptote,phi_c_asymptote_sem\n";
  std::string series = std::string(kAxisHeader) +
                       ",time,phi_c,phi_c_sem,mu_c,mu_c_sem,I_c,I_c_sem,delta_mu,delta_mu_sem,"
                       "kappa\n";
  json params = json::array();
  for (const std::string& fdir : fit_dirs) {
    const json fits = json::parse(fs.read(fdir + "/fits.json"));
    const json ftask = task_of(fdir, fs);
    const json& sps = fits.at("state_points");
    std::vector<Axes> axes;
    for (std::size_t k = 0; k < sps.size(); ++k) {
      // fit <- aggregate k <- steady <- prepare
      const std::string agg = input_dir_at(work, fdir, "aggregate", k, fs);
      const std::string steady = input_dir_at(work, agg, "steady", 0, fs);
      const std::string prep = input_dir_at(work, steady, "prepare", 0, fs);
      Axes a;
      a.prep = task_of(prep, fs).at("params");
      a.height = json::parse(fs.read(agg + "/steady.json")).value("H", std::nan(""));
      a.half_period = ftask.at("params").value("half_period", json());
      axes.push_back(a);
      const json& sp = sps[k];
      const bool usable2 = sp.at("tau2").at("quality").value("usable", false);
      points += axis_cells(fits, sp, a) + "," + (sp.value("steady_only", false) ? "1" : "0") + "," +
                (sp.value("in_laws", true) ? "1" : "0") + "," +
                text(sp.value("steady_source", "")) + "," + pair(sp.at("phi_G")) + "," +
                cell(sp.value("phi_G_flowing", json())) + "," + pair(sp.at("I_G")) + "," +
                pair(sp.at("phi_c")) + "," + pair(sp.at("mu_c")) + "," + pair(sp.at("I_c")) + "," +
                cell(sp.at("maximum").value("time", json())) + "," +
                (sp.at("tau1").at("quality").value("usable", false) ? pair(sp.at("tau1").at("tau"))
                                                                    : "nan,nan") +
                "," + (usable2 ? pair(sp.at("tau2").at("tau")) : "nan,nan") + "," +
                (usable2 ? pair(sp.at("tau2").at("asymptote")) : "nan,nan") + "\n";
    }
    // The fit's series: state_point,label,time,phi_c,phi_c_sem,mu_c,mu_c_sem,I_c,I_c_sem,
    // delta_mu,delta_mu_sem,kappa.
    const Table s = parse_csv(fs.read(fdir + "/series.csv"), fdir + "/series.csv");
    const std::vector<std::string> cols = {"time",         "phi_c", "phi_c_sem", "mu_c",
                                           "mu_c_sem",     "I_c",   "I_c_sem",   "delta_mu",
                                           "delta_mu_sem", "kappa"};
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
    const json& st = fits.at("steady");
    const std::string variant = fits.value("variant", "");
    json p = {{"variant", variant.empty() ? "default" : variant},
              {"cell", fits.value("cell_name", fits.value("cell", ""))}};
    const json& mu = st.at("mu_of_I");
    for (const char* k : {"mu1", "mu2", "I0"}) p[k] = param(mu.at(k), mu.at("quality"));
    p["phi_star"] = param(st.at("phi_of_I").at("phi_star"), st.at("phi_of_I").at("quality"));
    p["m"] = param(st.at("phi_of_I").at("m"), st.at("phi_of_I").at("quality"));
    p["phi_star_G"] =
        param(st.at("phi_G_of_I_G").at("phi_star_G"), st.at("phi_G_of_I_G").at("quality"));
    p["m_G"] = param(st.at("phi_G_of_I_G").at("m_G"), st.at("phi_G_of_I_G").at("quality"));
    const json& laws = fits.at("laws");
    for (const auto& [name, key] :
         {std::pair{"tau1_law", "tau1_vs_distance"}, {"tau2_law", "tau2_vs_distance_3_2"}})
      if (laws.contains(key)) {
        p[std::string(name) + "_slope"] = param(laws[key].at("slope"), laws[key].at("quality"));
        p[std::string(name) + "_intercept"] =
            param(laws[key].at("intercept"), laws[key].at("quality"));
      }
    const json& c = fits.at("collapse");
    p["chi_linear_slope"] = param(c.at("linear_slope"), c.at("linear_quality"));
    p["chi_a"] = param(c.at("a"), c.at("quality"));
    p["chi_b"] = param(c.at("b"), c.at("quality"));
    params.push_back(p);
  }
  fs.write_atomic(out_dir + "/state_points.csv", points);
  fs.write_atomic(out_dir + "/series.csv", series);
  fs.write_atomic(out_dir + "/fits.json", json({{"cells", params}}).dump(2) + "\n");
}

}  // namespace granflow::workflow
