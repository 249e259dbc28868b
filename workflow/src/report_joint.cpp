// The cells of a study side by side (the paper's two heights, report_parts.hpp): the steady
// laws per cell and over all cells, the non-local collapse per cell and pooled, the tau laws
// per cell, and the figures that put the cells on the same axes (the paper's fig. 5 with
// both heights; fig. 3's laws and fig. 4c's collapse across heights).
#include <gsl/gsl_cdf.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <utility>

#include "granflow/analysis/scaling.hpp"
#include "granflow/workflow/csv.hpp"
#include "granflow/workflow/report.hpp"
#include "granflow/workflow/report_data.hpp"
#include "granflow/workflow/report_html.hpp"
#include "report_parts.hpp"

namespace granflow::workflow {

using json = nlohmann::json;
namespace an = granflow::analysis;

namespace {

/// |a - b| in their combined error, "—" when either is missing.
std::string apart(const an::Estimate& a, const an::Estimate& b) {
  const double z = std::abs(shift_in_errors(a, b));
  if (!std::isfinite(z)) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", z);
  return buf;
}

/// Two fits' parameters against each other: chi^2 = d^T (C1 + C2)^-1 d for their
/// differences d, C the fits' covariances (row-major n x n), n dof, its probability Q. Their
/// parameters one by one say little when they are strongly correlated (a and b of the
/// collapse: 0.96 in the quick study; mu2 and I0 of mu(I)). Not usable without both
/// covariances (or when their sum is not positive definite).
an::FitQuality chi_difference(const std::vector<double>& x, const std::vector<double>& y,
                              const std::vector<double>& cx, const std::vector<double>& cy) {
  an::FitQuality q;
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  Eigen::VectorXd d(n);
  Eigen::MatrixXd c(n, n);
  bool finite = true;
  for (Eigen::Index i = 0; i < n; ++i) {
    d(i) = y[i] - x[i];
    for (Eigen::Index j = 0; j < n; ++j) {
      c(i, j) = cx[i * n + j] + cy[i * n + j];
      finite = finite && std::isfinite(c(i, j));
    }
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (!finite || !d.allFinite() || llt.info() != Eigen::Success) {
    q.status = an::FitStatus::kInvalidInput;
    q.reason = "the covariance of the parameters is not known for both fits";
    return q;
  }
  q.status = an::FitStatus::kOk;
  q.points = q.dof = static_cast<std::size_t>(n);
  q.chi_squared = d.dot(llt.solve(d));
  q.p_value = gsl_cdf_chisq_Q(q.chi_squared, static_cast<double>(n));
  return q;
}

/// The covariance of a collapse's (a, b): the bootstrap's over half periods when \a bootstrap
/// (its use then needs both cells' bootstraps usable), else the fit's.
std::vector<double> collapse_covariance(const CollapseFit& c, bool bootstrap) {
  if (bootstrap) {
    const an::CollapseBootstrap& b = *c.bootstrap;
    return {b.a_error * b.a_error, b.covariance_ab, b.covariance_ab, b.b_error * b.b_error};
  }
  const an::NonlocalCollapse& f = c.fit;
  return {f.a.error * f.a.error, f.covariance_ab, f.covariance_ab, f.b.error * f.b.error};
}

/// True when both cells' collapses have a usable bootstrap of a and b.
bool both_bootstrapped(const CollapseFit& x, const CollapseFit& y) {
  return x.bootstrap && x.bootstrap->quality.usable() && y.bootstrap &&
         y.bootstrap->quality.usable();
}

/// The two heights' chi = a kappa / (1 + b |kappa|) against each other (2 dof), with the
/// bootstrap's covariances when both cells have them, else the fits'.
an::FitQuality chi_difference(const CollapseFit& x, const CollapseFit& y) {
  const bool boot = both_bootstrapped(x, y);
  return chi_difference({x.fit.a.value, x.fit.b.value}, {y.fit.a.value, y.fit.b.value},
                        collapse_covariance(x, boot), collapse_covariance(y, boot));
}

/// The paper's claims across heights (data/paper-reference.json), for cells named H1 and
/// H2: one mu(I) and one m for both, phi* and phi*_G higher in the taller cell by the paper's
/// differences, the collapse across heights, tau laws that depend on H.
ReportTable fidelity_cells(const FitsDocument& h1, const FitsDocument& h2,
                           const PooledSteadyLaws& pooled, const an::NonlocalCollapse& collapse) {
  const json p1 = paper_values("H1"), p2 = paper_values("H2");
  ReportTable t{"fidelity_cells",
                "Fidelity across heights: the paper's claims about H1 and H2 together (its "
                "values carry no errors: a verdict counts granflow's standard errors)",
                {"claim", "paper", "granflow", "verdict"},
                {}};
  auto fmt = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  const an::MuOfIFit& mu = pooled.mu_of_i;
  for (const auto& [name, e, key] : {std::tuple<const char*, an::Estimate, const char*>{
                                         "mu1, both heights pooled", mu.mu1, "mu1"},
                                     {"mu2, both heights pooled", mu.mu2, "mu2"},
                                     {"I0, both heights pooled", mu.i0, "I0"}})
    t.rows.push_back(
        {name, fmt(p1[key].get<double>()), fit_cell(mu.quality, e),
         mu.quality.usable() ? verdict(e.value, e.error, p1[key].get<double>()) : "not measured"});
  // The same law in both cells: their fits' (mu1, mu2, I0) together with their covariances
  // (3 dof; mu2 and I0 are strongly correlated), apart in sigma one by one beside it, and
  // alone when a cell's fits.json lacks the covariance.
  {
    const an::MuOfIFit &a = h1.steady.mu_of_i, &b = h2.steady.mu_of_i;
    double worst = an::kNaN;
    if (a.quality.usable() && b.quality.usable())
      for (const auto& [x, y] : {std::pair{a.mu1, b.mu1}, {a.mu2, b.mu2}, {a.i0, b.i0}}) {
        const double z = std::abs(shift_in_errors(x, y));
        worst = std::isnan(worst) ? z : std::max(worst, z);
      }
    const an::FitQuality joint = std::isfinite(worst)
                                     ? chi_difference({a.mu1.value, a.mu2.value, a.i0.value},
                                                      {b.mu1.value, b.mu2.value, b.i0.value},
                                                      {a.covariance.begin(), a.covariance.end()},
                                                      {b.covariance.begin(), b.covariance.end()})
                                     : an::FitQuality{};
    char buf[200];
    std::string v;
    if (!std::isfinite(worst)) {
      v = "not measured";
    } else if (joint.usable()) {
      std::snprintf(buf, sizeof buf,
                    "mu1, mu2, I0 of the heights together: chi^2 %.3g for 3 dof (p = %.2g) with "
                    "their covariances (apart: %.1f sigma at most)",
                    joint.chi_squared, joint.p_value, worst);
      v = joint.p_value >= 0.05 ? "agrees (the heights' mu(I) consistent, p >= 0.05)"
                                : "differs (the heights' mu(I) apart, p < 0.05)";
    } else {
      std::snprintf(buf, sizeof buf,
                    "largest difference of mu1, mu2, I0: %.1f sigma (their covariance not known)",
                    worst);
      v = worst <= 2.0 ? "agrees (within 2 sigma)" : "differs";
    }
    t.rows.push_back({"one mu(I) for both heights", "yes", std::isfinite(worst) ? buf : "—", v});
  }
  const an::CommonSlopePackingFit& phi = pooled.phi_of_i;
  t.rows.push_back({"m, one slope for both heights (a phi* each)", fmt(p1["m"].get<double>()),
                    fit_cell(phi.quality, phi.slope_m),
                    phi.quality.usable()
                        ? verdict(phi.slope_m.value, phi.slope_m.error, p1["m"].get<double>())
                        : "not measured"});
  auto rise = [&](const char* name, const an::PackingLawFit& a, const an::PackingLawFit& b,
                  const char* key) {
    const double paper = p2[key].get<double>() - p1[key].get<double>();
    if (!a.quality.usable() || !b.quality.usable()) {
      t.rows.push_back({name, "+" + fmt(paper), "—", "not measured"});
      return;
    }
    const an::Estimate d{b.phi_max.value - a.phi_max.value,
                         std::hypot(a.phi_max.error, b.phi_max.error)};
    t.rows.push_back({name, "+" + fmt(paper), pm(d, 4), verdict(d.value, d.error, paper)});
  };
  rise("phi*(H2) - phi*(H1)", h1.steady.phi_of_i, h2.steady.phi_of_i, "phi_star");
  rise("phi*_G(H2) - phi*_G(H1)", h1.steady.phi_g_of_i_g, h2.steady.phi_g_of_i_g, "phi_star_G");
  {
    const an::NonlocalCollapse &a = h1.collapse.fit, &b = h2.collapse.fit;
    std::string text = "—", v = "not measured";
    if (a.quality.usable() && b.quality.usable() && collapse.quality.usable()) {
      // The errors over half periods when both cells have them (the fits' own treat the
      // first-phase samples along t as independent), one by one as together.
      const bool boot = both_bootstrapped(h1.collapse, h2.collapse);
      auto with_errors = [boot](const an::Estimate& e, double bootstrap_error) {
        return an::Estimate{e.value, boot ? bootstrap_error : e.error};
      };
      double worst = 0.0;
      for (const auto& [x, y] :
           {std::pair{with_errors(a.a, boot ? h1.collapse.bootstrap->a_error : 0.0),
                      with_errors(b.a, boot ? h2.collapse.bootstrap->a_error : 0.0)},
            {with_errors(a.b, boot ? h1.collapse.bootstrap->b_error : 0.0),
             with_errors(b.b, boot ? h2.collapse.bootstrap->b_error : 0.0)}})
        worst = std::max(worst, std::abs(shift_in_errors(x, y)));
      const an::FitQuality joint = chi_difference(h1.collapse, h2.collapse);
      char buf[300];
      if (joint.usable()) {
        std::snprintf(buf, sizeof buf,
                      "a, b of the heights together: chi^2 %.3g for 2 dof (p = %.2g) with their "
                      "%s covariances (apart: %.1f sigma at most); rms scatter %.3g (H1), %.3g "
                      "(H2), %.3g pooled",
                      joint.chi_squared, joint.p_value, boot ? "bootstrap (half periods)" : "fits'",
                      worst, a.scatter, b.scatter, collapse.scatter);
        v = joint.p_value >= 0.05 ? "agrees (the heights' chi consistent, p >= 0.05)"
                                  : "differs (the heights' chi apart, p < 0.05)";
      } else {
        std::snprintf(buf, sizeof buf,
                      "a, b of the heights %.1f sigma apart at most (their covariance not "
                      "known); rms scatter %.3g (H1), %.3g (H2), %.3g pooled",
                      worst, a.scatter, b.scatter, collapse.scatter);
        v = worst <= 2.0 ? "agrees (the heights' chi within 2 sigma)" : "differs";
      }
      text = buf;
    }
    t.rows.push_back({"Delta mu collapses on one chi(kappa) across heights", "yes", text, v});
  }
  {
    std::string text = "—";
    const TauLaws &a = h1.laws, &b = h2.laws;
    if (a.fitted && b.fitted && a.tau2_vs_distance_3_2.quality.usable() &&
        b.tau2_vs_distance_3_2.quality.usable() && a.tau1_vs_distance.quality.usable() &&
        b.tau1_vs_distance.quality.usable()) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "slopes %s apart (tau_1), %s apart (tau_2) in sigma",
                    apart(a.tau1_vs_distance.slope, b.tau1_vs_distance.slope).c_str(),
                    apart(a.tau2_vs_distance_3_2.slope, b.tau2_vs_distance_3_2.slope).c_str());
      text = buf;
    }
    t.rows.push_back({"the tau laws depend on H", "yes (\"generally\")", text,
                      text == "—" ? "not measured" : "measured (no criterion in the paper)"});
  }
  return t;
}

}  // namespace

PooledSteadyLaws pooled_steady_laws(const std::vector<const FitsDocument*>& cells) {
  std::vector<an::SteadyLawPoint> points;
  std::vector<std::vector<an::SteadyLawPoint>> per_cell;
  for (const FitsDocument* f : cells) {
    per_cell.emplace_back();
    for (const StatePointFit& sp : f->state_points)
      per_cell.back().push_back({sp.i_c, sp.mu_c, sp.phi_c, sp.i_c_mean_normal_stress, sp.i_g,
                                 sp.phi_g, sp.in_phi_g_range,
                                 !sp.in_phi_g_range && f->steady.loose_points_in_mu_fit &&
                                     sp.phi_g.value < f->steady.phi_g_range[0]});
    points.insert(points.end(), per_cell.back().begin(), per_cell.back().end());
  }
  return {an::fit_steady_laws(points).mu_of_i, an::fit_cells_packing_law(per_cell)};
}

an::NonlocalCollapse pooled_collapse_fit(const std::vector<std::string>& fit_dirs,
                                         const FileSystem& fs) {
  // State points numbered across the cells.
  an::CollapsePoints out;
  std::size_t offset = 0;
  for (const std::string& dir : fit_dirs) {
    const std::string path = dir + "/collapse.csv";
    const Table t = parse_csv(fs.read(path), path);
    const auto sp = t.numbers("state_point"), kappa = t.numbers("kappa"),
               dmu = t.numbers("delta_mu"), sem = t.numbers("delta_mu_sem");
    std::size_t most = 0;
    for (std::size_t r = 0; r < kappa.size(); ++r) {
      out.kappa.push_back(kappa[r]);
      out.delta_mu.push_back(dmu[r]);
      out.delta_mu_error.push_back(sem[r]);
      out.state_point.push_back(offset + static_cast<std::size_t>(sp[r]));
      most = std::max(most, static_cast<std::size_t>(sp[r]) + 1);
    }
    offset += most;
  }
  // The fit takes errors only when every point has one.
  for (double e : out.delta_mu_error)
    if (!std::isfinite(e)) {
      out.delta_mu_error.clear();
      break;
    }
  return an::fit_nonlocal_collapse(out);
}

std::string joint_cells_section(const std::vector<FitsDocument>& all,
                                const std::vector<std::string>& all_dirs, const std::string& out,
                                bool figures, bool with_paper, FileSystem& fs,
                                std::vector<ReportTable>& tables) {
  std::vector<const FitsDocument*> cells;
  std::vector<std::string> dirs;
  for (std::size_t k = 0; k < all.size(); ++k)
    if (all[k].variant_name() == "default" && all[k].has_reversals()) {
      cells.push_back(&all[k]);
      dirs.push_back(all_dirs[k]);
    }
  if (cells.size() < 2) return "";
  const PooledSteadyLaws pooled = pooled_steady_laws(cells);
  const an::NonlocalCollapse collapse = pooled_collapse_fit(dirs, fs);
  const bool pair = cells.size() == 2;
  ReportTable t{"joint_cells",
                "The cells together: each cell's fits, the fit over the pooled state points of "
                "all cells (for the laws the paper takes as common to both heights), and" +
                    std::string(pair ? " how far the two cells' values lie apart in their "
                                       "combined errors"
                                     : ""),
                {"quantity"},
                {}};
  for (const FitsDocument* f : cells) t.header.push_back(f->cell);
  t.header.push_back("all cells");
  if (pair) t.header.push_back("cells apart (sigma)");
  auto row = [&](const std::string& name, auto&& get, const std::string& pooled_text) {
    std::vector<std::string> r{name};
    std::vector<an::Estimate> v;
    for (const FitsDocument* f : cells) {
      v.push_back(get(*f));
      r.push_back(pm(v.back(), 4));
    }
    r.push_back(pooled_text);
    if (pair) r.push_back(apart(v[0], v[1]));
    t.rows.push_back(r);
  };
  auto usable = [](const an::FitQuality& q, const an::Estimate& e) {
    return q.usable() ? e : an::Estimate{};
  };
  const an::MuOfIFit& mu = pooled.mu_of_i;
  row(
      "mu1",
      [&](const FitsDocument& f) { return usable(f.steady.mu_of_i.quality, f.steady.mu_of_i.mu1); },
      fit_cell(mu.quality, mu.mu1));
  row(
      "mu2",
      [&](const FitsDocument& f) { return usable(f.steady.mu_of_i.quality, f.steady.mu_of_i.mu2); },
      fit_cell(mu.quality, mu.mu2));
  row(
      "I0",
      [&](const FitsDocument& f) { return usable(f.steady.mu_of_i.quality, f.steady.mu_of_i.i0); },
      fit_cell(mu.quality, mu.i0));
  // phi(I) pooled: a phi* of each cell's own (the paper's heights differ by 0.005) and one m.
  const an::CommonSlopePackingFit& phi = pooled.phi_of_i;
  std::string phi_stars = "per cell with the common m:";
  for (std::size_t k = 0; k < cells.size(); ++k)
    phi_stars += (k ? "; " : " ") + pm(phi.phi_max[k], 4);
  row(
      "phi*",
      [&](const FitsDocument& f) {
        return usable(f.steady.phi_of_i.quality, f.steady.phi_of_i.phi_max);
      },
      phi.quality.usable() ? phi_stars : fit_cell(phi.quality, {}));
  row(
      "m",
      [&](const FitsDocument& f) {
        return usable(f.steady.phi_of_i.quality, f.steady.phi_of_i.slope_m);
      },
      fit_cell(phi.quality, phi.slope_m));
  // The global law depends on the height (the paper gives phi*_G per height): per cell only.
  row(
      "phi*_G",
      [&](const FitsDocument& f) {
        return usable(f.steady.phi_g_of_i_g.quality, f.steady.phi_g_of_i_g.phi_max);
      },
      "per cell");
  row(
      "chi = c kappa: c",
      [&](const FitsDocument& f) {
        return usable(f.collapse.fit.linear_quality, f.collapse.fit.linear_slope);
      },
      fit_cell(collapse.linear_quality, collapse.linear_slope));
  // a and b with their errors over half periods when every cell has them (as fidelity_cells
  // compares them), else the fits' own.
  bool boot = true;
  for (const FitsDocument* f : cells)
    boot = boot && f->collapse.bootstrap && f->collapse.bootstrap->quality.usable();
  auto chi_parameter = [&](bool is_a) {
    return [is_a, boot, &usable](const FitsDocument& f) {
      const an::NonlocalCollapse& c = f.collapse.fit;
      an::Estimate e = usable(c.quality, is_a ? c.a : c.b);
      if (boot) e.error = is_a ? f.collapse.bootstrap->a_error : f.collapse.bootstrap->b_error;
      return e;
    };
  };
  row(std::string("chi = a kappa / (1 + b abs(kappa)): a") +
          (boot ? " (errors: bootstrap over half periods)" : ""),
      chi_parameter(true), fit_cell(collapse.quality, collapse.a));
  row("chi: b", chi_parameter(false), fit_cell(collapse.quality, collapse.b));
  // The tau laws are measured from each cell's own phi*_G: per cell.
  auto law = [&](const an::LineFit TauLaws::*which, bool slope) {
    return [which, slope](const FitsDocument& f) {
      const an::LineFit& l = f.laws.*which;
      return f.laws.fitted && l.quality.usable() ? (slope ? l.slope : l.intercept) : an::Estimate{};
    };
  };
  row("tau_1 = A + B (phi*_G - phi_G): B", law(&TauLaws::tau1_vs_distance, true), "per cell");
  row("tau_1: A", law(&TauLaws::tau1_vs_distance, false), "per cell");
  row("tau_2 = A + B (phi*_G - phi_G)^(3/2): B", law(&TauLaws::tau2_vs_distance_3_2, true),
      "per cell");
  row("tau_2: A", law(&TauLaws::tau2_vs_distance_3_2, false), "per cell");
  {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f", collapse.scatter);
    std::vector<std::string> r{"collapse scatter (rms of Delta mu - chi)"};
    for (const FitsDocument* f : cells) {
      char b2[64];
      std::snprintf(b2, sizeof b2, "%.4f", f->collapse.fit.scatter);
      r.push_back(std::isfinite(f->collapse.fit.scatter) ? b2 : "—");
    }
    r.push_back(std::isfinite(collapse.scatter) ? buf : "—");
    if (pair) r.push_back("");
    t.rows.push_back(r);
  }
  tables.push_back(t);
  const FitsDocument *h1 = nullptr, *h2 = nullptr;
  for (const FitsDocument* f : cells) {
    if (f->manifest_cell() == "H1") h1 = f;
    if (f->manifest_cell() == "H2") h2 = f;
  }
  if (h1 && h2 && with_paper) tables.push_back(fidelity_cells(*h1, *h2, pooled, collapse));
  std::string md =
      "\n### The cells together\n\nEach cell's fits beside those over the pooled state points "
      "(table *" +
      markdown_text(t.caption.substr(0, t.caption.find(':'))) +
      "*): a law common to the heights has pooled values within the cells' errors and a "
      "collapse scatter over the pooled points no larger than each cell's.\n\n";
  if (!figures) return md;
  // The figures read the cells' own data files (steady_<cell>.csv, collapse_<cell>.csv),
  // written beside them by the cells' figures.
  const std::string common = "set datafile separator ','\nset key outside right\nset grid\n";
  const char* points[] = {"pt 7", "pt 9", "pt 5", "pt 11", "pt 13", "pt 3"};
  auto each = [&](const std::string& file, const std::string& cols, const std::string& style) {
    std::string p;
    for (std::size_t k = 0; k < cells.size(); ++k)
      p += (k ? ", " : "") + std::string("'") + file + "_" + cells[k]->cell + ".csv' using " +
           cols + " " + style + " " + points[k % 6] + " lc " + std::to_string(k + 1) + " title '" +
           cells[k]->cell + "'";
    return p;
  };
  bool ok = true;
  auto draw = [&](const std::string& name, const std::string& body, int w, int h) {
    ok = plot_figure(out, name, body, fs, w, h) && ok;
  };
  // The fitted curves as gnuplot expressions in x, and a cell's curve in the cell's colour.
  auto mu_curve = [](double mu1, double mu2, double i0) {
    return num(mu1) + " + (" + num(mu2) + "-" + num(mu1) + ")/(1+" + num(i0) + "/x)";
  };
  auto line_curve = [](double intercept, double slope) {
    return num(intercept) + " + " + num(slope) + "*x";
  };
  auto in_colour = [](std::size_t k, const std::string& curve) {
    return ", " + curve + " with lines lc " + std::to_string(k + 1) + " notitle";
  };
  std::string tau1_lines, tau2_lines, mu_lines, phi_lines;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const FitsDocument& c = *cells[k];
    for (const auto& [l, lines] : {std::pair{&c.laws.tau1_vs_distance, &tau1_lines},
                                   {&c.laws.tau2_vs_distance_3_2, &tau2_lines}})
      if (c.laws.fitted && l->quality.usable())
        *lines += in_colour(k, line_curve(l->intercept.value, l->slope.value));
    const an::MuOfIFit& m = c.steady.mu_of_i;
    if (m.quality.usable())
      mu_lines += in_colour(k, mu_curve(m.mu1.value, m.mu2.value, m.i0.value));
    const an::PackingLawFit& p = c.steady.phi_of_i;
    if (p.quality.usable())
      phi_lines += in_colour(k, line_curve(p.phi_max.value, -p.slope_m.value));
  }
  // A panel needs one point to plot: the cells' steady_<cell>.csv hold a tau where it is
  // usable and enters the laws.
  auto any_tau = [&](const RelaxationTime StatePointFit::*tau) {
    for (const FitsDocument* f : cells)
      for (const StatePointFit& sp : f->state_points)
        if (sp.in_laws && (sp.*tau).fit.quality.usable() && std::isfinite((sp.*tau).fit.tau.value))
          return true;
    return false;
  };
  auto panel = [&](bool any, const std::string& cols, const std::string& lines,
                   const std::string& name) {
    return any ? "set xrange [0:*]\nset yrange [0:*]\nplot " +
                     each("steady", cols, "with yerrorbars") + lines + "\n"
               : placeholder_plot("no usable " + name);
  };
  draw("tau_cells",
       common +
           "set multiplot layout 1,2\nset key top left\nset xlabel '{/Symbol f}*_G - {/Symbol "
           "f}_G'\nset ylabel '{/Symbol t}_1 {/Symbol g}_w'\n" +
           panel(any_tau(&StatePointFit::tau1), "5:6:7", tau1_lines, "{/Symbol t}_1") +
           "set xlabel '({/Symbol f}*_G - {/Symbol f}_G)^{3/2}'\nset ylabel '{/Symbol t}_2 "
           "{/Symbol g}_w'\n" +
           panel(any_tau(&StatePointFit::tau2), "($5**1.5):8:9", tau2_lines, "{/Symbol t}_2") +
           "unset multiplot\n",
       960, 420);
  md += figure_markdown("tau_cells",
                        "Fig. 5 with every cell: tau_1 against phi*_G - phi_G and tau_2 against "
                        "(phi*_G - phi_G)^(3/2), each cell from its own phi*_G, with its linear "
                        "fits");
  std::string chi;
  if (collapse.quality.usable())
    chi = ", " + num(collapse.a.value) + "*x/(1+" + num(collapse.b.value) +
          "*abs(x)) with lines lw 2 lc 'black' title 'pooled {/Symbol c}({/Symbol k})'";
  std::size_t collapse_points = 0;
  for (const FitsDocument* f : cells) collapse_points += f->collapse.points;
  draw("collapse_cells",
       common + "set xlabel '{/Symbol k}'\nset ylabel '{/Symbol D}{/Symbol m}'\nset samples 400\n" +
           (collapse_points > 0
                ? "plot " + each("collapse", "3:4", "with points ps 0.6") + chi + "\n"
                : placeholder_plot("no first-phase points")),
       720, 480);
  md += figure_markdown("collapse_cells",
                        "Fig. 4c with every cell: Delta mu against kappa in the first phase, one "
                        "colour per cell, and chi(kappa) fitted to the pooled points");
  const json paper = paper_values("H1");
  mu_lines = (with_paper ? ", " +
                               mu_curve(paper["mu1"].get<double>(), paper["mu2"].get<double>(),
                                        paper["I0"].get<double>()) +
                               " with lines lw 2 lc 'black' title 'paper {/Symbol m}(I)'"
                         : std::string()) +
             (mu.quality.usable() ? ", " + mu_curve(mu.mu1.value, mu.mu2.value, mu.i0.value) +
                                        " with lines lw 2 dt 2 lc 'red' title 'pooled fit'"
                                  : std::string()) +
             mu_lines;
  // The pooled phi(I): each cell's phi* with the common m, dashed in the cell's colour.
  if (phi.quality.usable())
    for (std::size_t k = 0; k < cells.size(); ++k)
      phi_lines += ", " + line_curve(phi.phi_max[k].value, -phi.slope_m.value) +
                   " with lines lw 2 dt 2 lc " + std::to_string(k + 1) +
                   (k ? " notitle" : " title 'pooled fit (one m)'");
  draw("steady_cells",
       common +
           "set multiplot layout 1,2\nset key bottom right\nset xrange [0:*]\nset xlabel "
           "'I_c'\nset ylabel '{/Symbol m}_c'\nplot " +
           each("steady", "1:2", "with points ps 1.2") + mu_lines +
           "\nset key top right\nset ylabel '{/Symbol f}_c'\nplot " +
           each("steady", "1:3", "with points ps 1.2") + phi_lines + "\nunset multiplot\n",
       960, 420);
  md += figure_markdown("steady_cells",
                        "The steady mu(I) and phi(I) of every cell (one colour per cell, each "
                        "cell's fits in its colour) with the fits over the pooled points, "
                        "dashed: mu(I) in red, phi(I) with each cell's phi* and one m in the "
                        "cell's colour; the paper's mu(I) in black");
  if (!ok) md += "*gnuplot failed on some of these figures; the table is complete.*\n\n";
  return md;
}

}  // namespace granflow::workflow
