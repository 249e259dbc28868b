#include "granflow/workflow/aggregate.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "granflow/engine/measure.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"
#include "granflow/geometry/json_reader.hpp"
#include "granflow/geometry/statistics.hpp"
#include "granflow/geometry/units.hpp"
#include "granflow/workflow/steady_document.hpp"

namespace granflow::workflow {
namespace {

double number(const std::string& s, const std::string& where) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size())
    throw InputError(where + ": '" + s + "' is not a number");
  return v;
}

/// Appends ",value" (appending, not "," + string: GCC 12 warns falsely on that, PR 105329).
void cell(std::string& out, double v) {
  out += ',';
  out += exact_text(v);
}

/// Values of one quantity over half periods, for mean and standard error.
struct Series {
  std::vector<double> v;
  MeanSem stats() const { return mean_sem(v); }
};

}  // namespace

std::vector<SampleRow> parse_samples(const std::string& text, const std::string& source) {
  std::vector<SampleRow> rows;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 || line.empty()) continue;  // header
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
    const std::string where = source + ":" + std::to_string(n);
    // 19 columns; 15 in samples of an older granflow, without the contact fabric.
    if (f.size() != 19 && f.size() != 15)
      throw InputError(where + ": expected 19 columns, found " + std::to_string(f.size()));
    SampleRow r;
    r.half = static_cast<std::size_t>(number(f[0], where));
    r.direction = number(f[1], where);
    r.time_index = static_cast<std::size_t>(number(f[2], where));
    r.time = number(f[3], where);
    r.band = f[4] == "band";
    r.bin = static_cast<std::size_t>(number(f[5], where));
    r.y = number(f[6], where);
    double* values[] = {&r.phi, &r.u, &r.P, &r.tau, &r.T, &r.Z, &r.wall_P, &r.wall_tau};
    for (int k = 0; k < 8; ++k) *values[k] = number(f[7 + k], where);
    if (f.size() == 19) {
      r.fabric_xx = number(f[15], where);
      r.fabric_xy = number(f[16], where);
      r.fabric_yy = number(f[17], where);
      r.contacts = static_cast<std::size_t>(number(f[18], where));
    }
    rows.push_back(r);
  }
  return rows;
}

Aggregate aggregate_samples(const std::vector<std::vector<SampleRow>>& chunks, double height,
                            double density) {
  // profile[(time_index, bin)][field] over halves; central per (half key, time_index).
  std::map<std::pair<std::size_t, std::size_t>, std::array<Series, 6>> profile;
  std::map<std::pair<std::size_t, std::size_t>, double> bin_y;
  std::map<std::size_t, double> times;
  struct Central {
    double phi = 0, P = 0, tau = 0, wall_P = 0, wall_tau = 0, fabric = std::nan(""),
           fabric_n = std::nan("");
    std::vector<double> y, u, p_bins;
    std::vector<std::size_t> bins;
  };
  // (chunk, half, time_index): half periods in the order they were run.
  std::map<std::tuple<std::size_t, std::size_t, std::size_t>, Central> central;
  for (std::size_t c = 0; c < chunks.size(); ++c)
    for (const SampleRow& r : chunks[c]) {
      Central& ce = central[{c, r.half, r.time_index}];
      times[r.time_index] = r.time;
      if (r.band) {
        ce.phi = r.phi;
        ce.P = r.P;
        ce.tau = r.tau;
        ce.wall_P = r.wall_P;
        ce.wall_tau = r.wall_tau;
        ce.fabric = r.fabric_shear();
        ce.fabric_n = r.fabric_normal();
        continue;
      }
      ce.y.push_back(r.y);
      ce.u.push_back(r.u);
      ce.p_bins.push_back(r.P);
      ce.bins.push_back(r.bin);
      auto& s = profile[{r.time_index, r.bin}];
      const double fields[] = {r.phi, r.u, r.P, r.tau, r.T, r.Z};
      for (int k = 0; k < 6; ++k) s[k].v.push_back(fields[k]);
      bin_y[{r.time_index, r.bin}] = r.y;
    }
  Aggregate out;
  out.profiles = "time_index,time,bin,y,phi,phi_sem,u,u_sem,P,P_sem,tau,tau_sem,T,T_sem,Z,Z_sem\n";
  for (const auto& [key, s] : profile) {
    out.profiles += std::to_string(key.first);
    cell(out.profiles, times[key.first]);
    out.profiles += ',';
    out.profiles += std::to_string(key.second);
    cell(out.profiles, bin_y[key]);
    for (const Series& f : s) {
      const MeanSem m = f.stats();
      cell(out.profiles, m.mean);
      cell(out.profiles, m.sem);
    }
    out.profiles += "\n";
  }
  // Central band: per half period the band's values and its shear rate (a straight-line fit
  // of u over the bins in |y| <= H/6), then mean and standard error over half periods.
  out.halves =
      "sample,chunk,half,time_index,time,phi_c,P_c,tau_c,gamma_c,wall_P,wall_tau,fabric_c,"
      "fabric_n_c\n";
  // phi, P, tau, gamma, wall_P, wall_tau, the fabric's shear and normal components a_s, a_n
  std::map<std::size_t, std::array<Series, 8>> per_time;
  std::map<std::size_t, std::array<Series, 2>> ratios;  // mu and I per half
  std::set<std::pair<std::size_t, std::size_t>> seen;
  // Per half period, time and bin: u and P (the fit task's kappa and its bootstrap).
  out.half_profiles = "chunk,half,time_index,bin,u,P\n";
  for (const auto& [key, ce] : central) {
    const auto [chunk, half, time_index] = key;
    for (std::size_t b = 0; b < ce.bins.size(); ++b) {
      for (std::size_t v : {chunk, half, time_index}) {
        out.half_profiles += std::to_string(v);
        out.half_profiles += ',';
      }
      out.half_profiles += std::to_string(ce.bins[b]);
      cell(out.half_profiles, ce.u[b]);
      cell(out.half_profiles, ce.p_bins[b]);
      out.half_profiles += '\n';
    }
  }
  for (const auto& [key, ce] : central) {
    const auto [chunk, half, time_index] = key;
    const double gamma = shear_rate_in(ce.y, ce.u, -height / 6.0, height / 6.0);
    // "chunk#half" names the half period; chunk and half are also columns of their own.
    for (const std::string& f :
         {std::to_string(chunk) + "#" + std::to_string(half),
          std::string(",") + std::to_string(chunk), std::string(",") + std::to_string(half),
          std::string(",") + std::to_string(time_index)})
      out.halves += f;
    for (double v : {times[time_index], ce.phi, ce.P, ce.tau, gamma, ce.wall_P, ce.wall_tau,
                     ce.fabric, ce.fabric_n})
      cell(out.halves, v);
    out.halves += '\n';
    auto& s = per_time[time_index];
    const double v[] = {ce.phi,    ce.P,        ce.tau,    gamma,
                        ce.wall_P, ce.wall_tau, ce.fabric, ce.fabric_n};
    for (int k = 0; k < 8; ++k) s[k].v.push_back(v[k]);
    ratios[time_index][0].v.push_back(ce.P > 0 ? ce.tau / ce.P : 0.0);
    ratios[time_index][1].v.push_back(ce.P > 0 ? gamma / std::sqrt(ce.P / density) : 0.0);
    seen.insert({chunk, half});
  }
  out.half_periods = seen.size();
  out.central =
      "time_index,time,phi_c,phi_c_sem,P_c,P_c_sem,tau_c,tau_c_sem,mu_c,mu_c_sem,gamma_c,gamma_c_"
      "sem,I_c,I_c_sem,"
      "wall_P,wall_tau,halves,fabric_c,fabric_c_sem,fabric_n_c,fabric_n_c_sem\n";
  for (const auto& [t, s] : per_time) {
    const MeanSem phi = s[0].stats(), P = s[1].stats(), tau = s[2].stats(), gamma = s[3].stats();
    // mu and I from the means (ratio of means), their errors from the half-period scatter.
    const double mu = P.mean > 0 ? tau.mean / P.mean : 0.0;
    const double I = P.mean > 0 ? gamma.mean / std::sqrt(P.mean / density) : 0.0;
    out.central += std::to_string(t);
    for (double v : {times[t], phi.mean, phi.sem, P.mean, P.sem, tau.mean, tau.sem, mu,
                     ratios[t][0].stats().sem, gamma.mean, gamma.sem, I, ratios[t][1].stats().sem,
                     s[4].stats().mean, s[5].stats().mean})
      cell(out.central, v);
    out.central += ',';
    out.central += std::to_string(s[0].v.size());
    for (const Series& component : {s[6], s[7]}) {
      const MeanSem m = component.stats();
      cell(out.central, m.mean);
      cell(out.central, m.sem);
    }
    out.central += '\n';
  }
  return out;
}

void run_aggregate_task(const nlohmann::json& task, const std::string& dir, FileSystem& fs) {
  const std::string work = task["work"].get<std::string>();
  const nlohmann::json& inputs = task["inputs"];
  const std::string steady_dir = work + "/tasks/" + inputs[0]["dir"].get<std::string>();
  const std::string shear_path = steady_dir + "/shear.json";
  const nlohmann::json steady = nlohmann::json::parse(fs.read(shear_path));
  const Configuration state =
      parse_configuration(fs.read(steady_dir + "/state.gfc"), steady_dir + "/state.gfc");
  std::vector<std::vector<SampleRow>> chunks;
  for (std::size_t k = 1; k < inputs.size(); ++k) {
    const std::string path =
        work + "/tasks/" + inputs[k]["dir"].get<std::string>() + "/samples.csv";
    chunks.push_back(parse_samples(fs.read(path), path));
  }
  AggregateSteady out;
  out.label = task["label"].get<std::string>();
  out.height = steady["cell"]["H"].get<double>();
  out.density = state.density;
  // The steady run's statistics as the typed result, written back in its one JSON form.
  out.steady = steady_shear_result_from_json(JsonReader(steady, shear_path));
  const double height = out.height;
  const Aggregate a = aggregate_samples(chunks, height, state.density);
  // The other convention of phi_G: the flowing disks' area N <a> over L H (the steady
  // task's phi_G counts all disk area between the wall faces, wall caps included).
  double flowing_area = 0.0;
  for (std::size_t i = 0; i < state.particles.size(); ++i)
    if (state.particles.body[i] == Body::kFlowing)
      flowing_area += kPi * state.particles.radius[i] * state.particles.radius[i];
  fs.write_atomic(dir + "/profiles.csv", a.profiles);
  fs.write_atomic(dir + "/central.csv", a.central);
  fs.write_atomic(dir + "/halves.csv", a.halves);
  fs.write_atomic(dir + "/half_profiles.csv", a.half_profiles);
  out.half_periods = a.half_periods;
  out.phi_g_flowing = flowing_area / (state.cell.length * height);
  fs.write_atomic(dir + "/steady.json", to_json(out).dump(2) + "\n");
}

}  // namespace granflow::workflow
