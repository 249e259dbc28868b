// The report task: tables, figures, report.md and report.html (report.hpp).
#include "granflow/workflow/report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/paper_reference.hpp"
#include "granflow/workflow/build_info.hpp"
#include "granflow/workflow/crosscheck_task.hpp"
#include "granflow/workflow/csv.hpp"
#include "granflow/workflow/report_data.hpp"
#include "granflow/workflow/report_html.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

/// "0.277 ± 0.004" from {value, error}, or the status when the value is missing.
std::string pm(const json& e, int digits = 3, const std::string& missing = "—") {
  if (!e.contains("value") || e["value"].is_null()) return missing;
  char buf[64];
  if (e["error"].is_null())
    std::snprintf(buf, sizeof buf, "%.*g", digits + 1, e["value"].get<double>());
  else
    std::snprintf(buf, sizeof buf, "%.*g ± %.2g", digits + 1, e["value"].get<double>(),
                  e["error"].get<double>());
  return buf;
}

std::string fit_cell(const json& fit, const json& e) {
  return fit["quality"]["usable"].get<bool>()
             ? pm(e)
             : "not fitted: " + fit["quality"]["status"].get<std::string>();
}

/// A table kept as rows of cells, written as Markdown, CSV and LaTeX (booktabs).
struct ReportTable {
  std::string name, caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string markdown() const {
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
  std::string csv() const {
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
  std::string latex() const {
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
};

bool have_gnuplot() { return on_path("gnuplot"); }

/// Runs a gnuplot script once for SVG and once for PNG; false if gnuplot failed. \a width
/// and \a height: the SVG's size in pixels (the PNG is 1.25 times larger).
bool plot(const std::string& dir, const std::string& name, const std::string& body, FileSystem& fs,
          int width = 720, int height = 480) {
  bool ok = true;
  for (const char* kind : {"svg", "png"}) {
    const bool svg = std::string(kind) == "svg";
    const std::string size =
        svg ? std::to_string(width) + "," + std::to_string(height)
            : std::to_string(width * 5 / 4) + "," + std::to_string(height * 5 / 4);
    const std::string term =
        svg ? "set terminal svg size " + size + " dynamic enhanced font 'sans,12'"
            : "set terminal pngcairo size " + size + " enhanced font 'sans,11'";
    const std::string script = dir + "/figures/" + name + "." + kind + ".gp";
    fs.write_atomic(script, term + "\nset output '" + name + "." + kind + "'\n" + body);
    // No shell: any directory name is just a directory (docs/report.md).
    ok = ok && run_in_directory({"gnuplot", name + "." + kind + ".gp"}, dir + "/figures") == 0;
  }
  return ok;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// A value of a fits.json estimate, NaN when missing.
double value_of(const json& e) {
  return e.contains("value") && e["value"].is_number() ? e["value"].get<double>() : std::nan("");
}

/// The figures of one cell, like the paper's figs 1a, 2, 3, 4 and 5; returns their Markdown.
/// Data files beside the scripts make every figure redrawable by hand.
std::string cell_figures(const std::string& out, const std::string& work, const std::string& fdir,
                         const json& fits, const json& paper, FileSystem& fs) {
  const std::string cell = fits["cell"].get<std::string>();
  const json& sps = fits["state_points"];
  // The reversal state points come first (the steady-only ones, with no series, after
  // them); the densest of them is the last.
  std::size_t densest = 0;
  for (std::size_t k = 0; k < sps.size(); ++k)
    if (!sps[k].value("steady_only", false)) densest = k;
  const std::string last_k = std::to_string(densest);
  const std::string fig = out + "/figures/";
  fs.write_atomic(fig + "series_" + cell + ".csv", fs.read(fdir + "/series.csv"));
  const std::string s = "series_" + cell + ".csv";
  const std::string common = "set datafile separator ','\nset key outside right\nset grid\n";
  const std::string each = "plot for [k=0:" + last_k + "] '" + s + "' using ";
  const std::string title = " title sprintf('%s', word(labels, k+1))";
  std::string labels = "labels = \"";
  for (const json& sp : sps) {
    std::string l = sp["label"].get<std::string>();
    for (auto& ch : l)
      if (ch == ' ') ch = '_';
    labels += l + " ";
  }
  labels += "\"\n";
  // Steady points of the state points, and tau_1, tau_2 against the distance to phi*_G.
  const json& st = fits["steady"];
  const double phi_star_g = value_of(st["phi_G_of_I_G"]["phi_star_G"]);
  std::string steady = "I_c,mu_c,phi_c,phi_G,distance,tau1,tau1_error,tau2,tau2_error\n";
  bool usable1 = false, usable2 = false;  // a tau_1, a tau_2 that enters the laws
  for (const json& sp : sps) {
    const bool in_laws = !sp.contains("in_laws") || sp["in_laws"].get<bool>();
    const double d = in_laws ? phi_star_g - value_of(sp["phi_G"]) : std::nan("");  // fig. 5
    auto tau = [&](const char* k, const char* field) {
      return in_laws && sp[k]["quality"]["usable"].get<bool>() && sp[k]["tau"][field].is_number()
                 ? num(sp[k]["tau"][field].get<double>())
                 : std::string("NaN");
    };
    usable1 = usable1 || tau("tau1", "value") != "NaN";
    usable2 = usable2 || tau("tau2", "value") != "NaN";
    steady += num(value_of(sp["I_c"])) + "," + num(value_of(sp["mu_c"])) + "," +
              num(value_of(sp["phi_c"])) + "," + num(value_of(sp["phi_G"])) + "," + num(d) + "," +
              tau("tau1", "value") + "," + tau("tau1", "error") + "," + tau("tau2", "value") + "," +
              tau("tau2", "error") + "\n";
  }
  fs.write_atomic(fig + "steady_" + cell + ".csv", steady);
  const std::string sp_file = "'steady_" + cell + ".csv'";
  std::string md = "\n### Figures, cell " + cell + "\n\n";
  bool ok = true;
  auto add = [&](const std::string& name, const std::string& caption) {
    md += "![" + markdown_text(caption) + "](figures/" + name + "_" + cell + ".svg)\n\n*" +
          markdown_text(caption) + "*\n\n";
  };
  // Figs. 1a and 2 read the densest (last) state point's aggregate and its steady state.
  const std::string agg = input_dir_at(work, fdir, "aggregate", densest, fs);
  // Fig. 1a: the cell of the densest state point after its steady shear, disks drawn.
  {
    const std::string steady_dir = input_dir_at(work, agg, "steady", 0, fs);
    const Configuration c =
        parse_configuration(fs.read(steady_dir + "/state.gfc"), steady_dir + "/state.gfc");
    std::string disks = "# x y radius rgb (flowing disks blue, wall disks grey)\n";
    for (std::size_t i = 0; i < c.particles.size(); ++i) {
      const bool wall = c.particles.body[i] != Body::kFlowing;
      disks += num(c.particles.x[i]) + " " + num(c.particles.y[i]) + " " +
               num(c.particles.radius[i]) + " " + (wall ? "7368816" : "4620980") + "\n";
    }
    fs.write_atomic(fig + "cell_" + cell + ".dat", disks);
    const double L = c.cell.length, y0 = c.cell.wall_bottom - c.cell.wall_thickness,
                 y1 = c.cell.wall_top + c.cell.wall_thickness;
    const int height = std::max(200, static_cast<int>(900.0 * (y1 - y0 + 2.0) / (L + 2.0)));
    ok = plot(out, "cell_" + cell,
              "set size ratio -1\nunset key\nset xlabel 'x / d'\nset ylabel 'y / d'\nset xrange "
              "[-1:" +
                  num(L + 1.0) + "]\nset yrange [" + num(y0 - 1.0) + ":" + num(y1 + 1.0) +
                  "]\nset arrow from 0," + num(y0) + " to 0," + num(y1) +
                  " nohead dt 2 lc 'black'\nset arrow from " + num(L) + "," + num(y0) + " to " +
                  num(L) + "," + num(y1) + " nohead dt 2 lc 'black'\nplot 'cell_" + cell +
                  ".dat' using 1:2:3:4 with circles lc rgb variable fs solid 0.7 border\n",
              fs, 900, height) &&
         ok;
    add("cell", "Fig. 1a: the cell at " + sps[densest]["label"].get<std::string>() +
                    " after the constant-volume shear (wall disks grey; x periodic, dashed)");
  }
  // Fig. 2: phi(y) in the two phases and u(y), densest state point.
  {
    const json& sp = sps[densest];
    const Table prof = parse_csv(fs.read(agg + "/profiles.csv"), agg + "/profiles.csv");
    const auto ti = prof.numbers("time_index"), tt = prof.numbers("time"), y = prof.numbers("y"),
               phi = prof.numbers("phi"), u = prof.numbers("u");
    std::size_t times = 0;
    for (double v : ti) times = std::max(times, static_cast<std::size_t>(v) + 1);
    std::size_t peak = times - 1;
    if (sp["maximum"]["quality"]["usable"].get<bool>()) {
      const double tp = sp["maximum"]["time"].get<double>();
      double best = 1e300;
      for (std::size_t r = 0; r < ti.size(); ++r)
        if (std::abs(tt[r] - tp) < best) {
          best = std::abs(tt[r] - tp);
          peak = static_cast<std::size_t>(ti[r]);
        }
    }
    // Up to six times in each phase, evenly spaced in sample index (log-spaced in time).
    auto pick = [](std::size_t a, std::size_t b) {
      std::vector<std::size_t> v;
      const std::size_t n = std::min<std::size_t>(6, b - a + 1);
      for (std::size_t k = 0; k < n; ++k) v.push_back(a + (n > 1 ? k * (b - a) / (n - 1) : 0));
      return v;
    };
    const auto first = pick(0, peak), second = pick(peak, times - 1);
    std::string blocks, plot1, plot2, plot3;
    std::size_t block = 0;
    auto write_block = [&](std::size_t index) {
      for (std::size_t r = 0; r < ti.size(); ++r)
        if (static_cast<std::size_t>(ti[r]) == index)
          blocks += num(tt[r]) + " " + num(y[r]) + " " + num(phi[r]) + " " + num(u[r]) + "\n";
      blocks += "\n\n";
      return block++;
    };
    auto curve = [&](std::size_t b, std::size_t index, const std::string& style, int column) {
      char t[64];
      double time = 0.0;
      for (std::size_t r = 0; r < ti.size(); ++r)
        if (static_cast<std::size_t>(ti[r]) == index) time = tt[r];
      std::snprintf(t, sizeof t, "t = %.3g", time);
      return "'profiles_" + cell + ".dat' index " + std::to_string(b) + " using " +
             std::to_string(column) + ":2 " + style + " title '" + t + "', ";
    };
    for (std::size_t idx : first) {
      const std::size_t b = write_block(idx);
      plot1 += curve(b, idx, idx == peak ? "with lines dt 2 lw 3 lc 'black'" : "with lines", 3);
      plot3 += curve(b, idx, "with lines", 4);
    }
    for (std::size_t idx : second) {
      const std::size_t b = write_block(idx);
      plot2 += curve(b, idx,
                     idx == peak ? "with lines dt 2 lw 3 lc 'black'"
                                 : (idx == times - 1 ? "with lines lw 3 lc 'black'" : "with lines"),
                     3);
      if (idx != peak) plot3 += curve(b, idx, "with lines dt 3", 4);
    }
    fs.write_atomic(fig + "profiles_" + cell + ".dat",
                    "# blocks: time y phi u, one per sample time (see the plot script)\n" + blocks);
    auto strip = [](std::string p) { return p.substr(0, p.size() - 2) + "\n"; };
    ok = plot(out, "profiles_" + cell,
              "set multiplot layout 1,3 title 'State point " + sp["label"].get<std::string>() +
                  "'\nset grid\nset key bottom left font ',8'\nset ylabel 'y / d'\nset xlabel "
                  "'{/Symbol f}'\nset title '(a) first phase'\nplot " +
                  strip(plot1) +
                  "set title '(b) second phase (thick: end of the half period)'\nplot " +
                  strip(plot2) + "set title '(c) u(y), d {/Symbol g}_w'\nset xlabel 'u'\nplot " +
                  strip(plot3) + "unset multiplot\n",
              fs, 1200, 480) &&
         ok;
    add("profiles",
        "Fig. 2: phi(y) in the first phase up to the maximum of phi_c (dashed) and "
        "after it, and u(y), at " +
            sp["label"].get<std::string>());
  }
  // Fig. 3: mu-I and phi-I trajectories over the steady laws (open circles: steady values).
  const json& mi = st["mu_of_I"];
  const bool own_mu = mi["quality"]["usable"].get<bool>();
  ok = plot(out, "mu_I_" + cell,
            common + labels + "set xlabel 'I_c'\nset ylabel '{/Symbol m}_c'\nmu1=" +
                num(paper["mu1"].get<double>()) + "; mu2=" + num(paper["mu2"].get<double>()) +
                "; I0=" + num(paper["I0"].get<double>()) + "\ng1=" + num(value_of(mi["mu1"])) +
                "; g2=" + num(value_of(mi["mu2"])) + "; gI0=" + num(value_of(mi["I0"])) +
                "\nset xrange [0:*]\nset yrange [0:*]\n" + each +
                "(column(1)==k && $8>0 ? $8 : NaN):6 with linespoints pt 7 ps 0.5" + title + ", " +
                sp_file +
                " using 1:2 with points pt 6 ps 2 lc 'black' title 'steady', mu1 + "
                "(mu2-mu1)/(1+I0/x) "
                "with lines lw 2 lc 'black' title 'paper {/Symbol m}(I)'" +
                (own_mu ? ", g1 + (g2-g1)/(1+gI0/x) with lines lw 2 dt 2 lc 'red' title 'granflow "
                          "fit'"
                        : "") +
                "\n",
            fs) &&
       ok;
  add("mu_I", "Fig. 3a: mu_c(t) against I_c(t) after the reversal over the steady mu(I)");
  const json& pi = st["phi_of_I"];
  const bool own_phi = pi["quality"]["usable"].get<bool>();
  ok = plot(out, "phi_I_" + cell,
            common + labels + "set xlabel 'I_c'\nset ylabel '{/Symbol f}_c'\nps=" +
                num(paper["phi_star"].get<double>()) + "; pm=" + num(paper["m"].get<double>()) +
                "\ngs=" + num(value_of(pi["phi_star"])) + "; gm=" + num(value_of(pi["m"])) +
                "\nset xrange [0:*]\n" + each +
                "(column(1)==k && $8>0 ? $8 : NaN):4 with linespoints pt 7 ps 0.5" + title + ", " +
                sp_file +
                " using 1:3 with points pt 6 ps 2 lc 'black' title 'steady', ps - pm*x with lines "
                "lw 2 lc 'black' title 'paper {/Symbol f}(I)'" +
                (own_phi ? ", gs - gm*x with lines lw 2 dt 2 lc 'red' title 'granflow fit'" : "") +
                "\n",
            fs) &&
       ok;
  add("phi_I", "Fig. 3b: phi_c(t) against I_c(t) after the reversal over the steady phi(I)");
  // Figs. 4a, 4b and phi_c(t): one curve per state point from series.csv against the time
  // since the reversal (log scale): column y (4 phi_c, 10 Delta mu, 12 kappa) against 3.
  auto series_plot = [&](const std::string& name, const std::string& ylabel, int y,
                         const std::string& caption) {
    ok = plot(out, name + "_" + cell,
              common + labels + "set xlabel '{/Symbol g}_w t'\nset ylabel '" + ylabel +
                  "'\nset logscale x\n" + each + "(column(1)==k ? $3 : NaN):" + std::to_string(y) +
                  " with linespoints pt 7 ps 0.5" + title + "\n",
              fs) &&
         ok;
    add(name, caption);
  };
  series_plot("delta_mu", "{/Symbol D}{/Symbol m}", 10, "Fig. 4a: Delta mu(t) in the centre");
  series_plot("kappa", "{/Symbol k}", 12, "Fig. 4b: kappa(t) = d^2 I''/I in the centre");
  // Fig. 4c: the first phase only (the points of the chi fit), with the fitted chi(kappa).
  {
    fs.write_atomic(fig + "collapse_" + cell + ".csv", fs.read(fdir + "/collapse.csv"));
    const json& c = fits["collapse"];
    std::string curves;
    if (c["quality"]["usable"].get<bool>())
      curves +=
          ", " + num(value_of(c["a"])) + "*x/(1+" + num(value_of(c["b"])) +
          "*abs(x)) with lines lw 2 lc 'black' title '{/Symbol c} = a{/Symbol k}/(1+b|{/Symbol "
          "k}|)'";
    if (c["linear_quality"]["usable"].get<bool>())
      curves += ", (abs(x) <= " + num(value_of({{"value", c["linear_max_kappa"]}})) + " ? " +
                num(value_of(c["linear_slope"])) +
                "*x : NaN) with lines lw 2 dt 2 lc 'red' title 'linear, small {/Symbol k}'";
    ok = plot(out, "collapse_" + cell,
              common + labels + "set xlabel '{/Symbol k}'\nset ylabel '{/Symbol D}{/Symbol m}'\n" +
                  "set samples 400\nplot for [k=0:" + last_k + "] 'collapse_" + cell +
                  ".csv' using (column(1)==k ? $3 : NaN):4 with points pt 7 ps 0.6" + title +
                  curves + "\n",
              fs) &&
         ok;
    add("collapse",
        "Fig. 4c: Delta mu against kappa in the first phase (from the turn of the centre to the "
        "maximum of phi_c) over all state points, with the fitted chi(kappa)");
  }
  series_plot("phi_c", "{/Symbol f}_c", 4,
              "phi_c(t) in the centre: the first phase ends at its maximum");
  // Fig. 5: tau_1 and tau_2 against the distance to phi*_G, with the linear laws.
  if (std::isfinite(phi_star_g)) {
    auto law = [&](const char* k, const std::string& var) {
      const json& l = fits["laws"][k];
      return l["quality"]["usable"].get<bool>()
                 ? ", " + num(value_of(l["intercept"])) + " + " + num(value_of(l["slope"])) + "*" +
                       var + " with lines lc 'red' title 'linear fit'"
                 : std::string();
    };
    // gnuplot stops on a plot without a single defined point: such a panel says so instead.
    auto panel = [&](bool any, const std::string& columns, const std::string& name,
                     const std::string& fit) {
      return any ? "set xrange [0:*]\nset yrange [0:*]\nplot " + sp_file + " using " + columns +
                       " with yerrorbars pt 7 lc 'black' title '" + name + "'" + fit + "\n"
                 : "set xrange [0:1]\nset yrange [0:1]\nset label 1 'no usable " + name +
                       "' at graph 0.5,0.5 center\nplot -1 notitle\nunset label 1\n";
    };
    ok = plot(out, "tau_" + cell,
              common +
                  "set multiplot layout 1,2\nset key top left\nset xlabel '{/Symbol f}*_G - "
                  "{/Symbol f}_G'\nset ylabel '{/Symbol t}_1 {/Symbol g}_w'\n" +
                  panel(usable1, "5:6:7", "{/Symbol t}_1", law("tau1_vs_distance", "x")) +
                  "set xlabel '({/Symbol f}*_G - {/Symbol f}_G)^{3/2}'\nset ylabel '{/Symbol "
                  "t}_2 {/Symbol g}_w'\n" +
                  panel(usable2, "($5**1.5):8:9", "{/Symbol t}_2",
                        law("tau2_vs_distance_3_2", "x")) +
                  "unset multiplot\n",
              fs, 960, 420) &&
         ok;
    add("tau",
        "Fig. 5: tau_1 against phi*_G - phi_G and tau_2 against (phi*_G - phi_G)^(3/2), "
        "phi*_G = " +
            num(phi_star_g) + " from this study's phi_G(I_G) fit");
  } else {
    md += "*No fig. 5: phi*_G could not be fitted.*\n\n";
  }
  if (!ok)
    md = "\n*gnuplot failed on some figures of cell " + cell + "; the tables are complete.*\n" + md;
  return md;
}
}  // namespace

namespace {

/// With variants: per cell, every observable of every variant beside the default's, with its
/// shift in units of the combined error, (v - v_default) / sqrt(e^2 + e_default^2).
std::vector<ReportTable> sensitivity_tables(const std::vector<json>& all) {
  std::vector<ReportTable> out;
  for (const json& base : all) {
    if (!base.contains("variant") || base["variant"] != "default") continue;
    const std::string cell = base["cell_name"].get<std::string>();
    std::vector<const json*> others;
    for (const json& f : all)
      if (f["cell_name"] == cell && f["variant"] != "default") others.push_back(&f);
    ReportTable t{"sensitivity_" + cell,
                  "Sensitivity, cell " + cell +
                      ": each variant beside the default, (shift in combined errors)",
                  {"observable", "state point", "default"},
                  {}};
    for (const json* f : others) t.header.push_back((*f)["variant"].get<std::string>());
    auto cell_text = [](const json& e, const json& d) {
      std::string text = pm(e, 4);
      const double v = value_of(e), v0 = value_of(d);
      const double err =
          e.contains("error") && e["error"].is_number() ? e["error"].get<double>() : std::nan("");
      const double err0 =
          d.contains("error") && d["error"].is_number() ? d["error"].get<double>() : std::nan("");
      const double z = (v - v0) / std::hypot(err, err0);
      if (std::isfinite(z)) {
        char buf[32];
        std::snprintf(buf, sizeof buf, " (%+.1f)", z);
        text += buf;
      }
      return text;
    };
    auto add_row = [&](const std::string& name, const std::string& point, auto&& get) {
      std::vector<std::string> row{name, point, pm(get(base), 4)};
      for (const json* f : others) row.push_back(cell_text(get(*f), get(base)));
      t.rows.push_back(row);
    };
    // State points are matched by their label after the variant's name (a variant may
    // run a subset of them: "kn1e6/H1/phi_G=0.798" beside "default/H1/phi_G=0.798").
    auto key = [](const json& sp) {
      const std::string l = sp["label"].get<std::string>();
      return l.substr(l.find('/') + 1);
    };
    auto point_of = [&](const json& f, const std::string& k) -> const json* {
      for (const json& sp : f["state_points"])
        if (key(sp) == k) return &sp;
      return nullptr;
    };
    for (const char* q : {"phi_c", "mu_c", "I_c", "tau1", "tau2"})
      for (const json& sp : base["state_points"]) {
        const std::string k = key(sp);
        add_row(q, k, [&](const json& f) {
          const json* p = point_of(f, k);
          if (!p) return json::object();
          const json& e = (*p)[q];
          if (!e.contains("tau")) return e;
          return e["quality"]["usable"].get<bool>() ? e["tau"] : json::object();
        });
      }
    const std::pair<const char*, const char*> laws[] = {{"mu_of_I", "mu1"},
                                                        {"phi_of_I", "phi_star"},
                                                        {"phi_of_I", "m"},
                                                        {"phi_G_of_I_G", "phi_star_G"}};
    for (const auto& law : laws)  // (no structured binding: clang 14 cannot capture one)
      add_row(law.second, "all", [&](const json& f) {
        const json& l = f["steady"][law.first];
        return l["quality"]["usable"].get<bool>() ? l[law.second] : json::object();
      });
    out.push_back(t);
  }
  return out;
}

}  // namespace

json paper_values(const std::string& cell) {
  // Published values (data/paper-reference.json): mu(I) and phi(I) fits of the central
  // region, phi_G(I_G) of the cell.
  const json ref = json::parse(kPaperReference);
  const std::string c = cell == "H2" ? "H2" : "H1";
  json out = json::object();
  for (const auto& [key, v] : ref["values"].items()) out[key] = v[c];
  return out;
}

namespace {

/// Whether a fit document has a reversal state point (a cell of steady-only state points
/// has no relaxation to draw or judge).
bool reversals_in(const json& fits) {
  for (const json& sp : fits["state_points"])
    if (!sp.value("steady_only", false)) return true;
  return false;
}

/// How far \a value +- \a error lies from the paper's \a paper, in granflow's errors (the
/// paper gives none).
std::string verdict(double value, double error, double paper) {
  if (!std::isfinite(value)) return "not measured";
  if (!(error > 0.0) || !std::isfinite(error)) return "measured, no error to judge by";
  const double n = std::abs(value - paper) / error;
  char buf[64];
  std::snprintf(buf, sizeof buf,
                n <= 2.0 ? "agrees within 2 sigma (%.1f sigma)" : "differs by %.1f sigma", n);
  return buf;
}

double value_or_nan(const json& e, const char* key) {
  return e.contains(key) && e[key].is_number() ? e[key].get<double>() : std::nan("");
}

/// Every number and claim of the paper (data/paper-reference.json) beside granflow's
/// value and a verdict.
ReportTable fidelity_table(const json& fits, const std::string& cell, const std::string& ref_cell) {
  const json ref = json::parse(kPaperReference);
  const json paper = paper_values(ref_cell);
  ReportTable t{"fidelity_" + cell,
                "Fidelity: granflow against the paper's numbers and claims, cell " + cell +
                    " against the paper's " + ref_cell +
                    " (the paper gives no errors: a verdict counts the difference in granflow's "
                    "standard errors)",
                {"claim", "paper", "granflow", "verdict"},
                {}};
  auto number = [](double v, const char* format = "%g") {
    char buf[48];
    std::snprintf(buf, sizeof buf, format, v);
    return std::string(buf);
  };
  const json& st = fits["steady"];
  auto fitted = [&](const char* name, const json& fit, const json& e, const char* key) {
    const bool usable = fit["quality"]["usable"].get<bool>();
    t.rows.push_back({name, number(paper[key].get<double>()), fit_cell(fit, e),
                      usable ? verdict(value_or_nan(e, "value"), value_or_nan(e, "error"),
                                       paper[key].get<double>())
                             : "not measured"});
  };
  fitted("mu1 (mu(I))", st["mu_of_I"], st["mu_of_I"]["mu1"], "mu1");
  fitted("mu2 (mu(I))", st["mu_of_I"], st["mu_of_I"]["mu2"], "mu2");
  fitted("I0 (mu(I))", st["mu_of_I"], st["mu_of_I"]["I0"], "I0");
  fitted("phi* (phi(I))", st["phi_of_I"], st["phi_of_I"]["phi_star"], "phi_star");
  fitted("m (phi(I))", st["phi_of_I"], st["phi_of_I"]["m"], "m");
  fitted("phi*_G (phi_G(I_G))", st["phi_G_of_I_G"], st["phi_G_of_I_G"]["phi_star_G"], "phi_star_G");
  // The relaxations: every reversal state point with both times fitted.
  double sum_w = 0.0, sum_wr = 0.0, lo = HUGE_VAL, hi = -HUGE_VAL;
  double densest = -1.0, t_max_ratio = std::nan(""), t_max_error = std::nan("");
  std::size_t above = 0, maxima = 0;
  const json& phi_star = st["phi_of_I"]["phi_star"];
  const bool phi_star_known = st["phi_of_I"]["quality"]["usable"].get<bool>();
  for (const json& sp : fits["state_points"]) {
    if (sp.value("steady_only", false)) continue;
    const json& t1 = sp["tau1"];
    const json& t2 = sp["tau2"];
    if (phi_star_known && sp["maximum"]["quality"]["usable"].get<bool>()) {
      ++maxima;
      above += value_or_nan(sp["maximum"], "value") >
               value_or_nan(phi_star, "value") + 2.0 * value_or_nan(phi_star, "error");
    }
    if (!t1["quality"]["usable"].get<bool>()) continue;
    const double a = value_or_nan(t1["tau"], "value"), ea = value_or_nan(t1["tau"], "error");
    const double phi = value_or_nan(sp["phi_G"], "value");
    if (phi > densest && sp["maximum"]["quality"]["usable"].get<bool>()) {
      densest = phi;
      t_max_ratio = value_or_nan(sp["maximum"], "time") / a;
      t_max_error = t_max_ratio * ea / a;
    }
    if (!t2["quality"]["usable"].get<bool>()) continue;
    const double b = value_or_nan(t2["tau"], "value"), eb = value_or_nan(t2["tau"], "error");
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
  for (const auto& [key, name] :
       {std::pair<const char*, const char*>{"tau1_vs_distance",
                                            "tau_1 linear in phi*_G - phi_G, finite at phi*_G"},
        {"tau2_vs_distance_3_2", "tau_2 linear in (phi*_G - phi_G)^(3/2), finite at phi*_G"}}) {
    if (!fits["laws"].contains(key) || !fits["laws"][key]["quality"]["usable"].get<bool>()) {
      t.rows.push_back({name, "yes", "—", "not measured"});
      continue;
    }
    const json& l = fits["laws"][key];
    const double b = value_or_nan(l["intercept"], "value"),
                 eb = value_or_nan(l["intercept"], "error");
    const double n = b / eb;
    t.rows.push_back(
        {name, "yes",
         "slope " + pm(l["slope"]) + ", intercept " + pm(l["intercept"]) + ", r^2 " +
             number(value_or_nan(l["quality"], "r_squared"), "%.3f") + ", " +
             std::to_string(l["quality"]["points"].get<int>()) + " state points",
         n >= 2.0 ? "agrees: finite at phi*_G (intercept " + number(n, "%.1f") + " sigma above 0)"
                  : "intercept " + number(n, "%.1f") + " sigma from 0: finiteness not shown"});
  }
  t.rows.push_back(
      {"the maximum of phi_c lies above phi* (at finite I_c)", "yes",
       maxima ? std::to_string(above) + " of " + std::to_string(maxima) +
                    " state points above phi* by more than 2 of its errors (I_c at the maximum "
                    "not recorded)"
              : "—",
       maxima == 0       ? "not measured"
       : above == maxima ? "agrees"
       : above > 0 ? "partly (" + std::to_string(above) + " of " + std::to_string(maxima) + ")"
                   : "differs"});
  t.rows.push_back({"second phase: mu_c follows mu(I), phi_c does not follow phi(I)", "yes",
                    "figs. 3a, 3b", "not measured (no criterion computed)"});
  const json& c = fits["collapse"];
  t.rows.push_back({"Delta mu collapses on chi(kappa) in the first phase", "yes (both heights)",
                    c["quality"]["usable"].get<bool>()
                        ? "chi = a kappa / (1 + b |kappa|) over " +
                              std::to_string(c["points"].get<int>()) + " points, rms residual " +
                              number(value_or_nan(c["quality"], "rms_residual"), "%.2g")
                        : "not fitted: " + c["quality"]["reason"].get<std::string>(),
                    "measured for this height (no criterion in the paper); across heights not "
                    "measured"});
  return t;
}

}  // namespace

namespace {

/// The builds that ran the tasks this report rests on (every record reachable from its
/// inputs, "build" key), each with how many tasks of which kind, then this report's own.
std::string builds_markdown(const json& task, const std::string& work, const FileSystem& fs) {
  std::map<std::string, std::map<std::string, int>> builds;  // summary -> kind -> tasks
  std::set<std::string> seen;
  std::vector<json> todo(task["inputs"].begin(), task["inputs"].end());
  while (!todo.empty()) {
    const json in = todo.back();
    todo.pop_back();
    const std::string d = in.value("dir", std::string());
    if (d.empty() || !seen.insert(d).second) continue;
    const std::string path = work + "/tasks/" + d + "/record.json";
    if (!fs.exists(path)) continue;
    const json record = json::parse(fs.read(path), nullptr, false);
    if (!record.is_object()) continue;
    ++builds[build_summary(record.value("build", json()))][in.value("kind", std::string("?"))];
    if (record.contains("inputs") && record["inputs"].is_array())
      for (const json& next : record["inputs"]) todo.push_back(next);
  }
  std::string md =
      "\nBuilds that ran these tasks (git revision, compiler and flags, "
      "libraries; \"not recorded\": a record from before records named their build):\n\n"
      "| build | tasks |\n|---|---|\n";
  for (const auto& [summary, kinds] : builds) {
    std::string count;
    for (const auto& [kind, n] : kinds)
      count += (count.empty() ? "" : ", ") + std::to_string(n) + " " + kind;
    md += "| " + summary + " | " + count + " |\n";
  }
  md += "| " + build_summary(build_info()) + " | this report |\n";
  return md;
}

}  // namespace

void run_report_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& p = task["params"];
  const std::string work = task["work"].get<std::string>();
  fs.make_dirs(dir + "/report/figures");
  fs.make_dirs(dir + "/report/tables");
  fs.make_dirs(dir + "/report/data");
  const std::string out = dir + "/report";
  const bool figures = p["report"]["figures"].get<bool>() && have_gnuplot();
  std::string md = "# " +
                   (p["title"].get<std::string>().empty() ? "Study " + p["study"].get<std::string>()
                                                          : p["title"].get<std::string>()) +
                   "\n\n";
  md += "Generated by granflow from the manifest of study `" + p["study"].get<std::string>() +
        "`.\n\n";
  md += "## Provenance\n\n- manifest (canonical form) SHA-256: `" +
        p["manifest_sha256"].get<std::string>() +
        "`\n- code version: " + task["identity"]["engine"].get<std::string>() + "\n- tasks:\n\n";
  md += "| task | id |\n|---|---|\n";
  for (const json& in : task["inputs"])
    md += "| " + in["kind"].get<std::string>() + " " + in["dir"].get<std::string>() + " | `" +
          in["id"].get<std::string>().substr(0, 16) + "` |\n";
  md += builds_markdown(task, work, fs);
  md += "\n## Manifest summary\n\n```json\n" + p["manifest"].dump(2) + "\n```\n";
  std::vector<ReportTable> tables;
  std::string figure_md;
  std::size_t fit_count = 0;
  std::vector<json> all_fits;
  std::vector<std::string> fit_dirs;
  for (const json& in : task["inputs"]) {
    if (in["kind"] != "fit") continue;
    ++fit_count;
    const std::string fdir = work + "/tasks/" + in["dir"].get<std::string>();
    fit_dirs.push_back(fdir);
    const json fits = json::parse(fs.read(fdir + "/fits.json"));
    all_fits.push_back(fits);
    const std::string cell = fits["cell"].get<std::string>();
    const json paper = paper_values(p["report"]["paper_reference"] == "H2" ? "H2" : "H1");
    // Steady state per state point.
    const json& range = fits["steady"]["phi_G_range"];
    const std::string range_text =
        "[" + num(range[0].get<double>()) + ", " + num(range[1].get<double>()) + "]";
    ReportTable steady{"steady_" + cell,
                       "Steady state per state point, cell " + cell +
                           " (phi_G: all disk area between the wall faces, the fits' convention; "
                           "phi_G flowing: N <a> / (L H); source: the relaxed plateau of every "
                           "half period or the steady run)",
                       {"state point", "phi_G", "phi_G flowing", "I_G", "phi_c", "I_c",
                        "I_c (P mean normal)", "mu_c", "source", "in phi_G range " + range_text},
                       {}};
    ReportTable relax{
        "relaxation_" + cell,
        "Relaxation after reversal, cell " + cell +
            " (tau errors: bootstrap over half periods; the fit's own error beside)",
        {"state point", "phi_G", "time of max phi_c", "tau_1", "tau_1 fit error", "tail from",
         "tau_2", "tau_2 fit error", "phi_c asymptote", "in the tau laws"},
        {}};
    for (const json& sp : fits["state_points"]) {
      const bool steady_only = sp.value("steady_only", false);
      const std::string source =
          steady_only ? std::string("steady run (a steady-only state point)")
          : sp["steady_source"] == "plateau"
              ? "plateau t >= " + num(sp["plateau"]["from"].get<double>()) + ", " +
                    std::to_string(sp["plateau"]["half_periods"].get<std::size_t>()) + " halves"
              : std::string(
                    sp["plateau"].value("relaxed", true)
                        ? "steady run"
                        : "steady run (tau_2 ~ " +
                              pm({{"value", sp["plateau"]["first_tau2"]}, {"error", nullptr}}, 2) +
                              ": still relaxing at t = " +
                              num(sp["plateau"]["from"].get<double>()) + ")");
      steady.rows.push_back(
          {sp["label"], pm(sp["phi_G"], 4), num(sp["phi_G_flowing"].get<double>()), pm(sp["I_G"]),
           pm(sp["phi_c"], 4), pm(sp["I_c"]), pm(sp["I_c_mean_normal_stress"]), pm(sp["mu_c"]),
           source, sp["in_phi_G_range"].get<bool>() ? "yes" : "no"});
      if (steady_only) continue;  // no relaxation
      auto tau = [&](const char* k) { return fit_cell(sp[k], sp[k]["tau"]); };
      auto fit_error = [&](const char* k) {
        return sp[k]["quality"]["usable"].get<bool>() && sp[k]["fit_error"].is_number()
                   ? pm({{"value", sp[k]["fit_error"]}, {"error", nullptr}}, 1)
                   : std::string("—");
      };
      const std::string peak = sp["maximum"]["quality"]["usable"].get<bool>()
                                   ? pm({{"value", sp["maximum"]["time"]}, {"error", nullptr}})
                                   : "no maximum";
      const std::string tail = sp["tail_start"].is_number()
                                   ? pm({{"value", sp["tail_start"]}, {"error", nullptr}})
                                   : "—";
      const std::string in_laws = !sp.contains("in_laws") || sp["in_laws"].get<bool>()
                                      ? "yes"
                                      : "no: " + sp["not_in_laws"].get<std::string>();
      relax.rows.push_back({sp["label"], pm(sp["phi_G"], 4), peak, tau("tau1"), fit_error("tau1"),
                            tail, tau("tau2"), fit_error("tau2"),
                            fit_cell(sp["tau2"], sp["tau2"]["asymptote"]), in_laws});
    }
    const json& st = fits["steady"];
    ReportTable params{
        "fits_" + cell,
        "Steady-state fits beside the paper's values, cell " + cell +
            " (phi(I), phi_G(I_G): the state points in the phi_G range " + range_text +
            "; mu(I): those" +
            (st["loose_points_in_mu_fit"].get<bool>() ? " and the looser ones" : "") +
            "; P = sigma_yy unless said)",
        {"parameter", "granflow", "paper"},
        {}};
    auto row = [&](const char* name, const json& fit, const json& e, double paper_value) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", paper_value);
      params.rows.push_back({name, fit_cell(fit, e), buf});
    };
    row("mu1", st["mu_of_I"], st["mu_of_I"]["mu1"], paper["mu1"]);
    row("mu2", st["mu_of_I"], st["mu_of_I"]["mu2"], paper["mu2"]);
    row("I0", st["mu_of_I"], st["mu_of_I"]["I0"], paper["I0"]);
    row("phi*", st["phi_of_I"], st["phi_of_I"]["phi_star"], paper["phi_star"]);
    row("m", st["phi_of_I"], st["phi_of_I"]["m"], paper["m"]);
    row("phi*_G", st["phi_G_of_I_G"], st["phi_G_of_I_G"]["phi_star_G"], paper["phi_star_G"]);
    const json& mean_p = st["phi_of_I_mean_normal_stress"];
    row("phi* (P = mean normal stress)", mean_p, mean_p["phi_star"], paper["phi_star"]);
    row("m (P = mean normal stress)", mean_p, mean_p["m"], paper["m"]);
    ReportTable laws{"laws_" + cell,
                     "Relaxation-time laws and the non-local collapse, cell " + cell,
                     {"law", "slope", "intercept", "status"},
                     {}};
    if (fits["laws"].contains("tau1_vs_distance")) {
      for (const char* k : {"tau1_vs_distance", "tau2_vs_distance_3_2"}) {
        const json& l = fits["laws"][k];
        laws.rows.push_back({k, pm(l["slope"]), pm(l["intercept"]),
                             l["quality"]["usable"].get<bool>()
                                 ? "ok"
                                 : l["quality"]["reason"].get<std::string>()});
      }
    } else {
      laws.rows.push_back({"tau laws", "—", "—", fits["laws"]["reason"].get<std::string>()});
    }
    const json& c = fits["collapse"];
    laws.rows.push_back({"chi = c kappa (small kappa)", pm(c["linear_slope"]), "0",
                         c["linear_quality"]["usable"].get<bool>()
                             ? "ok"
                             : c["linear_quality"]["reason"].get<std::string>()});
    laws.rows.push_back(
        {"chi = a kappa / (1 + b abs(kappa)): a, b", pm(c["a"]), pm(c["b"]),
         c["quality"]["usable"].get<bool>() ? "ok" : c["quality"]["reason"].get<std::string>()});
    for (auto* t : {&steady, &params, &relax, &laws}) tables.push_back(*t);
    if (p["report"]["paper_reference"] != "none" && reversals_in(fits))
      tables.push_back(fidelity_table(fits, cell, p["report"]["paper_reference"]));
    if (figures && reversals_in(fits)) figure_md += cell_figures(out, work, fdir, fits, paper, fs);
    // The fit document itself, for analyses outside granflow (docs/report.md).
    fs.write_atomic(out + "/data/fits_" + cell + ".json", fs.read(fdir + "/fits.json"));
  }
  for (ReportTable& t : sensitivity_tables(all_fits)) tables.insert(tables.begin(), t);
  if (!fit_dirs.empty()) write_tidy_data(fit_dirs, work, out + "/data", fs);
  if (fit_count > 0) md += "\n## Tables\n";
  for (const ReportTable& t : tables) {
    md += "\n### " + markdown_text(t.caption) + "\n\n" + t.markdown();
    fs.write_atomic(out + "/tables/" + t.name + ".csv", t.csv());
    fs.write_atomic(out + "/tables/" + t.name + ".tex", t.latex());
  }
  // The stiff-limit cross-check, when the study has one.
  json parts = json::array();
  for (const json& in : task["inputs"])
    if (in["kind"] == "crosscheck")
      parts.push_back(
          json::parse(fs.read(work + "/tasks/" + in["dir"].get<std::string>() + "/part.json")));
  if (!parts.empty()) {
    md += "\n" + crosscheck_report_section(parts);
    fs.write_atomic(out + "/tables/crosscheck.json", parts.dump(2) + "\n");
  }
  if (fit_count > 0)  // figures belong to the cells; a cross-check-only study has none
    md += "\n## Figures\n" +
          (figures ? figure_md
                   : std::string(p["report"]["figures"].get<bool>()
                                     ? "\n*gnuplot is not installed: no figures (apt-get "
                                       "install gnuplot-nox).*\n"
                                     : "\n*Figures are switched off in the manifest.*\n"));
  if (p["report"].contains("discussion_text"))
    md += "\n## Discussion\n\n" + p["report"]["discussion_text"].get<std::string>();
  fs.write_atomic(out + "/report.md", md);
  // HTML: the same Markdown rendered by md4c (report_html.hpp).
  const std::string title = p["title"].get<std::string>().empty()
                                ? "granflow report: " + p["study"].get<std::string>()
                                : p["title"].get<std::string>();
  fs.write_atomic(out + "/report.html", embed_figures(markdown_page(md, title), out, fs));
  publish_report(out, task["reports"].get<std::string>(), fs);
}

void publish_report(const std::string& built, const std::string& target, FileSystem& fs) {
  // Built aside, then renamed into place: a reader sees the old report or the new one.
  const std::string staging = target + ".new." + std::to_string(::getpid()),
                    old = target + ".old." + std::to_string(::getpid());
  const auto parent = std::filesystem::path(target).parent_path();
  if (!parent.empty()) fs.make_dirs(parent.string());
  fs.remove_all(staging);
  std::error_code ec;
  std::filesystem::copy(built, staging, std::filesystem::copy_options::recursive, ec);
  if (ec) throw RunError("cannot write the report to " + staging + ": " + ec.message());
  if (fs.exists(target)) fs.rename(target, old);
  fs.rename(staging, target);
  fs.remove_all(old);
}

bool report_published(const std::string& built, const std::string& target, const FileSystem& fs) {
  for (const char* name : {"report.md", "report.html"}) {
    const std::string mine = built + "/" + name, theirs = target + "/" + name;
    if (!fs.exists(theirs) || !fs.exists(mine) || fs.hash(mine) != fs.hash(theirs)) return false;
  }
  return true;
}

}  // namespace granflow::workflow
