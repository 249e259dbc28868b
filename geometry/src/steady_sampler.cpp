#include "granflow/geometry/steady_sampler.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"
#include "granflow/geometry/json_reader.hpp"

namespace granflow {

SampleSchedule SampleSchedule::multiples(std::uint64_t total, std::uint64_t discard,
                                         std::uint64_t every) {
  const std::uint64_t from = std::max<std::uint64_t>(discard, 1);
  SampleSchedule s;
  s.every = every;
  s.first = (from + every - 1) / every * every;
  s.count = static_cast<std::size_t>(total / every - (from - 1) / every);
  return s;
}

SampleSchedule SampleSchedule::after(std::uint64_t discard, std::uint64_t every,
                                     std::size_t count) {
  SampleSchedule s;
  s.first = discard + every;
  s.every = every;
  s.count = count;
  return s;
}

double strip_mean(const std::vector<double>& strips) {
  double sum = 0.0;
  for (double v : strips) sum += v;
  return sum / static_cast<double>(strips.size());
}

std::vector<double> strip_centres(const std::vector<double>& edges, double centre_y) {
  std::vector<double> y(edges.size() - 1);
  for (std::size_t j = 0; j + 1 < edges.size(); ++j)
    y[j] = 0.5 * (edges[j] + edges[j + 1]) - centre_y;
  return y;
}

void SteadySeries::append(const SteadySample& s, const SteadyLayout& layout) {
  if (profiles.empty() && !layout.profiles.empty())
    profiles.assign(layout.profiles.size(), std::vector<std::vector<double>>(layout.bins));
  if (extras.empty() && layout.extras > 0) extras.assign(layout.extras, {});
  wall_p.push_back(s.walls.pressure);
  wall_tau.push_back(s.walls.shear);
  central_p.push_back(s.central_p);
  central_tau.push_back(s.central_tau);
  central_phi.push_back(s.central_phi);
  phi_g.push_back(s.phi_g);
  temperature.push_back(s.temperature);
  if (layout.coordination) coordination.push_back(s.coordination);
  for (std::size_t p = 0; p < profiles.size(); ++p)
    for (std::size_t j = 0; j < layout.bins; ++j) profiles[p][j].push_back(s.profiles[p][j]);
  for (std::size_t e = 0; e < extras.size(); ++e) extras[e].push_back(s.extras[e]);
}

const SteadyShearResult::Profile& SteadyShearResult::profile(std::string_view name) const {
  for (const Profile& p : profiles)
    if (p.name == name) return p;
  throw std::out_of_range("steady shear result: no profile '" + std::string(name) + "'");
}

SteadyShearResult steady_statistics(const SteadySeries& series, const SteadyLayout& layout,
                                    std::size_t blocks, std::vector<double> y) {
  const std::size_t nb = std::min(blocks, series.size());
  auto ratio = [](double t, double p) { return t / p; };
  SteadyShearResult r;
  r.samples = series.size();
  r.blocks = nb;
  r.walls.P = block_average(series.wall_p, nb);
  r.walls.tau = block_average(series.wall_tau, nb);
  r.walls.mu = block_ratio(series.wall_tau, series.wall_p, nb, ratio);
  r.central.P = block_average(series.central_p, nb);
  r.central.tau = block_average(series.central_tau, nb);
  r.central.mu = block_ratio(series.central_tau, series.central_p, nb, ratio);
  r.central.phi = block_average(series.central_phi, nb);
  r.global.phi_G = block_average(series.phi_g, nb);
  r.global.T = block_average(series.temperature, nb);
  if (layout.coordination) r.global.Z = block_average(series.coordination, nb);
  r.y = std::move(y);
  for (std::size_t p = 0; p < series.profiles.size(); ++p) {
    SteadyShearResult::Profile prof;
    prof.name = layout.profiles[p];
    for (const std::vector<double>& strip : series.profiles[p]) {
      const MeanSem m = block_average(strip, nb);
      prof.mean.push_back(m.mean);
      prof.sem.push_back(m.sem);
    }
    r.profiles.push_back(std::move(prof));
  }
  for (const std::vector<double>& e : series.extras) r.extras.push_back(block_average(e, nb));
  return r;
}

nlohmann::json to_json(const SteadyShearResult::Walls& w) {
  nlohmann::json out;
  out["P"] = to_json(w.P);
  out["tau"] = to_json(w.tau);
  out["mu"] = to_json(w.mu);
  if (w.tau_top) out["tau_top"] = to_json(*w.tau_top);
  if (w.tau_bottom) out["tau_bottom"] = to_json(*w.tau_bottom);
  return out;
}

nlohmann::json to_json(const SteadyShearResult::Central& c) {
  nlohmann::json out;
  out["P"] = to_json(c.P);
  out["tau"] = to_json(c.tau);
  out["mu"] = to_json(c.mu);
  out["phi"] = to_json(c.phi);
  if (c.I) out["I"] = to_json(*c.I);
  if (c.shear_rate) out["shear_rate"] = to_json(*c.shear_rate);
  return out;
}

nlohmann::json to_json(const SteadyShearResult::Global& g) {
  nlohmann::json out;
  out["phi_G"] = to_json(g.phi_G);
  out["T"] = to_json(g.T);
  if (g.Z) out["Z"] = to_json(*g.Z);
  if (g.I_G) out["I_G"] = to_json(*g.I_G);
  if (g.sigma_xy_bulk) out["sigma_xy_bulk"] = to_json(*g.sigma_xy_bulk);
  return out;
}

nlohmann::json profiles_to_json(const SteadyShearResult& r) {
  nlohmann::json prof;
  prof["y"] = r.y;
  for (const SteadyShearResult::Profile& p : r.profiles)
    prof[p.name] = {{"mean", p.mean}, {"sem", p.sem}};
  return prof;
}

nlohmann::json to_json(const SteadyShearResult& r) {
  nlohmann::json out;
  out["walls"] = to_json(r.walls);
  out["central"] = to_json(r.central);
  out["global"] = to_json(r.global);
  out["profiles"] = profiles_to_json(r);
  return out;
}

namespace {

std::optional<MeanSem> optional_of(const JsonReader& section, const char* key) {
  if (!section.has(key)) return std::nullopt;
  return mean_sem_from_json(section[key]);
}

}  // namespace

SteadyShearResult::Walls steady_walls_from_json(const JsonReader& w) {
  SteadyShearResult::Walls r;
  r.P = mean_sem_from_json(w["P"]);
  r.tau = mean_sem_from_json(w["tau"]);
  r.mu = mean_sem_from_json(w["mu"]);
  r.tau_top = optional_of(w, "tau_top");
  r.tau_bottom = optional_of(w, "tau_bottom");
  return r;
}

SteadyShearResult::Central steady_central_from_json(const JsonReader& c) {
  SteadyShearResult::Central r;
  r.P = mean_sem_from_json(c["P"]);
  r.tau = mean_sem_from_json(c["tau"]);
  r.mu = mean_sem_from_json(c["mu"]);
  r.phi = mean_sem_from_json(c["phi"]);
  r.I = optional_of(c, "I");
  r.shear_rate = optional_of(c, "shear_rate");
  return r;
}

SteadyShearResult::Global steady_global_from_json(const JsonReader& g) {
  SteadyShearResult::Global r;
  r.phi_G = mean_sem_from_json(g["phi_G"]);
  r.T = mean_sem_from_json(g["T"]);
  r.Z = optional_of(g, "Z");
  r.I_G = optional_of(g, "I_G");
  r.sigma_xy_bulk = optional_of(g, "sigma_xy_bulk");
  return r;
}

void steady_profiles_from_json(const JsonReader& prof, SteadyShearResult& r) {
  r.y = prof["y"].numbers();
  r.profiles.clear();
  for (const std::string& name : prof.keys()) {
    if (name == "y") continue;
    const JsonReader p = prof[name.c_str()];
    r.profiles.push_back({name, p["mean"].numbers(), p["sem"].numbers()});
  }
}

SteadyShearResult steady_shear_result_from_json(const JsonReader& sections) {
  SteadyShearResult r;
  r.walls = steady_walls_from_json(sections["walls"]);
  r.central = steady_central_from_json(sections["central"]);
  r.global = steady_global_from_json(sections["global"]);
  if (sections.has("profiles")) steady_profiles_from_json(sections["profiles"], r);
  return r;
}

SteadyShearResult steady_shear_result(const nlohmann::json& sections) {
  const std::string source = "steady-shear result";
  return steady_shear_result_from_json(JsonReader(sections, source));
}

namespace {

constexpr const char* kSeriesHeader = "granflow steady series 1";

void append_values(std::string& out, const char* name, const std::vector<double>& v) {
  out += name;
  for (const double x : v) {
    out += ' ';
    append_exact(out, x);
  }
  out += '\n';
}

}  // namespace

std::string format_steady_series(const SteadySeries& s) {
  const std::size_t bins = s.profiles.empty() ? 0 : s.profiles[0].size();
  std::string out = std::string(kSeriesHeader) + "\n";
  out += "samples " + std::to_string(s.size()) + " profiles " + std::to_string(s.profiles.size()) +
         " bins " + std::to_string(bins) + " extras " + std::to_string(s.extras.size()) +
         " coordination " + std::to_string(s.coordination.empty() ? 0 : 1) + "\n";
  append_values(out, "wall_p", s.wall_p);
  append_values(out, "wall_tau", s.wall_tau);
  append_values(out, "central_p", s.central_p);
  append_values(out, "central_tau", s.central_tau);
  append_values(out, "central_phi", s.central_phi);
  append_values(out, "phi_g", s.phi_g);
  append_values(out, "temperature", s.temperature);
  append_values(out, "coordination", s.coordination);
  for (const auto& profile : s.profiles)
    for (const auto& strip : profile) append_values(out, "profile", strip);
  for (const auto& extra : s.extras) append_values(out, "extra", extra);
  out += "end\n";
  return out;
}

SteadySeries parse_steady_series(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  auto fail = [&](const std::string& what) -> InputError {
    return InputError(where + ":" + std::to_string(number) + ": " + what);
  };
  auto next = [&]() -> std::istringstream {
    if (!std::getline(in, line)) throw fail("ends early (truncated?)");
    ++number;
    return std::istringstream(line);
  };
  if (next().str() != kSeriesHeader)
    throw fail("not a steady-shear series (expected '" + std::string(kSeriesHeader) + "')");
  std::size_t samples = 0, profiles = 0, bins = 0, extras = 0, coordination = 0;
  {
    std::istringstream h = next();
    std::string k1, k2, k3, k4, k5;
    if (!(h >> k1 >> samples >> k2 >> profiles >> k3 >> bins >> k4 >> extras >> k5 >>
          coordination) ||
        k1 != "samples" || k2 != "profiles" || k3 != "bins" || k4 != "extras" ||
        k5 != "coordination" || coordination > 1 || profiles * bins > 1000000 || extras > 1000)
      throw fail("malformed counts line '" + line + "'");
  }
  // One named line of exactly n values (strtod: exact_text's digits, nan and inf).
  auto values = [&](const char* name, std::size_t n) {
    std::istringstream l = next();
    std::string key, token;
    if (!(l >> key) || key != name) throw fail(std::string("expected the series '") + name + "'");
    std::vector<double> v;
    v.reserve(n);
    while (l >> token) {
      char* end = nullptr;
      const double x = std::strtod(token.c_str(), &end);
      if (end != token.c_str() + token.size()) throw fail("'" + token + "' is not a number");
      v.push_back(x);
    }
    if (v.size() != n)
      throw fail(std::string(name) + " has " + std::to_string(v.size()) + " values, " +
                 std::to_string(n) + " expected");
    return v;
  };
  SteadySeries s;
  s.wall_p = values("wall_p", samples);
  s.wall_tau = values("wall_tau", samples);
  s.central_p = values("central_p", samples);
  s.central_tau = values("central_tau", samples);
  s.central_phi = values("central_phi", samples);
  s.phi_g = values("phi_g", samples);
  s.temperature = values("temperature", samples);
  s.coordination = values("coordination", coordination * samples);
  s.profiles.assign(profiles, std::vector<std::vector<double>>(bins));
  for (auto& profile : s.profiles)
    for (auto& strip : profile) strip = values("profile", samples);
  s.extras.assign(extras, {});
  for (auto& extra : s.extras) extra = values("extra", samples);
  if (next().str() != "end") throw fail("expected 'end'");
  return s;
}

}  // namespace granflow
