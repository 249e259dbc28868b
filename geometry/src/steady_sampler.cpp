#include "granflow/geometry/steady_sampler.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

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

nlohmann::json to_json(const SteadyShearResult& r) {
  nlohmann::json out;
  auto optional = [](nlohmann::json& section, const char* key, const std::optional<MeanSem>& m) {
    if (m) section[key] = to_json(*m);
  };
  nlohmann::json& w = out["walls"];
  w["P"] = to_json(r.walls.P);
  w["tau"] = to_json(r.walls.tau);
  w["mu"] = to_json(r.walls.mu);
  optional(w, "tau_top", r.walls.tau_top);
  optional(w, "tau_bottom", r.walls.tau_bottom);
  nlohmann::json& c = out["central"];
  c["P"] = to_json(r.central.P);
  c["tau"] = to_json(r.central.tau);
  c["mu"] = to_json(r.central.mu);
  c["phi"] = to_json(r.central.phi);
  optional(c, "I", r.central.I);
  optional(c, "shear_rate", r.central.shear_rate);
  nlohmann::json& g = out["global"];
  g["phi_G"] = to_json(r.global.phi_G);
  g["T"] = to_json(r.global.T);
  optional(g, "Z", r.global.Z);
  optional(g, "I_G", r.global.I_G);
  optional(g, "sigma_xy_bulk", r.global.sigma_xy_bulk);
  nlohmann::json& prof = out["profiles"];
  prof["y"] = r.y;
  for (const SteadyShearResult::Profile& p : r.profiles)
    prof[p.name] = {{"mean", p.mean}, {"sem", p.sem}};
  return out;
}

namespace {

/// A number of the JSON form; null (how NaN is written) reads as NaN.
double number(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}
MeanSem mean_sem_of(const nlohmann::json& j) { return {number(j.at("mean")), number(j.at("sem"))}; }
std::optional<MeanSem> optional_of(const nlohmann::json& section, const char* key) {
  if (!section.contains(key)) return std::nullopt;
  return mean_sem_of(section.at(key));
}
std::vector<double> numbers(const nlohmann::json& j) {
  std::vector<double> out;
  for (const nlohmann::json& v : j) out.push_back(number(v));
  return out;
}

}  // namespace

SteadyShearResult steady_shear_result(const nlohmann::json& sections) {
  SteadyShearResult r;
  const nlohmann::json& w = sections.at("walls");
  r.walls.P = mean_sem_of(w.at("P"));
  r.walls.tau = mean_sem_of(w.at("tau"));
  r.walls.mu = mean_sem_of(w.at("mu"));
  r.walls.tau_top = optional_of(w, "tau_top");
  r.walls.tau_bottom = optional_of(w, "tau_bottom");
  const nlohmann::json& c = sections.at("central");
  r.central.P = mean_sem_of(c.at("P"));
  r.central.tau = mean_sem_of(c.at("tau"));
  r.central.mu = mean_sem_of(c.at("mu"));
  r.central.phi = mean_sem_of(c.at("phi"));
  r.central.I = optional_of(c, "I");
  r.central.shear_rate = optional_of(c, "shear_rate");
  const nlohmann::json& g = sections.at("global");
  r.global.phi_G = mean_sem_of(g.at("phi_G"));
  r.global.T = mean_sem_of(g.at("T"));
  r.global.Z = optional_of(g, "Z");
  r.global.I_G = optional_of(g, "I_G");
  r.global.sigma_xy_bulk = optional_of(g, "sigma_xy_bulk");
  if (sections.contains("profiles")) {
    const nlohmann::json& prof = sections.at("profiles");
    r.y = numbers(prof.at("y"));
    for (auto it = prof.begin(); it != prof.end(); ++it) {
      if (it.key() == "y") continue;
      r.profiles.push_back(
          {it.key(), numbers(it.value().at("mean")), numbers(it.value().at("sem"))});
    }
  }
  return r;
}

}  // namespace granflow
