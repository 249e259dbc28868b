// fits.json as a type, read and written only here (fits_document.hpp).
#include "granflow/workflow/fits_document.hpp"

#include <cmath>
#include <utility>

#include "granflow/geometry/error.hpp"
#include "granflow/geometry/json_reader.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;
namespace an = granflow::analysis;

// --- writing ---------------------------------------------------------------------------

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json est(const an::Estimate& e) { return {{"value", num(e.value)}, {"error", num(e.error)}}; }

json quality(const an::FitQuality& q) {
  return {{"status", an::to_string(q.status)},
          {"usable", q.usable()},
          {"reason", q.reason},
          {"points", q.points},
          {"dof", q.dof},
          {"r_squared", num(q.r_squared)},
          {"chi_squared", num(q.chi_squared)},
          {"p_value", num(q.p_value)},
          {"rms_residual", num(q.rms_residual)},
          {"errors_scaled", q.errors_scaled}};
}

json boot(const an::BootstrapEstimate& b) {
  return {{"value", num(b.value)},        {"standard_error", num(b.standard_error)},
          {"lower", num(b.lower)},        {"upper", num(b.upper)},
          {"resamples", b.resamples},     {"failed", b.failed},
          {"quality", quality(b.quality)}};
}

json relaxation_time(const RelaxationTime& t) {
  json j = {{"tau", est(t.fit.tau)},
            {"amplitude", est(t.fit.amplitude)},
            {"asymptote", est(t.fit.offset)},
            {"quality", quality(t.fit.quality)}};
  if (!t.error_source.empty()) {
    j["fit_error"] = num(t.fit_error);
    j["error_source"] = t.error_source;
  }
  return j;
}

json packing_law(const an::PackingLawFit& f, const char* star, const char* slope) {
  return {{star, est(f.phi_max)}, {slope, est(f.slope_m)}, {"quality", quality(f.quality)}};
}

json line(const an::LineFit& l) {
  return {
      {"intercept", est(l.intercept)}, {"slope", est(l.slope)}, {"quality", quality(l.quality)}};
}

json state_point(const StatePointFit& p) {
  json j = {{"label", p.label},
            {"phi_G", est(p.phi_g)},
            {"phi_G_flowing", num(p.phi_g_flowing)},
            {"I_G", est(p.i_g)},
            {"phi_c", est(p.phi_c)},
            {"mu_c", est(p.mu_c)},
            {"I_c", est(p.i_c)},
            {"I_c_mean_normal_stress", est(p.i_c_mean_normal_stress)},
            {"steady_source", p.steady_source},
            {"steady_run",
             {{"phi_c", est(p.steady_run.phi_c)},
              {"mu_c", est(p.steady_run.mu_c)},
              {"I_c", est(p.steady_run.i_c)},
              {"I_G", est(p.steady_run.i_g)}}},
            {"plateau",
             {{"from", num(p.plateau.from)},
              {"relaxed", p.plateau.relaxed},
              {"first_tau2", num(p.plateau.first_tau2)},
              {"samples_per_half", p.plateau.samples_per_half},
              {"half_periods", p.plateau.half_periods},
              {"blocks", p.plateau.blocks}}},
            {"in_phi_G_range", p.in_phi_g_range},
            {"first_phase_start", num(p.first_phase_start)},
            {"maximum",
             {{"time", num(p.maximum.time)},
              {"value", num(p.maximum.value)},
              {"I_c", est(p.i_c_at_maximum)},
              {"quality", quality(p.maximum.quality)}}},
            {"tau1", relaxation_time(p.tau1)},
            {"tau2", relaxation_time(p.tau2)},
            {"tail_start", num(p.tail_start)},
            {"in_laws", p.in_laws}};
  if (p.steady_only) j["steady_only"] = true;
  if (p.bootstrap)
    j["bootstrap"] = {{"tau1", boot(p.bootstrap->tau1)},
                      {"tau2", boot(p.bootstrap->tau2)},
                      {"peak_time", boot(p.bootstrap->peak_time)}};
  if (!p.not_in_laws.empty()) j["not_in_laws"] = p.not_in_laws;
  if (p.fabric) {
    json f = relaxation_time(p.fabric->time);
    f["first"] = num(p.fabric->first);
    if (p.fabric->bootstrap) f["bootstrap"] = boot(*p.fabric->bootstrap);
    if (p.fabric->orientation) {
      const an::FabricOrientation& o = *p.fabric->orientation;
      f["orientation"] = {{"first_anisotropy", num(o.first_anisotropy)},
                          {"min_anisotropy", num(o.min_anisotropy)},
                          {"min_time", num(o.min_time)},
                          {"relaxed_anisotropy", num(o.relaxed_anisotropy)},
                          {"first_direction", num(o.first_direction)},
                          {"relaxed_direction", num(o.relaxed_direction)},
                          {"half_turn_time", num(o.half_turn_time)},
                          {"half_turn_normal", num(o.half_turn_normal)}};
      if (p.fabric->orientation_bootstrap)
        f["orientation"]["bootstrap"] = {
            {"half_turn_time", boot((*p.fabric->orientation_bootstrap)[0])},
            {"half_turn_normal", boot((*p.fabric->orientation_bootstrap)[1])}};
    }
    j["fabric"] = f;
  }
  if (p.second_phase) {
    const SecondPhase& q = *p.second_phase;
    j["second_phase"] = {{"from", num(q.from)},
                         {"to", num(q.to)},
                         {"samples", q.samples},
                         {"mu_first", boot(q.departures.mu_first)},
                         {"mu", boot(q.departures.mu_second)},
                         {"phi", boot(q.departures.phi_second)},
                         {"phi_relaxation", boot(q.departures.phi_relaxation)},
                         {"mu_relaxation", boot(q.departures.mu_relaxation)},
                         {"mu_ratio", boot(q.departures.mu_ratio)},
                         {"phi_share", boot(q.departures.phi_share)}};
    if (q.nonlocal) {
      const an::SecondPhaseNonlocality& n = *q.nonlocal;
      j["second_phase"]["nonlocal"] = {
          {"kappa_first", boot(n.kappa_first)},
          {"kappa", boot(n.kappa_second)},
          {"kappa_plateau", boot(n.kappa_plateau)},
          {"kappa_change", boot(n.kappa_change)},
          {"kappa_ratio", boot(n.kappa_ratio)},
          {"delta_mu", boot(n.delta_mu_second)},
          {"delta_mu_change", boot(n.delta_mu_change)},
          {"chi_change", boot(n.chi_change)},
          {"chi_change_parameter_error", num(n.chi_change_parameter_error)},
          {"departure", boot(n.departure)},
          {"departure_error", num(n.departure_error)},
          {"first_departure", boot(n.first_departure)},
          {"skipped_samples", n.skipped_samples}};
    }
  }
  return j;
}

// --- reading ---------------------------------------------------------------------------

/// A value of the document with its JSON pointer (geometry/json_reader.hpp).
using In = JsonReader;

an::Estimate estimate(const In& e) { return {e["value"].number(), e["error"].number()}; }

an::FitQuality quality(const In& q) {
  an::FitQuality f;
  const std::string name = q["status"].text();
  const std::optional<an::FitStatus> s = an::fit_status_from_string(name);
  if (!s) q["status"].fail("is an unknown fit status '" + name + "'");
  f.status = *s;
  f.reason = q["reason"].text();
  f.points = q["points"].count();
  f.dof = q["dof"].count();
  f.r_squared = q["r_squared"].number();
  // Documents before the chi^2 test have neither.
  if (q.has("chi_squared")) f.chi_squared = q["chi_squared"].number();
  if (q.has("p_value")) f.p_value = q["p_value"].number();
  f.rms_residual = q["rms_residual"].number();
  f.errors_scaled = q["errors_scaled"].boolean();
  return f;
}

an::BootstrapEstimate boot(const In& b) {
  an::BootstrapEstimate e;
  e.value = b["value"].number();
  e.standard_error = b["standard_error"].number();
  e.lower = b["lower"].number();
  e.upper = b["upper"].number();
  e.resamples = b["resamples"].count();
  e.failed = b["failed"].count();
  e.quality = quality(b["quality"]);
  return e;
}

RelaxationTime relaxation_time(const In& j) {
  RelaxationTime t;
  t.fit.tau = estimate(j["tau"]);
  t.fit.amplitude = estimate(j["amplitude"]);
  t.fit.offset = estimate(j["asymptote"]);
  t.fit.quality = quality(j["quality"]);
  if (j.has("error_source")) {
    t.error_source = j["error_source"].text();
    t.fit_error = j["fit_error"].number();
  }
  return t;
}

an::PackingLawFit packing_law(const In& j, const char* star, const char* slope) {
  return {estimate(j[star]), estimate(j[slope]), quality(j["quality"])};
}

an::LineFit line(const In& j) {
  an::LineFit l;
  l.intercept = estimate(j["intercept"]);
  l.slope = estimate(j["slope"]);
  l.quality = quality(j["quality"]);
  return l;
}

StatePointFit state_point(const In& j) {
  StatePointFit p;
  p.label = j["label"].text();
  p.phi_g = estimate(j["phi_G"]);
  p.phi_g_flowing = j["phi_G_flowing"].number();
  p.i_g = estimate(j["I_G"]);
  p.phi_c = estimate(j["phi_c"]);
  p.mu_c = estimate(j["mu_c"]);
  p.i_c = estimate(j["I_c"]);
  p.i_c_mean_normal_stress = estimate(j["I_c_mean_normal_stress"]);
  p.steady_source = j["steady_source"].text();
  const In run = j["steady_run"];
  p.steady_run = {estimate(run["phi_c"]), estimate(run["mu_c"]), estimate(run["I_c"]),
                  estimate(run["I_G"])};
  const In pl = j["plateau"];
  p.plateau.from = pl["from"].number();
  if (pl.has("relaxed")) p.plateau.relaxed = pl["relaxed"].boolean();
  if (pl.has("first_tau2")) p.plateau.first_tau2 = pl["first_tau2"].number();
  p.plateau.samples_per_half = pl["samples_per_half"].count();
  p.plateau.half_periods = pl["half_periods"].count();
  p.plateau.blocks = pl["blocks"].count();
  p.in_phi_g_range = j["in_phi_G_range"].boolean();
  if (j.has("steady_only")) p.steady_only = j["steady_only"].boolean();
  p.first_phase_start = j["first_phase_start"].number();
  const In m = j["maximum"];
  p.maximum.time = m["time"].number();
  p.maximum.value = m["value"].number();
  p.maximum.quality = quality(m["quality"]);
  if (m.has("I_c")) p.i_c_at_maximum = estimate(m["I_c"]);
  p.tau1 = relaxation_time(j["tau1"]);
  p.tau2 = relaxation_time(j["tau2"]);
  p.tail_start = j["tail_start"].number();
  if (j.has("bootstrap")) {
    const In b = j["bootstrap"];
    p.bootstrap = an::RelaxationBootstrap{boot(b["tau1"]), boot(b["tau2"]), boot(b["peak_time"])};
  }
  if (j.has("in_laws")) p.in_laws = j["in_laws"].boolean();
  if (j.has("not_in_laws")) p.not_in_laws = j["not_in_laws"].text();
  if (j.has("fabric")) {
    const In f = j["fabric"];
    FabricRelaxation r;
    r.time = relaxation_time(f);
    r.first = f["first"].number();
    if (f.has("bootstrap")) r.bootstrap = boot(f["bootstrap"]);
    if (f.has("orientation")) {
      const In o = f["orientation"];
      an::FabricOrientation a;
      a.first_anisotropy = o["first_anisotropy"].number();
      a.min_anisotropy = o["min_anisotropy"].number();
      a.min_time = o["min_time"].number();
      a.relaxed_anisotropy = o["relaxed_anisotropy"].number();
      a.first_direction = o["first_direction"].number();
      a.relaxed_direction = o["relaxed_direction"].number();
      a.half_turn_time = o["half_turn_time"].number();
      a.half_turn_normal = o["half_turn_normal"].number();
      r.orientation = a;
      if (o.has("bootstrap"))
        r.orientation_bootstrap = std::array<an::BootstrapEstimate, 2>{
            boot(o["bootstrap"]["half_turn_time"]), boot(o["bootstrap"]["half_turn_normal"])};
    }
    p.fabric = r;
  }
  if (j.has("second_phase")) {
    const In q = j["second_phase"];
    SecondPhase s;
    s.from = q["from"].number();
    s.to = q["to"].number();
    s.samples = q["samples"].count();
    s.departures = {boot(q["mu_first"]),      boot(q["mu"]),
                    boot(q["phi"]),           boot(q["phi_relaxation"]),
                    boot(q["mu_relaxation"]), boot(q["mu_ratio"]),
                    boot(q["phi_share"])};
    if (q.has("nonlocal")) {
      const In n = q["nonlocal"];
      an::SecondPhaseNonlocality v;
      v.kappa_first = boot(n["kappa_first"]);
      v.kappa_second = boot(n["kappa"]);
      v.kappa_plateau = boot(n["kappa_plateau"]);
      v.kappa_change = boot(n["kappa_change"]);
      v.kappa_ratio = boot(n["kappa_ratio"]);
      v.delta_mu_second = boot(n["delta_mu"]);
      v.delta_mu_change = boot(n["delta_mu_change"]);
      v.chi_change = boot(n["chi_change"]);
      v.chi_change_parameter_error = n["chi_change_parameter_error"].number();
      v.departure = boot(n["departure"]);
      v.departure_error = n["departure_error"].number();
      v.first_departure = boot(n["first_departure"]);
      v.skipped_samples = n["skipped_samples"].count();
      s.nonlocal = v;
    }
    p.second_phase = s;
  }
  return p;
}

}  // namespace

bool FitsDocument::has_reversals() const {
  for (const StatePointFit& p : state_points)
    if (!p.steady_only) return true;
  return false;
}

bool FitsDocument::has_fabric() const {
  for (const StatePointFit& p : state_points)
    if (p.fabric) return true;
  return false;
}

nlohmann::json to_json(const FitsDocument& doc) {
  const SteadyLaws& s = doc.steady;
  json out;
  out["cell"] = doc.cell;
  out["variant"] = doc.variant;
  out["cell_name"] = doc.cell_name;
  out["steady"] = {
      {"mu_of_I",
       {{"mu1", est(s.mu_of_i.mu1)},
        {"mu2", est(s.mu_of_i.mu2)},
        {"I0", est(s.mu_of_i.i0)},
        {"quality", quality(s.mu_of_i.quality)}}},
      {"phi_of_I", packing_law(s.phi_of_i, "phi_star", "m")},
      {"phi_of_I_mean_normal_stress", packing_law(s.phi_of_i_mean_normal, "phi_star", "m")},
      {"phi_G_of_I_G", packing_law(s.phi_g_of_i_g, "phi_star_G", "m_G")},
      {"phi_G_range", {num(s.phi_g_range[0]), num(s.phi_g_range[1])}},
      {"loose_points_in_mu_fit", s.loose_points_in_mu_fit},
      {"delta_mu_law", s.delta_mu_law}};
  // The covariance of (mu1, mu2, I0) when known (a document from before it has none).
  if (std::isfinite(s.mu_of_i.covariance[0])) {
    json c = json::array();
    for (double v : s.mu_of_i.covariance) c.push_back(num(v));
    out["steady"]["mu_of_I"]["covariance"] = c;
  }
  out["state_points"] = json::array();
  for (const StatePointFit& p : doc.state_points) out["state_points"].push_back(state_point(p));
  if (doc.laws.fitted)
    out["laws"] = {{"tau1_vs_distance", line(doc.laws.tau1_vs_distance)},
                   {"tau2_vs_distance_3_2", line(doc.laws.tau2_vs_distance_3_2)}};
  else
    out["laws"] = {{"reason", doc.laws.reason}};
  const an::NonlocalCollapse& c = doc.collapse.fit;
  out["collapse"] = {{"points", doc.collapse.points},
                     {"linear_slope", est(c.linear_slope)},
                     {"linear_max_kappa", num(c.linear_max_kappa)},
                     {"linear_quality", quality(c.linear_quality)},
                     {"a", est(c.a)},
                     {"b", est(c.b)},
                     {"a_b_covariance", num(c.covariance_ab)},
                     {"quality", quality(c.quality)},
                     {"scatter", num(c.scatter)}};
  if (const auto& b = doc.collapse.bootstrap)
    out["collapse"]["bootstrap"] = {{"a", num(b->a)},
                                    {"b", num(b->b)},
                                    {"a_error", num(b->a_error)},
                                    {"b_error", num(b->b_error)},
                                    {"a_b_covariance", num(b->covariance_ab)},
                                    {"resamples", b->resamples},
                                    {"failed", b->failed},
                                    {"quality", quality(b->quality)}};
  return out;
}

FitsDocument fits_document_from_json(const nlohmann::json& j, const std::string& source) {
  const In d(j, source, "");
  if (!j.is_object()) d.fail("is not a JSON object");
  FitsDocument doc;
  doc.cell = d["cell"].text();
  if (d.has("variant")) doc.variant = d["variant"].text();
  if (d.has("cell_name")) doc.cell_name = d["cell_name"].text();
  const In s = d["steady"];
  const In mu = s["mu_of_I"];
  doc.steady.mu_of_i.mu1 = estimate(mu["mu1"]);
  doc.steady.mu_of_i.mu2 = estimate(mu["mu2"]);
  doc.steady.mu_of_i.i0 = estimate(mu["I0"]);
  doc.steady.mu_of_i.quality = quality(mu["quality"]);
  if (mu.has("covariance")) {
    const In c = mu["covariance"];
    if (c.size() != 9) c.fail("is not the 9 entries of a 3 x 3 matrix");
    for (std::size_t k = 0; k < 9; ++k) doc.steady.mu_of_i.covariance[k] = c[k].number();
  }
  doc.steady.mu_of_i.law = {doc.steady.mu_of_i.mu1.value, doc.steady.mu_of_i.mu2.value,
                            doc.steady.mu_of_i.i0.value};
  doc.steady.phi_of_i = packing_law(s["phi_of_I"], "phi_star", "m");
  doc.steady.phi_of_i_mean_normal = packing_law(s["phi_of_I_mean_normal_stress"], "phi_star", "m");
  doc.steady.phi_g_of_i_g = packing_law(s["phi_G_of_I_G"], "phi_star_G", "m_G");
  const In range = s["phi_G_range"];
  if (range.size() != 2) range.fail("is not a pair [low, high]");
  doc.steady.phi_g_range = {range[std::size_t{0}].number(), range[std::size_t{1}].number()};
  doc.steady.loose_points_in_mu_fit = s["loose_points_in_mu_fit"].boolean();
  doc.steady.delta_mu_law = s["delta_mu_law"].text();
  const In sps = d["state_points"];
  for (std::size_t k = 0; k < sps.size(); ++k) doc.state_points.push_back(state_point(sps[k]));
  const In laws = d["laws"];
  doc.laws.fitted = laws.has("tau1_vs_distance");
  if (doc.laws.fitted) {
    doc.laws.tau1_vs_distance = line(laws["tau1_vs_distance"]);
    doc.laws.tau2_vs_distance_3_2 = line(laws["tau2_vs_distance_3_2"]);
  } else {
    doc.laws.reason = laws["reason"].text();
  }
  const In c = d["collapse"];
  doc.collapse.points = c["points"].count();
  an::NonlocalCollapse& f = doc.collapse.fit;
  f.linear_slope = estimate(c["linear_slope"]);
  f.linear_max_kappa = c["linear_max_kappa"].number();
  f.linear_quality = quality(c["linear_quality"]);
  f.a = estimate(c["a"]);
  f.b = estimate(c["b"]);
  f.covariance_ab = c["a_b_covariance"].number();
  f.quality = quality(c["quality"]);
  f.scatter = c["scatter"].number();
  if (c.has("bootstrap")) {
    const In b = c["bootstrap"];
    an::CollapseBootstrap& e = doc.collapse.bootstrap.emplace();
    e.a = b["a"].number();
    e.b = b["b"].number();
    e.a_error = b["a_error"].number();
    e.b_error = b["b_error"].number();
    e.covariance_ab = b["a_b_covariance"].number();
    e.resamples = b["resamples"].count();
    e.failed = b["failed"].count();
    e.quality = quality(b["quality"]);
  }
  return doc;
}

FitsDocument read_fits_document(const FileSystem& fs, const std::string& path) {
  const json j = json::parse(fs.read(path), nullptr, false);
  if (j.is_discarded()) throw InputError(path + ": not valid JSON (not a fit document)");
  return fits_document_from_json(j, path);
}

}  // namespace granflow::workflow
