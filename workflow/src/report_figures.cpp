// The report's figures, like the paper's (report_parts.hpp): one function per figure, each
// writing its gnuplot script beside its data, so every figure can be redrawn by hand.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "granflow/geometry/config_io.hpp"
#include "granflow/workflow/csv.hpp"
#include "granflow/workflow/report_data.hpp"
#include "granflow/workflow/report_html.hpp"
#include "report_parts.hpp"

namespace granflow::workflow {

using json = nlohmann::json;
namespace an = granflow::analysis;

bool have_gnuplot() { return on_path("gnuplot"); }

std::string figure_markdown(const std::string& file, const std::string& caption,
                            const std::string& extension) {
  return "![" + markdown_text(caption) + "](figures/" + file + "." + extension + ")\n\n*" +
         markdown_text(caption) + "*\n\n";
}

std::string placeholder_plot(const std::string& what) {
  return "set xrange [0:1]\nset yrange [0:1]\nset label 1 '" + what +
         "' at graph 0.5,0.5 center\nplot -1 notitle\nunset label 1\n";
}

bool plot_figure(const std::string& dir, const std::string& name, const std::string& body,
                 FileSystem& fs, int width, int height, bool png_only) {
  bool ok = true;
  for (const char* kind : {"svg", "png"}) {
    const bool svg = std::string(kind) == "svg";
    if (svg && png_only) continue;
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

namespace {

/// What the figures of one cell share: where they go, the gnuplot preamble and the state
/// points' labels; and the Markdown and success collected so far.
struct Figures {
  Figures(const std::string& out_, const std::string& work_, const std::string& fdir_,
          const FitsDocument& fits_, const json& paper_, FileSystem& fs_)
      : out(out_), work(work_), fdir(fdir_), fits(fits_), paper(paper_), fs(fs_) {}
  const std::string& out;
  const std::string& work;
  const std::string& fdir;
  const FitsDocument& fits;
  const json& paper;
  FileSystem& fs;
  std::string cell, fig;
  std::size_t densest = 0;  ///< the densest reversal state point (the last of them)
  std::string last_k, series, common, each, title, labels, sp_file;
  bool usable1 = false, usable2 = false;  ///< a tau_1, a tau_2 that enters the laws
  std::string md;
  bool ok = true;

  /// Draws \a name_<cell> (a failed figure is noted, the others still drawn).
  void draw(const std::string& name, const std::string& body, int width = 720, int height = 480,
            bool png_only = false) {
    ok = plot_figure(out, name + "_" + cell, body, fs, width, height, png_only) && ok;
  }
  void add(const std::string& name, const std::string& caption,
           const std::string& extension = "svg") {
    md += figure_markdown(name + "_" + cell, caption, extension);
  }
};

/// steady_<cell>.csv: the steady points of the state points, and tau_1, tau_2 against the
/// distance to phi*_G (figs. 3 and 5).
void write_steady_points(Figures& f) {
  const double phi_star_g = f.fits.steady.phi_g_of_i_g.phi_max.value;
  std::string steady = "I_c,mu_c,phi_c,phi_G,distance,tau1,tau1_error,tau2,tau2_error\n";
  for (const StatePointFit& sp : f.fits.state_points) {
    const double d = sp.in_laws ? phi_star_g - sp.phi_g.value : std::nan("");  // fig. 5
    auto tau = [&](const RelaxationTime& r, bool error) {
      const double v = error ? r.fit.tau.error : r.fit.tau.value;
      return sp.in_laws && r.fit.quality.usable() && std::isfinite(v) ? num(v) : std::string("NaN");
    };
    f.usable1 = f.usable1 || tau(sp.tau1, false) != "NaN";
    f.usable2 = f.usable2 || tau(sp.tau2, false) != "NaN";
    steady += num(sp.i_c.value) + "," + num(sp.mu_c.value) + "," + num(sp.phi_c.value) + "," +
              num(sp.phi_g.value) + "," + num(d) + "," + tau(sp.tau1, false) + "," +
              tau(sp.tau1, true) + "," + tau(sp.tau2, false) + "," + tau(sp.tau2, true) + "\n";
  }
  f.fs.write_atomic(f.fig + "steady_" + f.cell + ".csv", steady);
}

/// Fig. 1a: the cell of the densest state point after its steady shear, disks drawn.
void cell_figure(Figures& f, const std::string& agg) {
  const std::string steady_dir = input_dir_at(f.work, agg, "steady", 0, f.fs);
  const Configuration c =
      parse_configuration(f.fs.read(steady_dir + "/state.gfc"), steady_dir + "/state.gfc");
  std::string disks = "# x y radius rgb (flowing disks blue, wall disks grey)\n";
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const bool wall = c.particles.body[i] != Body::kFlowing;
    disks += num(c.particles.x[i]) + " " + num(c.particles.y[i]) + " " +
             num(c.particles.radius[i]) + " " + (wall ? "7368816" : "4620980") + "\n";
  }
  f.fs.write_atomic(f.fig + "cell_" + f.cell + ".dat", disks);
  const double L = c.cell.length, y0 = c.cell.wall_bottom - c.cell.wall_thickness,
               y1 = c.cell.wall_top + c.cell.wall_thickness;
  const int height = std::max(200, static_cast<int>(900.0 * (y1 - y0 + 2.0) / (L + 2.0)));
  f.draw("cell",
         "set size ratio -1\nunset key\nset xlabel 'x / d'\nset ylabel 'y / d'\nset xrange "
         "[-1:" +
             num(L + 1.0) + "]\nset yrange [" + num(y0 - 1.0) + ":" + num(y1 + 1.0) +
             "]\nset arrow from 0," + num(y0) + " to 0," + num(y1) +
             " nohead dt 2 lc 'black'\nset arrow from " + num(L) + "," + num(y0) + " to " + num(L) +
             "," + num(y1) + " nohead dt 2 lc 'black'\nplot 'cell_" + f.cell +
             ".dat' using 1:2:3:4 with circles lc rgb variable fs solid 0.7 border\n",
         900, height, /*png_only=*/true);
  f.add("cell",
        "Fig. 1a: the cell at " + f.fits.state_points[f.densest].label +
            " after the constant-volume shear (wall disks grey; x periodic, dashed)",
        "png");
}

/// Fig. 2: phi(y) in the two phases and u(y), densest state point.
void profiles_figure(Figures& f, const std::string& agg) {
  const StatePointFit& sp = f.fits.state_points[f.densest];
  const Table prof = parse_csv(f.fs.read(agg + "/profiles.csv"), agg + "/profiles.csv");
  const auto ti = prof.numbers("time_index"), tt = prof.numbers("time"), y = prof.numbers("y"),
             phi = prof.numbers("phi"), u = prof.numbers("u");
  std::size_t times = 0;
  for (double v : ti) times = std::max(times, static_cast<std::size_t>(v) + 1);
  std::size_t peak = times - 1;
  if (sp.maximum.quality.usable()) {
    const double tp = sp.maximum.time;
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
    return "'profiles_" + f.cell + ".dat' index " + std::to_string(b) + " using " +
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
  f.fs.write_atomic(f.fig + "profiles_" + f.cell + ".dat",
                    "# blocks: time y phi u, one per sample time (see the plot script)\n" + blocks);
  auto strip = [](std::string p) { return p.substr(0, p.size() - 2) + "\n"; };
  f.draw("profiles",
         "set multiplot layout 1,3 title 'State point " + sp.label +
             "'\nset grid\nset key bottom left font ',8'\nset ylabel 'y / d'\nset xlabel "
             "'{/Symbol f}'\nset title '(a) first phase'\nplot " +
             strip(plot1) + "set title '(b) second phase (thick: end of the half period)'\nplot " +
             strip(plot2) + "set title '(c) u(y), d {/Symbol g}_w'\nset xlabel 'u'\nplot " +
             strip(plot3) + "unset multiplot\n",
         1200, 480);
  f.add("profiles",
        "Fig. 2: phi(y) in the first phase up to the maximum of phi_c (dashed) and "
        "after it, and u(y), at " +
            sp.label);
}

/// Fig. 3: mu-I and phi-I trajectories over the steady laws (open circles: steady values).
void trajectory_figures(Figures& f) {
  const an::MuOfIFit& mi = f.fits.steady.mu_of_i;
  const json& paper = f.paper;
  // The paper's curves unless the study compares with no paper cell (null).
  const bool with_paper = !paper.is_null();
  f.draw("mu_I",
         f.common + f.labels + "set xlabel 'I_c'\nset ylabel '{/Symbol m}_c'\n" +
             (with_paper ? "mu1=" + num(paper["mu1"].get<double>()) +
                               "; mu2=" + num(paper["mu2"].get<double>()) +
                               "; I0=" + num(paper["I0"].get<double>()) + "\n"
                         : std::string()) +
             "g1=" + num(mi.mu1.value) + "; g2=" + num(mi.mu2.value) + "; gI0=" + num(mi.i0.value) +
             "\nset xrange [0:*]\nset yrange [0:*]\n" + f.each +
             "(column(1)==k && $8>0 ? $8 : NaN):6 with linespoints pt 7 ps 0.5" + f.title + ", " +
             f.sp_file + " using 1:2 with points pt 6 ps 2 lc 'black' title 'steady'" +
             (with_paper ? ", mu1 + (mu2-mu1)/(1+I0/x) with lines lw 2 lc 'black' title 'paper "
                           "{/Symbol m}(I)'"
                         : "") +
             (mi.quality.usable()
                  ? ", g1 + (g2-g1)/(1+gI0/x) with lines lw 2 dt 2 lc 'red' title 'granflow "
                    "fit'"
                  : "") +
             "\n");
  f.add("mu_I", "Fig. 3a: mu_c(t) against I_c(t) after the reversal over the steady mu(I)");
  const an::PackingLawFit& pi = f.fits.steady.phi_of_i;
  f.draw("phi_I",
         f.common + f.labels + "set xlabel 'I_c'\nset ylabel '{/Symbol f}_c'\n" +
             (with_paper ? "ps=" + num(paper["phi_star"].get<double>()) +
                               "; pm=" + num(paper["m"].get<double>()) + "\n"
                         : std::string()) +
             "gs=" + num(pi.phi_max.value) + "; gm=" + num(pi.slope_m.value) +
             "\nset xrange [0:*]\n" + f.each +
             "(column(1)==k && $8>0 ? $8 : NaN):4 with linespoints pt 7 ps 0.5" + f.title + ", " +
             f.sp_file + " using 1:3 with points pt 6 ps 2 lc 'black' title 'steady'" +
             (with_paper ? ", ps - pm*x with lines lw 2 lc 'black' title 'paper {/Symbol f}(I)'"
                         : "") +
             (pi.quality.usable() ? ", gs - gm*x with lines lw 2 dt 2 lc 'red' title 'granflow fit'"
                                  : "") +
             "\n");
  f.add("phi_I", "Fig. 3b: phi_c(t) against I_c(t) after the reversal over the steady phi(I)");
}

/// Figs. 4a, 4b and phi_c(t): one curve per state point from series.csv against the time
/// since the reversal (log scale): column y (4 phi_c, 10 Delta mu, 12 kappa) against 3, with
/// error bars from column \a error when given (0 where it is NaN: no bootstrap).
void series_figure(Figures& f, const std::string& name, const std::string& ylabel, int y,
                   const std::string& caption, int error = 0) {
  const std::string e = std::to_string(error);
  f.draw(
      name,
      f.common + f.labels + "set xlabel '{/Symbol g}_w t'\nset ylabel '" + ylabel +
          "'\nset logscale x\n" + f.each + "(column(1)==k ? $3 : NaN):" + std::to_string(y) +
          (error > 0 ? ":($" + e + " == $" + e + " ? $" + e + " : 0) with yerrorlines pt 7 ps 0.5"
                     : std::string(" with linespoints pt 7 ps 0.5")) +
          f.title + "\n");
  f.add(name, caption);
}

/// Fig. 4c: the first phase only (the points of the chi fit), with the fitted chi(kappa).
void collapse_figure(Figures& f) {
  f.fs.write_atomic(f.fig + "collapse_" + f.cell + ".csv", f.fs.read(f.fdir + "/collapse.csv"));
  const an::NonlocalCollapse& c = f.fits.collapse.fit;
  std::string curves;
  if (c.quality.usable())
    curves += ", " + num(c.a.value) + "*x/(1+" + num(c.b.value) +
              "*abs(x)) with lines lw 2 lc 'black' title '{/Symbol c} = a{/Symbol k}/(1+b|{/Symbol "
              "k}|)'";
  if (c.linear_quality.usable())
    curves += ", (abs(x) <= " + num(c.linear_max_kappa) + " ? " + num(c.linear_slope.value) +
              "*x : NaN) with lines lw 2 dt 2 lc 'red' title 'linear, small {/Symbol k}'";
  f.draw("collapse", f.common + f.labels +
                         "set xlabel '{/Symbol k}'\nset ylabel '{/Symbol D}{/Symbol m}'\n" +
                         "set samples 400\nplot for [k=0:" + f.last_k + "] 'collapse_" + f.cell +
                         ".csv' using (column(1)==k ? $3 : NaN):4:($6 == $6 ? $6 : 0):($5 == "
                         "$5 ? $5 : 0) with xyerrorbars pt 7 ps 0.6" +
                         f.title + curves + "\n");
  f.add("collapse",
        "Fig. 4c: Delta mu against kappa in the first phase (from the turn of the centre to the "
        "maximum of phi_c) over all state points, with the fitted chi(kappa)");
}

/// Fig. 5: tau_1 and tau_2 against the distance to phi*_G, with the linear laws.
void tau_figure(Figures& f) {
  const double phi_star_g = f.fits.steady.phi_g_of_i_g.phi_max.value;
  if (!std::isfinite(phi_star_g)) {
    f.md += "*No fig. 5: phi*_G could not be fitted.*\n\n";
    return;
  }
  auto law = [&](const an::LineFit& l, const std::string& var) {
    return f.fits.laws.fitted && l.quality.usable()
               ? ", " + num(l.intercept.value) + " + " + num(l.slope.value) + "*" + var +
                     " with lines lc 'red' title 'linear fit'"
               : std::string();
  };
  // gnuplot stops on a plot without a single defined point: such a panel says so instead.
  auto panel = [&](bool any, const std::string& columns, const std::string& name,
                   const std::string& fit) {
    return any ? "set xrange [0:*]\nset yrange [0:*]\nplot " + f.sp_file + " using " + columns +
                     " with yerrorbars pt 7 lc 'black' title '" + name + "'" + fit + "\n"
               : placeholder_plot("no usable " + name);
  };
  f.draw("tau",
         f.common +
             "set multiplot layout 1,2\nset key top left\nset xlabel '{/Symbol f}*_G - "
             "{/Symbol f}_G'\nset ylabel '{/Symbol t}_1 {/Symbol g}_w'\n" +
             panel(f.usable1, "5:6:7", "{/Symbol t}_1", law(f.fits.laws.tau1_vs_distance, "x")) +
             "set xlabel '({/Symbol f}*_G - {/Symbol f}_G)^{3/2}'\nset ylabel '{/Symbol "
             "t}_2 {/Symbol g}_w'\n" +
             panel(f.usable2, "($5**1.5):8:9", "{/Symbol t}_2",
                   law(f.fits.laws.tau2_vs_distance_3_2, "x")) +
             "unset multiplot\n",
         960, 420);
  f.add("tau",
        "Fig. 5: tau_1 against phi*_G - phi_G and tau_2 against (phi*_G - phi_G)^(3/2), "
        "phi*_G = " +
            num(phi_star_g) + " from this study's phi_G(I_G) fit");
}

/// The fabric through the relaxation: the central band's a_s(t) per state point against the
/// time since the reversal (log scale), with its fit (what the paper does not show).
void fabric_figure(Figures& f) {
  f.fs.write_atomic(f.fig + "fabric_" + f.cell + ".csv", f.fs.read(f.fdir + "/fabric.csv"));
  f.draw("fabric", f.common + f.labels +
                       "set xlabel '{/Symbol g}_w t'\nset ylabel 'a_s = -4 s F_{xy}'\nset "
                       "logscale x\nplot for [k=0:" +
                       f.last_k + "] 'fabric_" + f.cell +
                       ".csv' using (column(1)==k ? $3 : NaN):4:5 with yerrorlines pt 7 ps 0.5" +
                       f.title + "\n");
  f.add("fabric",
        "The contact fabric of the central band after the reversal: its shear component a_s "
        "along the new drive, from the old steady orientation (negative) to the new one");
  bool axes = false;
  for (const StatePointFit& sp : f.fits.state_points)
    axes = axes || (sp.fabric && sp.fabric->orientation);
  if (!axes) return;
  const std::string each = "plot for [k=0:" + f.last_k + "] 'fabric_" + f.cell +
                           ".csv' using (column(1)==k ? $3 : NaN):";
  f.draw("fabric_axes",
         f.common + f.labels +
             "set multiplot layout 1,2\nset logscale x\nset xlabel '{/Symbol g}_w t'\nset "
             "ylabel 'anisotropy a'\n" +
             each + "6 with linespoints pt 7 ps 0.5" + f.title +
             "\nset ylabel '{/Symbol q}_a (degrees)'\n" + each + "7 with linespoints pt 7 ps 0.5" +
             f.title + "\nunset multiplot\n",
         1100, 440);
  f.add("fabric_axes",
        "The principal axes of the central band's fabric after the reversal: the anisotropy a "
        "dips while the major axis turns from the old orientation (+45 degrees along the new "
        "drive) to the new one (-45, or 135 when it turns the other way)");
}

}  // namespace

std::string cell_figures(const std::string& out, const std::string& work, const std::string& fdir,
                         const FitsDocument& fits, const json& paper, FileSystem& fs) {
  Figures f(out, work, fdir, fits, paper, fs);
  f.cell = fits.cell;
  f.fig = out + "/figures/";
  // The reversal state points come first (the steady-only ones, with no series, after
  // them); the densest of them is the last.
  for (std::size_t k = 0; k < fits.state_points.size(); ++k)
    if (!fits.state_points[k].steady_only) f.densest = k;
  f.last_k = std::to_string(f.densest);
  fs.write_atomic(f.fig + "series_" + f.cell + ".csv", fs.read(fdir + "/series.csv"));
  f.series = "series_" + f.cell + ".csv";
  f.common = "set datafile separator ','\nset key outside right\nset grid\n";
  f.each = "plot for [k=0:" + f.last_k + "] '" + f.series + "' using ";
  f.title = " title sprintf('%s', word(labels, k+1))";
  f.labels = "labels = \"";
  for (const StatePointFit& sp : fits.state_points) {
    std::string l = sp.label;
    for (auto& ch : l)
      if (ch == ' ') ch = '_';
    f.labels += l + " ";
  }
  f.labels += "\"\n";
  write_steady_points(f);
  f.sp_file = "'steady_" + f.cell + ".csv'";
  f.md = "\n### Figures, cell " + f.cell + "\n\n";
  // Figs. 1a and 2 read the densest (last) state point's aggregate and its steady state.
  const std::string agg = input_dir_at(work, fdir, "aggregate", f.densest, fs);
  cell_figure(f, agg);
  profiles_figure(f, agg);
  trajectory_figures(f);
  series_figure(f, "delta_mu", "{/Symbol D}{/Symbol m}", 10, "Fig. 4a: Delta mu(t) in the centre");
  series_figure(f, "kappa", "{/Symbol k}", 12,
                "Fig. 4b: kappa(t) = d^2 I''/I in the centre (errors: bootstrap over half periods)",
                13);
  collapse_figure(f);
  series_figure(f, "phi_c", "{/Symbol f}_c", 4,
                "phi_c(t) in the centre: the first phase ends at its maximum");
  tau_figure(f);
  if (fits.has_fabric()) fabric_figure(f);
  if (!f.ok)
    return "\n*gnuplot failed on some figures of cell " + f.cell + "; the tables are complete.*\n" +
           f.md;
  return f.md;
}

}  // namespace granflow::workflow
