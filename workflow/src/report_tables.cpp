// The report's tables, from the typed fit documents (report_parts.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

#include "granflow/paper_reference.hpp"
#include "granflow/workflow/report.hpp"
#include "granflow/workflow/report_html.hpp"
#include "report_parts.hpp"

namespace granflow::workflow {

using json = nlohmann::json;
namespace an = granflow::analysis;

std::string ReportTable::markdown() const {
  std::string out = "| ";
  for (const auto& h : header) out += markdown_text(h) + " | ";
  out += "\n|";
  for (std::size_t k = 0; k < header.size(); ++k) out += "---|";
  out += "\n";
  for (const auto& r : rows) {
    out += "| ";
    for (const auto& c : r) out += markdown_text(c) + " | ";
    out += "\n";
  }
  return out;
}
std::string ReportTable::csv() const {
  auto clean = [](std::string s) {
    for (auto& ch : s)
      if (ch == ',') ch = ';';
    return s;
  };
  std::string out;
  for (std::size_t k = 0; k < header.size(); ++k) out += (k ? "," : "") + clean(header[k]);
  out += "\n";
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < r.size(); ++k) out += (k ? "," : "") + clean(r[k]);
    out += "\n";
  }
  return out;
}
std::string ReportTable::latex() const {
  auto tex = [](std::string s) {
    std::string o;
    for (char ch : s) {
      if (ch == '_' || ch == '%' || ch == '&' || ch == '#') o += '\\';
      o += ch;
    }
    std::size_t at;
    while ((at = o.find("±")) != std::string::npos)
      o.replace(at, std::string("±").size(), "$\\pm$");
    return o;
  };
  std::string out = "\\begin{table}\n\\centering\n\\caption{" + tex(caption) +
                    "}\n\\begin{tabular}{" + std::string(header.size(), 'l') + "}\n\\toprule\n";
  for (std::size_t k = 0; k < header.size(); ++k) out += (k ? " & " : "") + tex(header[k]);
  out += " \\\\\n\\midrule\n";
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < r.size(); ++k) out += (k ? " & " : "") + tex(r[k]);
    out += " \\\\\n";
  }
  return out + "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
}

std::string pm(const an::Estimate& e, int digits, const std::string& missing) {
  if (!std::isfinite(e.value)) return missing;
  char buf[64];
  if (!std::isfinite(e.error))
    std::snprintf(buf, sizeof buf, "%.*g", digits + 1, e.value);
  else
    std::snprintf(buf, sizeof buf, "%.*g ± %.2g", digits + 1, e.value, e.error);
  return buf;
}

std::string fit_cell(const an::FitQuality& fit, const an::Estimate& e) {
  return fit.usable() ? pm(e) : "not fitted: " + std::string(an::to_string(fit.status));
}

std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

namespace {

/// A value alone, without an error.
an::Estimate bare(double v) { return {v, an::kNaN}; }

an::Estimate estimate(const an::BootstrapEstimate& b) { return {b.value, b.standard_error}; }

/// A state point's second phase against one law: off it (the departure beyond two of its
/// errors), on it (within two, while the quantity itself moves by more than two of its errors
/// over the window: it follows the law as the law's argument moves), or near it (within two,
/// but the quantity hardly moves: any law through its plateau would do, following is not
/// resolved).
enum class OnLaw { kOff, kOn, kNear };

/// A usable estimate more than two of its bootstrap errors from zero.
bool resolved(const an::BootstrapEstimate& b) {
  return b.quality.usable() && std::abs(b.value) > 2.0 * b.standard_error;
}

OnLaw on_law(const an::BootstrapEstimate& departure, const an::BootstrapEstimate& change) {
  if (std::abs(departure.value) > 2.0 * departure.standard_error) return OnLaw::kOff;
  return resolved(change) ? OnLaw::kOn : OnLaw::kNear;
}

std::string law_text(OnLaw v, const std::string& law) {
  return v == OnLaw::kOff  ? "off " + law
         : v == OnLaw::kOn ? "on " + law
                           : "near " + law + " (moving within its errors: following not resolved)";
}

struct SecondPhaseVerdict {
  OnLaw mu = OnLaw::kNear, phi = OnLaw::kNear;
};
/// Empty without both departures with errors.
std::optional<SecondPhaseVerdict> second_phase_verdict(const StatePointFit& sp) {
  if (!sp.second_phase) return std::nullopt;
  const an::LawDepartures& d = sp.second_phase->departures;
  if (!d.mu_second.quality.usable() || !d.phi_second.quality.usable()) return std::nullopt;
  return SecondPhaseVerdict{on_law(d.mu_second, d.mu_relaxation),
                            on_law(d.phi_second, d.phi_relaxation)};
}

/// A state point's second phase against the first phase's chi(kappa) (SecondPhaseNonlocality),
/// where chi's prediction for Delta mu's change is resolved (beyond two of its errors,
/// bootstrap and chi's parameters in quadrature): local when Delta mu stays within two errors
/// of its plateau value while the departure from the prediction lies beyond two of its
/// errors; non-local the other way round; neither when both lie beyond. Not resolved when
/// the prediction is not, or (rarely) when both lie within.
enum class Nonlocality { kLocal, kNonlocal, kNotResolved, kNeither };

/// Empty without a usable test; \a why then says why.
std::optional<Nonlocality> nonlocality_verdict(const StatePointFit& sp,
                                               std::string* why = nullptr) {
  auto none = [&](const std::string& reason) {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!sp.second_phase || !sp.second_phase->nonlocal) return none("no second-phase entry");
  const an::SecondPhaseNonlocality& n = *sp.second_phase->nonlocal;
  for (const an::BootstrapEstimate* b : {&n.departure, &n.delta_mu_change, &n.chi_change})
    if (!b->quality.usable()) return none(b->quality.reason);
  if (!std::isfinite(n.departure_error) || !std::isfinite(n.chi_change_parameter_error))
    return none("chi's parameter errors unknown");
  const double chi_error = std::hypot(n.chi_change.standard_error, n.chi_change_parameter_error);
  if (!(std::abs(n.chi_change.value) > 2.0 * chi_error)) return Nonlocality::kNotResolved;
  const bool off_chi = std::abs(n.departure.value) > 2.0 * n.departure_error;
  const bool moved = resolved(n.delta_mu_change);
  return off_chi && !moved   ? Nonlocality::kLocal
         : !off_chi && moved ? Nonlocality::kNonlocal
         : off_chi           ? Nonlocality::kNeither
                             : Nonlocality::kNotResolved;
}

std::string nonlocality_text(Nonlocality v) {
  switch (v) {
    case Nonlocality::kLocal:
      return "local: off chi(kappa), Delta mu at its plateau value";
    case Nonlocality::kNonlocal:
      return "non-local: on chi(kappa)";
    case Nonlocality::kNotResolved:
      return "not resolved (chi's prediction within its errors, or Delta mu's change and the "
             "departure both within theirs)";
    case Nonlocality::kNeither:
      return "neither (off chi(kappa), but Delta mu off its plateau value too)";
  }
  return "";
}

/// A bootstrapped estimate for the tables: its value and standard error, "—" when unusable.
std::string boot_cell(const an::BootstrapEstimate& b, int digits) {
  return b.quality.usable() ? pm(estimate(b), digits) : "—";
}

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f %%", 100.0 * fraction);
  return buf;
}

/// Where a state point's steady values come from, for the steady table.
std::string steady_source(const StatePointFit& sp) {
  if (sp.steady_only) return "steady run (a steady-only state point)";
  if (sp.steady_source == "plateau")
    return "plateau t >= " + num(sp.plateau.from) + ", " + std::to_string(sp.plateau.half_periods) +
           " halves";
  return sp.plateau.relaxed ? "steady run"
                            : "steady run (tau_2 ~ " + pm(bare(sp.plateau.first_tau2), 2) +
                                  ": still relaxing at t = " + num(sp.plateau.from) + ")";
}

}  // namespace

std::vector<ReportTable> cell_tables(const FitsDocument& fits, const json& paper) {
  const std::string& cell = fits.cell;
  const SteadyLaws& st = fits.steady;
  const std::string range_text = "[" + num(st.phi_g_range[0]) + ", " + num(st.phi_g_range[1]) + "]";
  ReportTable steady{"steady_" + cell,
                     "Steady state per state point, cell " + cell +
                         " (phi_G: all disk area between the wall faces, the fits' convention; "
                         "phi_G flowing: N <a> / (L H); source: the relaxed plateau of every "
                         "half period or the steady run)",
                     {"state point", "phi_G", "phi_G flowing", "I_G", "phi_c", "I_c",
                      "I_c (P mean normal)", "mu_c", "source", "in phi_G range " + range_text},
                     {}};
  ReportTable relax{"relaxation_" + cell,
                    "Relaxation after reversal, cell " + cell +
                        " (tau errors: bootstrap over half periods; the fit's own error beside)",
                    {"state point", "phi_G", "time of max phi_c", "tau_1", "tau_1 fit error",
                     "tail from", "tau_2", "tau_2 fit error", "phi_c asymptote", "in the tau laws"},
                    {}};
  for (const StatePointFit& sp : fits.state_points) {
    steady.rows.push_back({sp.label, pm(sp.phi_g, 4), num(sp.phi_g_flowing), pm(sp.i_g),
                           pm(sp.phi_c, 4), pm(sp.i_c), pm(sp.i_c_mean_normal_stress), pm(sp.mu_c),
                           steady_source(sp), sp.in_phi_g_range ? "yes" : "no"});
    if (sp.steady_only) continue;  // no relaxation
    auto fit_error = [](const RelaxationTime& r) {
      return r.fit.quality.usable() && std::isfinite(r.fit_error) ? pm(bare(r.fit_error), 1)
                                                                  : std::string("—");
    };
    const std::string peak = sp.maximum.quality.usable() ? pm(bare(sp.maximum.time)) : "no maximum";
    const std::string tail = std::isfinite(sp.tail_start) ? pm(bare(sp.tail_start)) : "—";
    const std::string in_laws = sp.in_laws ? "yes" : "no: " + sp.not_in_laws;
    relax.rows.push_back({sp.label, pm(sp.phi_g, 4), peak,
                          fit_cell(sp.tau1.fit.quality, sp.tau1.fit.tau), fit_error(sp.tau1), tail,
                          fit_cell(sp.tau2.fit.quality, sp.tau2.fit.tau), fit_error(sp.tau2),
                          fit_cell(sp.tau2.fit.quality, sp.tau2.fit.offset), in_laws});
  }
  ReportTable params{"fits_" + cell,
                     std::string(paper.is_null() ? "Steady-state fits (no paper reference), cell "
                                                 : "Steady-state fits beside the paper's values, "
                                                   "cell ") +
                         cell + " (phi(I), phi_G(I_G): the state points in the phi_G range " +
                         range_text + "; mu(I): those" +
                         (st.loose_points_in_mu_fit ? " and the looser ones" : "") +
                         "; P = sigma_yy unless said)",
                     {"parameter", "granflow", "paper"},
                     {}};
  auto row = [&](const char* name, const an::FitQuality& fit, const an::Estimate& e,
                 const char* key) {
    char buf[32] = "—";
    if (!paper.is_null()) std::snprintf(buf, sizeof buf, "%g", paper[key].get<double>());
    params.rows.push_back({name, fit_cell(fit, e), buf});
  };
  const an::MuOfIFit& mu = st.mu_of_i;
  row("mu1", mu.quality, mu.mu1, "mu1");
  row("mu2", mu.quality, mu.mu2, "mu2");
  row("I0", mu.quality, mu.i0, "I0");
  row("phi*", st.phi_of_i.quality, st.phi_of_i.phi_max, "phi_star");
  row("m", st.phi_of_i.quality, st.phi_of_i.slope_m, "m");
  row("phi*_G", st.phi_g_of_i_g.quality, st.phi_g_of_i_g.phi_max, "phi_star_G");
  const an::PackingLawFit& mean_p = st.phi_of_i_mean_normal;
  row("phi* (P = mean normal stress)", mean_p.quality, mean_p.phi_max, "phi_star");
  row("m (P = mean normal stress)", mean_p.quality, mean_p.slope_m, "m");
  ReportTable laws{"laws_" + cell,
                   "Relaxation-time laws and the non-local collapse, cell " + cell,
                   {"law", "slope", "intercept", "status"},
                   {}};
  if (fits.laws.fitted) {
    for (const auto& [k, l] : {std::pair<const char*, const an::LineFit*>{
                                   "tau1_vs_distance", &fits.laws.tau1_vs_distance},
                               {"tau2_vs_distance_3_2", &fits.laws.tau2_vs_distance_3_2}})
      laws.rows.push_back(
          {k, pm(l->slope), pm(l->intercept), l->quality.usable() ? "ok" : l->quality.reason});
  } else {
    laws.rows.push_back({"tau laws", "—", "—", fits.laws.reason});
  }
  const an::NonlocalCollapse& c = fits.collapse.fit;
  laws.rows.push_back({"chi = c kappa (small kappa)", pm(c.linear_slope), "0",
                       c.linear_quality.usable() ? "ok" : c.linear_quality.reason});
  laws.rows.push_back({"chi = a kappa / (1 + b abs(kappa)): a, b", pm(c.a), pm(c.b),
                       c.quality.usable() ? "ok" : c.quality.reason});
  std::vector<ReportTable> out{steady, params, relax, laws};
  ReportTable phases{
      "second_phase_" + cell,
      "The relaxation against the steady laws, cell " + cell +
          " (departures of mu_c from mu(I_c) and of phi_c from phi(I_c), each from its "
          "relaxed-plateau value, averaged over the first phase and over the second-phase "
          "window, beside the quantity's own change over that window; errors: bootstrap over "
          "half periods; on a law: within 2 errors of it while moving by more than 2)",
      {"state point", "phi_G", "second-phase window", "mu departure, first phase",
       "mu departure, second phase", "second / first", "mu_c's own change",
       "phi departure, second phase", "phi_c's own relaxation", "share of it off phi(I)",
       "second phase"},
      {}};
  for (const StatePointFit& sp : fits.state_points) {
    if (!sp.second_phase) continue;
    const SecondPhase& q = *sp.second_phase;
    const an::LawDepartures& d = q.departures;
    const std::optional<SecondPhaseVerdict> v = second_phase_verdict(sp);
    const std::string judged =
        !v ? "not judged: " + (d.phi_second.quality.usable() ? d.mu_second.quality.reason
                                                             : d.phi_second.quality.reason)
           : law_text(v->mu, "mu(I)") + ", " + law_text(v->phi, "phi(I)");
    phases.rows.push_back({sp.label, pm(sp.phi_g, 4),
                           pm(bare(q.from), 2) + " to " + pm(bare(q.to), 2) + " (" +
                               std::to_string(q.samples) + " samples)",
                           boot_cell(d.mu_first, 2), boot_cell(d.mu_second, 2),
                           boot_cell(d.mu_ratio, 1), boot_cell(d.mu_relaxation, 2),
                           boot_cell(d.phi_second, 2), boot_cell(d.phi_relaxation, 2),
                           boot_cell(d.phi_share, 1), judged});
  }
  if (!phases.rows.empty()) out.push_back(phases);
  ReportTable nonlocal{
      "nonlocal_" + cell,
      "The second phase against the first phase's chi(kappa), cell " + cell +
          " (kappa from the half-period-mean profiles, averaged over the first phase, the "
          "second-phase window and the relaxed plateau; Delta mu's change from the plateau "
          "to the window beside chi's prediction for it, chi(kappa_window) - chi(kappa_plateau); "
          "departure = change - prediction, its error the bootstrap's and chi's parameters' in "
          "quadrature; errors: bootstrap over half periods)",
      {"state point", "phi_G", "kappa, first phase", "first phase: Delta mu - chi",
       "kappa, second phase", "kappa, plateau", "second / first", "Delta mu change",
       "chi's prediction", "departure", "second phase"},
      {}};
  for (const StatePointFit& sp : fits.state_points) {
    if (!sp.second_phase || !sp.second_phase->nonlocal) continue;
    const an::SecondPhaseNonlocality& n = *sp.second_phase->nonlocal;
    std::string why;
    const std::optional<Nonlocality> v = nonlocality_verdict(sp, &why);
    nonlocal.rows.push_back(
        {sp.label, pm(sp.phi_g, 4), boot_cell(n.kappa_first, 2), boot_cell(n.first_departure, 2),
         boot_cell(n.kappa_second, 2), boot_cell(n.kappa_plateau, 2), boot_cell(n.kappa_ratio, 1),
         boot_cell(n.delta_mu_change, 2), boot_cell(n.chi_change, 2),
         n.departure.quality.usable() ? pm({n.departure.value, n.departure_error}, 2) : "—",
         v ? nonlocality_text(*v) : "not judged: " + why});
  }
  if (!nonlocal.rows.empty()) out.push_back(nonlocal);
  if (fits.has_fabric()) {
    ReportTable fabric{
        "fabric_" + cell,
        "The contact fabric of the central band through the relaxation, cell " + cell +
            " (a_s = -4 s F_xy, the fabric's shear component along the drive s: positive in "
            "steady shear, negative just after a reversal; a_s(t) = A exp(-t / tau_F) + c, "
            "tau_F's error from the bootstrap over half periods)",
        {"state point", "phi_G", "a_s at the first sample", "a_s relaxed (c)", "tau_F",
         "tau_F / tau_1", "tau_F / tau_2"},
        {}};
    for (const StatePointFit& sp : fits.state_points) {
      if (!sp.fabric) continue;
      const an::ExponentialFit& f = sp.fabric->time.fit;
      auto ratio = [&](const RelaxationTime& r) {
        if (!f.quality.usable() || !r.fit.quality.usable()) return std::string("—");
        const double q = f.tau.value / r.fit.tau.value;
        return pm({q, q * std::hypot(f.tau.error / f.tau.value, r.fit.tau.error / r.fit.tau.value)},
                  2);
      };
      fabric.rows.push_back({sp.label, pm(sp.phi_g, 4), pm(bare(sp.fabric->first)),
                             fit_cell(f.quality, f.offset), fit_cell(f.quality, f.tau),
                             ratio(sp.tau1), ratio(sp.tau2)});
    }
    out.push_back(fabric);
    ReportTable axes{
        "fabric_axes_" + cell,
        "The principal axes of the central band's fabric through the relaxation, cell " + cell +
            " (eigen-decomposition of the half-period-mean fabric: anisotropy a = 2 (lambda_1 - "
            "lambda_2) and direction theta_a of the major axis along the new drive, -45 "
            "degrees in steady shear, +45 for the old structure; relaxed: the plateau's mean; "
            "the half turn: where a_s = 0 and the axis passes 0 or 90 degrees)",
        {"state point", "phi_G", "a at the first sample", "a minimum (at t)", "a relaxed",
         "theta_a at the first sample", "theta_a relaxed", "half turn (a_s = 0) at t",
         "half turn / tau_1", "turns through"},
        {}};
    for (const StatePointFit& sp : fits.state_points) {
      if (!sp.fabric || !sp.fabric->orientation) continue;
      const an::FabricOrientation& o = *sp.fabric->orientation;
      const an::ExponentialFit& t1 = sp.tau1.fit;
      const auto& boot = sp.fabric->orientation_bootstrap;
      // Which way the axis turns: the sign of a_n at the half turn, when it lies beyond two
      // of its bootstrap errors from 0 (or without a bootstrap, as measured).
      std::string turn = "—";
      if (std::isfinite(o.half_turn_normal)) {
        const an::BootstrapEstimate* e = boot ? &(*boot)[1] : nullptr;
        const bool resolved =
            !e || (e->quality.usable() && std::abs(o.half_turn_normal) > 2.0 * e->standard_error);
        const std::string a_n = e ? boot_cell(*e, 1) : pm(bare(o.half_turn_normal), 1);
        turn = !resolved                  ? "undetermined (a_n = " + a_n + ")"
               : o.half_turn_normal > 0.0 ? "0 degrees, horizontal (a_n = " + a_n + ")"
                                          : "90 degrees, vertical (a_n = " + a_n + ")";
      }
      axes.rows.push_back({sp.label, pm(sp.phi_g, 4), pm(bare(o.first_anisotropy), 2),
                           pm(bare(o.min_anisotropy), 2) + " (" + pm(bare(o.min_time), 1) + ")",
                           pm(bare(o.relaxed_anisotropy), 2), pm(bare(o.first_direction), 2),
                           pm(bare(o.relaxed_direction), 2),
                           boot ? boot_cell((*boot)[0], 2) : pm(bare(o.half_turn_time), 2),
                           t1.quality.usable() ? pm(bare(o.half_turn_time / t1.tau.value), 1) : "—",
                           turn});
    }
    if (!axes.rows.empty()) out.push_back(axes);
  }
  return out;
}

namespace {

/// One observable at one state point (or "all": a law over the state points), the
/// default's value and each variant's.
struct SensitivityRow {
  std::string observable, point;
  an::Estimate base;
  std::vector<an::Estimate> variants;
};
/// A cell's sensitivity: its variants (beside the default) and the rows.
struct Sensitivity {
  std::string cell;
  std::vector<std::string> variants;
  std::vector<SensitivityRow> rows;
};

std::vector<Sensitivity> sensitivity_rows(const std::vector<FitsDocument>& all) {
  std::vector<Sensitivity> out;
  for (const FitsDocument& base : all) {
    if (base.variant != "default") continue;
    Sensitivity sens;
    sens.cell = base.cell_name;
    std::vector<const FitsDocument*> others;
    for (const FitsDocument& f : all)
      if (f.cell_name == sens.cell && f.variant != "default") {
        others.push_back(&f);
        sens.variants.push_back(f.variant);
      }
    auto add_row = [&](const std::string& name, const std::string& point, auto&& get) {
      SensitivityRow r{name, point, get(base), {}};
      for (const FitsDocument* f : others) r.variants.push_back(get(*f));
      sens.rows.push_back(r);
    };
    // State points are matched by their label after the variant's name (a variant may
    // run a subset of them: "kn1e6/H1/phi_G=0.798" beside "default/H1/phi_G=0.798").
    auto key = [](const StatePointFit& sp) { return sp.label.substr(sp.label.find('/') + 1); };
    auto point_of = [&](const FitsDocument& f, const std::string& k) -> const StatePointFit* {
      for (const StatePointFit& sp : f.state_points)
        if (key(sp) == k) return &sp;
      return nullptr;
    };
    using Observable = an::Estimate (*)(const StatePointFit&);
    const std::pair<const char*, Observable> observables[] = {
        {"phi_c", [](const StatePointFit& sp) { return sp.phi_c; }},
        {"mu_c", [](const StatePointFit& sp) { return sp.mu_c; }},
        {"I_c", [](const StatePointFit& sp) { return sp.i_c; }},
        {"tau1",
         [](const StatePointFit& sp) {
           return sp.tau1.fit.quality.usable() ? sp.tau1.fit.tau : an::Estimate{};
         }},
        {"tau2", [](const StatePointFit& sp) {
           return sp.tau2.fit.quality.usable() ? sp.tau2.fit.tau : an::Estimate{};
         }}};
    for (const auto& q : observables)
      for (const StatePointFit& sp : base.state_points) {
        const std::string k = key(sp);
        add_row(q.first, k, [&](const FitsDocument& f) {
          const StatePointFit* p = point_of(f, k);
          return p ? q.second(*p) : an::Estimate{};
        });
      }
    using Law = an::Estimate (*)(const SteadyLaws&);
    const std::pair<const char*, Law> laws[] = {
        {"mu1",
         [](const SteadyLaws& s) {
           return s.mu_of_i.quality.usable() ? s.mu_of_i.mu1 : an::Estimate{};
         }},
        {"phi_star",
         [](const SteadyLaws& s) {
           return s.phi_of_i.quality.usable() ? s.phi_of_i.phi_max : an::Estimate{};
         }},
        {"m",
         [](const SteadyLaws& s) {
           return s.phi_of_i.quality.usable() ? s.phi_of_i.slope_m : an::Estimate{};
         }},
        {"phi_star_G", [](const SteadyLaws& s) {
           return s.phi_g_of_i_g.quality.usable() ? s.phi_g_of_i_g.phi_max : an::Estimate{};
         }}};
    for (const auto& law : laws)
      add_row(law.first, "all", [&](const FitsDocument& f) { return law.second(f.steady); });
    out.push_back(sens);
  }
  return out;
}

}  // namespace

std::vector<ReportTable> sensitivity_tables(const std::vector<FitsDocument>& all) {
  std::vector<ReportTable> out;
  for (const Sensitivity& sens : sensitivity_rows(all)) {
    ReportTable t{"sensitivity_" + sens.cell,
                  "Sensitivity, cell " + sens.cell +
                      ": each variant beside the default, (shift in combined errors)",
                  {"observable", "state point", "default"},
                  {}};
    for (const std::string& v : sens.variants) t.header.push_back(v);
    for (const SensitivityRow& r : sens.rows) {
      std::vector<std::string> row{r.observable, r.point, pm(r.base, 4)};
      for (const an::Estimate& e : r.variants) {
        std::string text = pm(e, 4);
        const double z = shift_in_errors(e, r.base);
        if (std::isfinite(z)) {
          char buf[32];
          std::snprintf(buf, sizeof buf, " (%+.1f)", z);
          text += buf;
        }
        row.push_back(text);
      }
      t.rows.push_back(row);
    }
    out.push_back(t);
  }
  return out;
}

std::string sensitivity_summary(const std::vector<FitsDocument>& all, const json& variants) {
  std::string md;
  for (const Sensitivity& sens : sensitivity_rows(all)) {
    md += "\n### What each variant moves, cell " + markdown_text(sens.cell) +
          "\n\nFrom the sensitivity table: the observables a variant shifts by more than two "
          "combined errors from the default's, largest first; the others agree within two.\n\n";
    for (std::size_t v = 0; v < sens.variants.size(); ++v) {
      std::string set;
      if (variants.is_array())
        for (const json& var : variants)
          if (var.value("name", "") == sens.variants[v] && var.contains("set"))
            for (const auto& [k, value] : var["set"].items())
              set += (set.empty() ? "" : ", ") + k + " = " + value.dump();
      std::vector<std::pair<double, std::string>> moved;
      std::size_t within = 0, missing = 0;
      for (const SensitivityRow& r : sens.rows) {
        const double z = shift_in_errors(r.variants[v], r.base);
        if (!std::isfinite(z)) {
          ++missing;
        } else if (std::abs(z) > 2.0) {
          char buf[64];
          std::snprintf(buf, sizeof buf, " by %+.1f", z);
          moved.push_back(
              {std::abs(z), r.observable + (r.point == "all" ? "" : " at " + r.point) + buf});
        } else {
          ++within;
        }
      }
      std::stable_sort(moved.begin(), moved.end(),
                       [](const auto& a, const auto& b) { return a.first > b.first; });
      std::string text;
      for (const auto& [z, what] : moved) text += (text.empty() ? "" : "; ") + what;
      md += "- **" + markdown_text(sens.variants[v]) + "**" +
            (set.empty() ? "" : " (" + markdown_text(set) + ")") + ": " +
            (moved.empty() ? std::string("moves nothing beyond two combined errors")
                           : "moves " + markdown_text(text)) +
            "; " + std::to_string(within) + " within two" +
            (missing ? ", " + std::to_string(missing) + " not measured in both" : "") + ".\n";
    }
  }
  return md;
}

std::string ladder_section(const std::vector<FitsDocument>& all,
                           const std::vector<std::string>& ladder,
                           std::vector<ReportTable>& tables) {
  if (ladder.empty()) return "";
  std::string md;
  std::string path;
  for (const std::string& rung : ladder) path += (path.empty() ? "" : " → ") + rung;
  const std::set<std::string> reversal_observables{"tau1", "tau2", "m", "phi_star_G"};
  for (const Sensitivity& sens : sensitivity_rows(all)) {
    // The rungs this cell has, in ladder order: "default" is the base, a variant its column.
    std::vector<std::string> rungs;
    std::vector<int> column;  // -1: the default
    for (const std::string& rung : ladder) {
      const auto it = std::find(sens.variants.begin(), sens.variants.end(), rung);
      if (rung != "default" && it == sens.variants.end()) continue;
      rungs.push_back(rung);
      column.push_back(rung == "default" ? -1 : static_cast<int>(it - sens.variants.begin()));
    }
    if (rungs.size() < 2) continue;
    auto value = [&](const SensitivityRow& r, std::size_t k) {
      return column[k] < 0 ? r.base : r.variants[static_cast<std::size_t>(column[k])];
    };
    ReportTable t{"ladder_" + sens.cell,
                  "Convergence along " + path + ", cell " + sens.cell +
                      ": each rung beside the last rung that measures the observable (ref), "
                      "(shift in combined errors)",
                  {"observable", "state point"},
                  {}};
    for (const std::string& rung : rungs) t.header.push_back(rung);
    // Per rung: the reversal (0) and steady (1) observables compared, and the shifts beyond two.
    struct Tally {
      std::size_t compared[2] = {0, 0};
      std::vector<std::pair<double, std::string>> beyond[2];
    };
    std::vector<Tally> tally(rungs.size());
    std::vector<std::size_t> reference_for(rungs.size(), 0);  // reversal rows it is the ref of
    for (const SensitivityRow& r : sens.rows) {
      std::size_t ref = rungs.size();
      for (std::size_t k = rungs.size(); k-- > 0;)
        if (std::isfinite(value(r, k).value)) {
          ref = k;
          break;
        }
      std::vector<std::string> row{r.observable, r.point};
      const int kind = reversal_observables.count(r.observable) ? 0 : 1;
      for (std::size_t k = 0; k < rungs.size(); ++k) {
        std::string text = pm(value(r, k), 4);
        if (k == ref) {
          text += " (ref)";
          if (kind == 0) ++reference_for[k];
        } else if (ref < rungs.size()) {
          const double z = shift_in_errors(value(r, k), value(r, ref));
          if (std::isfinite(z)) {
            char buf[32];
            std::snprintf(buf, sizeof buf, " (%+.1f)", z);
            text += buf;
            if (k < ref) {
              ++tally[k].compared[kind];
              if (std::abs(z) > 2.0) {
                std::snprintf(buf, sizeof buf, " by %+.1f", z);
                tally[k].beyond[kind].push_back(
                    {std::abs(z), r.observable + (r.point == "all" ? "" : " at " + r.point) + buf});
              }
            }
          }
        }
        row.push_back(text);
      }
      t.rows.push_back(row);
    }
    md += "\n### Convergence along " + markdown_text(path) + ", cell " + markdown_text(sens.cell) +
          "\n\nEach rung against the last rung of the ladder that measures the observable, in "
          "combined errors: first the reversal observables (tau_1, tau_2, m, phi\\*_G), then "
          "the steady ones (phi_c, mu_c, I_c, mu1, phi\\*).\n\n";
    // The verdict: the lowest rung from which every rung up the ladder that measures the
    // reversal observables agrees with the reference (a rung measuring none says nothing;
    // the stiffest that measures them agrees with itself).
    std::size_t lowest = rungs.size();
    bool compared = false;  // the verdict rests on a comparison, not on the reference alone
    for (std::size_t k = rungs.size(); k-- > 0;) {
      if (tally[k].compared[0] == 0 && reference_for[k] == 0) continue;
      if (!tally[k].beyond[0].empty()) break;
      lowest = k;
      compared = compared || tally[k].compared[0] > 0;
    }
    for (std::size_t k = 0; k + 1 < rungs.size(); ++k) {
      md += "- **" + markdown_text(rungs[k]) + "**:";
      for (int kind = 0; kind < 2; ++kind) {
        auto& beyond = tally[k].beyond[kind];
        std::stable_sort(beyond.begin(), beyond.end(),
                         [](const auto& a, const auto& b) { return a.first > b.first; });
        std::string text;
        for (const auto& [z, what] : beyond) text += (text.empty() ? "" : "; ") + what;
        md += std::string(kind == 0 ? " reversal" : "; steady") + " observables: " +
              (tally[k].compared[kind] == 0
                   ? std::string("none compared")
                   : (beyond.empty()
                          ? "all " + std::to_string(tally[k].compared[kind]) + " within two"
                          : std::to_string(beyond.size()) + " of " +
                                std::to_string(tally[k].compared[kind]) + " beyond two (" +
                                markdown_text(text) + ")"));
      }
      md += ".\n";
    }
    md += "\n" +
          (lowest == rungs.size() ? std::string("No rung measures the reversal observables.")
           : compared
               ? "Converged: from **" + markdown_text(rungs[lowest]) +
                     "** up, every rung's reversal observables agree with the reference within "
                     "two combined errors."
               : "Not converged below **" + markdown_text(rungs[lowest]) +
                     "**, the stiffest rung that measures the reversal observables: the rung "
                     "below it differs beyond two combined errors.") +
          "\n";
    tables.push_back(t);
  }
  return md;
}

json paper_values(const std::string& cell) {
  // Published values (data/paper-reference.json): mu(I) and phi(I) fits of the central
  // region, phi_G(I_G) of the cell.
  const json ref = json::parse(kPaperReference);
  const std::string c = cell == "H2" ? "H2" : "H1";
  json out = json::object();
  for (const auto& [key, v] : ref["values"].items()) out[key] = v[c];
  return out;
}

double shift_in_errors(const an::Estimate& v, const an::Estimate& ref) {
  return (v.value - ref.value) / std::hypot(v.error, ref.error);
}

std::string verdict(double value, double error, double paper) {
  if (!std::isfinite(value)) return "not measured";
  if (!(error > 0.0) || !std::isfinite(error)) return "measured, no error to judge by";
  const double n = std::abs(value - paper) / error;
  char buf[64];
  std::snprintf(buf, sizeof buf,
                n <= 2.0 ? "agrees within 2 sigma (%.1f sigma)" : "differs by %.1f sigma", n);
  return buf;
}

namespace {

std::string number(double v, const char* format = "%g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

ReportTable fidelity_table(const FitsDocument& fits, const std::string& cell,
                           const std::string& ref_cell) {
  const json ref = json::parse(kPaperReference);
  const json paper = paper_values(ref_cell);
  ReportTable t{"fidelity_" + cell,
                "Fidelity: granflow against the paper's numbers and claims, cell " + cell +
                    " against the paper's " + ref_cell +
                    " (the paper gives no errors: a verdict counts the difference in granflow's "
                    "standard errors)",
                {"claim", "paper", "granflow", "verdict"},
                {}};
  const SteadyLaws& st = fits.steady;
  auto fitted = [&](const char* name, const an::FitQuality& fit, const an::Estimate& e,
                    const char* key) {
    const double p = paper[key].get<double>();
    t.rows.push_back({name, number(p), fit_cell(fit, e),
                      fit.usable() ? verdict(e.value, e.error, p) : "not measured"});
  };
  fitted("mu1 (mu(I))", st.mu_of_i.quality, st.mu_of_i.mu1, "mu1");
  fitted("mu2 (mu(I))", st.mu_of_i.quality, st.mu_of_i.mu2, "mu2");
  fitted("I0 (mu(I))", st.mu_of_i.quality, st.mu_of_i.i0, "I0");
  fitted("phi* (phi(I))", st.phi_of_i.quality, st.phi_of_i.phi_max, "phi_star");
  fitted("m (phi(I))", st.phi_of_i.quality, st.phi_of_i.slope_m, "m");
  fitted("phi*_G (phi_G(I_G))", st.phi_g_of_i_g.quality, st.phi_g_of_i_g.phi_max, "phi_star_G");
  // The relaxations: every reversal state point with both times fitted.
  double sum_w = 0.0, sum_wr = 0.0, lo = HUGE_VAL, hi = -HUGE_VAL;
  double densest = -1.0, t_max_ratio = std::nan(""), t_max_error = std::nan("");
  std::size_t above = 0, maxima = 0, with_i = 0, finite = 0, both = 0;
  double i_lo = HUGE_VAL, i_hi = -HUGE_VAL;
  const an::Estimate& phi_star = st.phi_of_i.phi_max;
  const bool phi_star_known = st.phi_of_i.quality.usable();
  for (const StatePointFit& sp : fits.state_points) {
    if (sp.steady_only) continue;
    const an::ExponentialFit& t1 = sp.tau1.fit;
    const an::ExponentialFit& t2 = sp.tau2.fit;
    if (phi_star_known && sp.maximum.quality.usable()) {
      ++maxima;
      const bool over = sp.maximum.value > phi_star.value + 2.0 * phi_star.error;
      above += over;
      const an::Estimate& i = sp.i_c_at_maximum;
      if (std::isfinite(i.value)) {
        ++with_i;
        finite += i.value > 2.0 * i.error;
        both += over && i.value > 2.0 * i.error;
        i_lo = std::min(i_lo, i.value);
        i_hi = std::max(i_hi, i.value);
      }
    }
    if (!t1.quality.usable()) continue;
    const double a = t1.tau.value, ea = t1.tau.error;
    const double phi = sp.phi_g.value;
    if (phi > densest && sp.maximum.quality.usable()) {
      densest = phi;
      t_max_ratio = sp.maximum.time / a;
      t_max_error = t_max_ratio * ea / a;
    }
    if (!t2.quality.usable()) continue;
    const double b = t2.tau.value, eb = t2.tau.error;
    const double r = b / a, er = r * std::sqrt((ea / a) * (ea / a) + (eb / b) * (eb / b));
    if (!(er > 0.0) || !std::isfinite(r)) continue;
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    sum_w += 1.0 / (er * er);
    sum_wr += r / (er * er);
  }
  const json& claims = ref["claims"];
  const double ten = claims["tau2_over_tau1"]["value"].get<double>();
  if (sum_w > 0.0) {
    const double mean = sum_wr / sum_w, err = 1.0 / std::sqrt(sum_w);
    t.rows.push_back({"tau_2 / tau_1", "about " + number(ten),
                      number(lo, "%.2g") + " to " + number(hi, "%.2g") + " (weighted mean " +
                          number(mean, "%.3g") + " ± " + number(err, "%.2g") + ")",
                      verdict(mean, err, ten)});
  } else {
    t.rows.push_back({"tau_2 / tau_1", "about " + number(ten), "—", "not measured"});
  }
  const double three = claims["t_max_over_tau1"]["value"].get<double>();
  t.rows.push_back({"t_max / tau_1 at the densest state point", "about " + number(three),
                    std::isfinite(t_max_ratio)
                        ? number(t_max_ratio, "%.3g") + " ± " + number(t_max_error, "%.2g") +
                              " (phi_G " + number(densest, "%.4g") + ")"
                        : "—",
                    verdict(t_max_ratio, t_max_error, three)});
  for (const auto& [l, name] :
       {std::pair<const an::LineFit*, const char*>{
            &fits.laws.tau1_vs_distance, "tau_1 linear in phi*_G - phi_G, finite at phi*_G"},
        {&fits.laws.tau2_vs_distance_3_2,
         "tau_2 linear in (phi*_G - phi_G)^(3/2), finite at phi*_G"}}) {
    if (!fits.laws.fitted || !l->quality.usable()) {
      t.rows.push_back({name, "yes", "—", "not measured"});
      continue;
    }
    // Linear: the line's chi^2 probability with the taus' errors (the bootstrap's) at least
    // kLinearP, the usual 5 % test (no probability with two points or without errors).
    // Finite: the intercept two of its errors above zero.
    constexpr double kLinearP = 0.05;
    const double n = l->intercept.value / l->intercept.error;
    const double p = l->quality.p_value;
    const std::string finite = "intercept " + number(n, "%.1f") + " sigma " +
                               (n >= 2.0 ? "above 0" : "from 0: finiteness not shown");
    std::string verdict_text;
    if (std::isfinite(p) && p < kLinearP) {
      verdict_text = "differs: not linear (chi^2 p = " + number(p, "%.2g") + "); " + finite;
    } else if (!std::isfinite(p)) {
      verdict_text = (n >= 2.0 ? "finite at phi*_G (" + finite + ")" : finite) +
                     "; linearity not tested (" + std::to_string(l->quality.points) +
                     " state points)";
    } else if (n >= 2.0) {
      verdict_text = "agrees: linear (chi^2 p = " + number(p, "%.2g") + ") and finite at phi*_G (" +
                     finite + ")";
    } else {
      verdict_text = "linear (chi^2 p = " + number(p, "%.2g") + "); " + finite;
    }
    t.rows.push_back({name, "yes",
                      "slope " + pm(l->slope) + ", intercept " + pm(l->intercept) + ", r^2 " +
                          number(l->quality.r_squared, "%.3f") + ", " +
                          std::to_string(l->quality.points) + " state points",
                      verdict_text});
  }
  // Above phi* at finite I_c: the maximum more than two of phi*'s errors above it, I_c at
  // the maximum's sample more than two of its errors above zero.
  std::string at_i = i_lo <= i_hi
                         ? ", at I_c " + number(i_lo, "%.2g") + " to " + number(i_hi, "%.2g") +
                               " (" + std::to_string(finite) + " of " + std::to_string(with_i) +
                               " more than 2 errors above 0)"
                         : " (I_c at the maximum not recorded)";
  t.rows.push_back({"the maximum of phi_c lies above phi* (at finite I_c)", "yes",
                    maxima ? std::to_string(above) + " of " + std::to_string(maxima) +
                                 " state points above phi* by more than 2 of its errors" + at_i
                           : "—",
                    maxima == 0      ? "not measured"
                    : above == 0     ? "differs"
                    : both == maxima ? "agrees"
                    : above == maxima && with_i == 0
                        ? "agrees above phi*; I_c not measured"
                        : "partly (" + std::to_string(both) + " of " + std::to_string(maxima) +
                              " above phi* at finite I_c)"});
  // The second phase, over the state points in the tau laws (complete relaxations in the
  // phi_G range): mu_c on mu(I) when the departures are consistent with zero together
  // (chi^2 probability >= 0.05, as for the tau laws' lines) and resolved where mu_c itself
  // moves (on_law); phi_c off phi(I) at every state point.
  constexpr double kZeroP = 0.05;
  std::vector<an::Estimate> mu_departures;
  std::size_t judged = 0, mu_on = 0, mu_off = 0, phi_off = 0;
  double mu_bound = -HUGE_VAL, share_lo = HUGE_VAL, share_hi = -HUGE_VAL;
  for (const StatePointFit& sp : fits.state_points) {
    const std::optional<SecondPhaseVerdict> v = second_phase_verdict(sp);
    if (!v || !sp.in_laws) continue;
    const an::LawDepartures& d = sp.second_phase->departures;
    ++judged;
    mu_departures.push_back(estimate(d.mu_second));
    mu_on += v->mu == OnLaw::kOn;
    mu_off += v->mu == OnLaw::kOff;
    phi_off += v->phi == OnLaw::kOff;
    if (d.mu_ratio.quality.usable())
      mu_bound = std::max(mu_bound, std::abs(d.mu_ratio.value) + 2.0 * d.mu_ratio.standard_error);
    if (d.phi_share.quality.usable()) {
      share_lo = std::min(share_lo, d.phi_share.value);
      share_hi = std::max(share_hi, d.phi_share.value);
    }
  }
  const an::FitQuality zero = an::consistent_with_zero(mu_departures);
  const bool mu_consistent = zero.usable() && zero.p_value >= kZeroP;
  const std::string of = " of " + std::to_string(judged);
  std::string second = "—", second_verdict = "not measured";
  if (judged > 0) {
    second = "mu_c - mu(I_c) " +
             std::string(mu_consistent ? "consistent with 0" : "not consistent with 0") + " over " +
             std::to_string(judged) + " state points (chi^2 p = " + number(zero.p_value, "%.2g") +
             ")" +
             (std::isfinite(mu_bound)
                  ? ", below " + percent(mu_bound) + " of the first phase's departure (2 sigma)"
                  : std::string()) +
             ", following resolved (mu_c moving) at " + std::to_string(mu_on) + of +
             "; phi_c off phi(I) at " + std::to_string(phi_off) + of +
             (share_lo <= share_hi ? " (" + percent(share_lo) + " to " + percent(share_hi) +
                                         " of its relaxation off phi(I))"
                                   : std::string());
    const bool phi_agrees = phi_off == judged;
    second_verdict =
        phi_agrees && mu_consistent && mu_on == judged ? "agrees"
        : phi_agrees && mu_consistent && mu_on == 0
            ? "agrees for phi_c; mu_c consistent with mu(I), but it moves within its errors "
              "over the window at every state point: following not resolved"
        : phi_agrees && mu_consistent
            ? "agrees for phi_c; mu_c consistent with mu(I), its following resolved at " +
                  std::to_string(mu_on) + of + " (elsewhere mu_c moves within its errors)"
        : phi_off == 0 && !mu_consistent
            ? "differs"
            : "partly (phi_c off phi(I) at " + std::to_string(phi_off) + of + ", mu_c " +
                  (mu_consistent ? "consistent with" : "off") + " mu(I), off at " +
                  std::to_string(mu_off) + of + ")";
  }
  t.rows.push_back({"second phase: mu_c follows mu(I), phi_c does not follow phi(I)", "yes", second,
                    second_verdict});
  // The collapse: each state point's first phase on the one chi fitted to all of them, its
  // mean departure <Delta mu - chi(kappa)> consistent with 0 across the state points that
  // have one (chi^2 probability >= 0.05, less two dof for chi's a and b: approximate, as
  // chi is fitted to every sample of every first phase, weighted).
  const an::NonlocalCollapse& c = fits.collapse.fit;
  std::vector<an::Estimate> first_departures;
  for (const StatePointFit& sp : fits.state_points)
    if (sp.second_phase && sp.second_phase->nonlocal &&
        sp.second_phase->nonlocal->first_departure.quality.usable())
      first_departures.push_back(estimate(sp.second_phase->nonlocal->first_departure));
  const an::FitQuality on_curve = an::consistent_with_zero(first_departures, 2);
  std::string collapse_text =
      c.quality.usable()
          ? "chi = a kappa / (1 + b |kappa|) over " + std::to_string(fits.collapse.points) +
                " points, rms residual " + number(c.quality.rms_residual, "%.2g")
          : "not fitted: " + c.quality.reason;
  std::string collapse_verdict =
      !c.quality.usable()
          ? "not measured"
          : "not judged (the state points' departures from chi need a second-phase entry: "
            "fits.json second_phase.nonlocal)";
  if (c.quality.usable() && on_curve.usable()) {
    collapse_text += "; each state point's first-phase departure from chi: chi^2 " +
                     number(on_curve.chi_squared, "%.3g") + " for " + std::to_string(on_curve.dof) +
                     " dof (p = " + number(on_curve.p_value, "%.2g") + ")";
    collapse_verdict = on_curve.p_value >= kZeroP
                           ? "agrees for this height: one curve within the errors"
                           : "differs for this height: the state points lie off one curve "
                             "beyond their errors";
  } else if (c.quality.usable() && !first_departures.empty()) {
    collapse_verdict = "not judged: " + on_curve.reason;
  }
  t.rows.push_back(
      {"Delta mu collapses on chi(kappa) in the first phase", "yes (both heights)", collapse_text,
       collapse_verdict + "; across heights: the cells' joint table (a study of both cells)"});
  // The first phase only: over the same state points, kappa in the second-phase window and
  // Delta mu against chi's prediction there (nonlocality_verdict).
  std::size_t tested = 0, kappa_nonzero = 0, off_chi = 0, local = 0, nonlocal = 0;
  double kappa_lo = HUGE_VAL, kappa_hi = -HUGE_VAL, ratio_hi = -HUGE_VAL;
  for (const StatePointFit& sp : fits.state_points) {
    const std::optional<Nonlocality> v = nonlocality_verdict(sp);
    if (!v || !sp.in_laws) continue;
    const an::SecondPhaseNonlocality& n = *sp.second_phase->nonlocal;
    ++tested;
    kappa_nonzero += resolved(n.kappa_second);
    off_chi += *v == Nonlocality::kLocal || *v == Nonlocality::kNeither;
    local += *v == Nonlocality::kLocal;
    nonlocal += *v == Nonlocality::kNonlocal;
    kappa_lo = std::min(kappa_lo, n.kappa_second.value);
    kappa_hi = std::max(kappa_hi, n.kappa_second.value);
    if (n.kappa_ratio.quality.usable()) ratio_hi = std::max(ratio_hi, n.kappa_ratio.value);
  }
  // The claim is the departure from chi where kappa does not vanish; whether Delta mu also
  // stays at its plateau value is the second-phase row's question (mu_c on mu(I)).
  std::string only = "—", only_verdict = "not measured";
  if (tested > 0) {
    const std::string among = " of " + std::to_string(tested);
    const std::size_t unresolved = tested - off_chi - nonlocal;
    only = "second-phase kappa " + number(kappa_lo, "%.2g") + " to " + number(kappa_hi, "%.2g") +
           " (nonzero by more than 2 errors at " + std::to_string(kappa_nonzero) + among +
           (std::isfinite(ratio_hi) ? "; at most " + percent(ratio_hi) + " of the first phase's"
                                    : std::string()) +
           "); Delta mu off chi(kappa) by more than 2 errors at " + std::to_string(off_chi) +
           among + " (at its plateau value there at " + std::to_string(local) +
           "), on chi(kappa) at " + std::to_string(nonlocal) + ", not resolved at " +
           std::to_string(unresolved);
    only_verdict = nonlocal > 0 ? "differs (on chi(kappa) in the second phase at " +
                                      std::to_string(nonlocal) + among + ")"
                   : off_chi == tested && kappa_nonzero == tested ? "agrees"
                   : off_chi == tested ? "agrees for Delta mu (kappa nonzero at " +
                                             std::to_string(kappa_nonzero) + among + ")"
                   : off_chi > 0 ? "agrees where resolved (" + std::to_string(off_chi) + among +
                                       "; elsewhere chi's prediction lies within the errors)"
                                 : "not resolved (chi's prediction within the errors)";
  }
  t.rows.push_back({"second phase: kappa nonzero but Delta mu off chi(kappa) (first phase only)",
                    "yes", only, only_verdict});
  return t;
}

}  // namespace granflow::workflow
