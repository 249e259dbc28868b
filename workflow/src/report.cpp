// The report task: tables, figures, report.md and report.html (report.hpp).
#include "granflow/workflow/report.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/csv.hpp"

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
    for (const auto& h : header) out += h + " | ";
    out += "\n|";
    for (std::size_t k = 0; k < header.size(); ++k) out += "---|";
    out += "\n";
    for (const auto& r : rows) {
      out += "| ";
      for (const auto& c : r) out += c + " | ";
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

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

/// Runs a gnuplot script once for SVG and once for PNG; false if gnuplot failed.
bool plot(const std::string& dir, const std::string& name, const std::string& body,
          FileSystem& fs) {
  bool ok = true;
  for (const char* kind : {"svg", "png"}) {
    const std::string term = std::string(kind) == "svg"
                                 ? "set terminal svg size 720,480 dynamic enhanced font 'sans,12'"
                                 : "set terminal pngcairo size 900,600 enhanced font 'sans,11'";
    const std::string script = dir + "/figures/" + name + "." + kind + ".gp";
    fs.write_atomic(script, term + "\nset output '" + name + "." + kind + "'\n" + body);
    ok = ok && std::system(("cd '" + dir + "/figures' && gnuplot '" + name + "." + kind +
                            ".gp' 2>/dev/null")
                               .c_str()) == 0;
  }
  return ok;
}

}  // namespace

json paper_values(const std::string& cell) {
  // Published values: mu(I) and phi(I) fits of the central region, phi_G(I_G) of the cell.
  const bool h2 = cell == "H2";
  return {{"mu1", 0.277}, {"mu2", 0.85},
          {"I0", 0.364},  {"phi_star", h2 ? 0.818 : 0.813},
          {"m", 0.28},    {"phi_star_G", h2 ? 0.813 : 0.805}};
}

void run_report_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& p = task["params"];
  const std::string work = task["work"].get<std::string>();
  fs.make_dirs(dir + "/report/figures");
  fs.make_dirs(dir + "/report/tables");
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
  md += "\n## Manifest summary\n\n```json\n" + p["manifest"].dump(2) + "\n```\n";
  std::vector<ReportTable> tables;
  std::string figure_md;
  for (const json& in : task["inputs"]) {
    if (in["kind"] != "fit") continue;
    const std::string fdir = work + "/tasks/" + in["dir"].get<std::string>();
    const json fits = json::parse(fs.read(fdir + "/fits.json"));
    const std::string cell = fits["cell"].get<std::string>();
    const json paper = paper_values(p["report"]["paper_reference"] == "H2" ? "H2" : "H1");
    // Steady state per state point.
    ReportTable steady{"steady_" + cell,
                       "Steady state per state point, cell " + cell,
                       {"state point", "phi_G", "I_G", "phi_c", "I_c", "mu_c"},
                       {}};
    ReportTable relax{"relaxation_" + cell,
                      "Relaxation after reversal, cell " + cell,
                      {"state point", "phi_G", "time of max phi_c", "tau_1", "tau_1 (bootstrap)",
                       "tau_2", "tau_2 (bootstrap)"},
                      {}};
    for (const json& sp : fits["state_points"]) {
      steady.rows.push_back({sp["label"], pm(sp["phi_G"], 4), pm(sp["I_G"]), pm(sp["phi_c"], 4),
                             pm(sp["I_c"]), pm(sp["mu_c"])});
      auto tau = [&](const char* k) { return fit_cell(sp[k], sp[k]["tau"]); };
      auto bs = [&](const char* k) -> std::string {
        if (!sp.contains("bootstrap")) return "—";
        const json& b = sp["bootstrap"][k];
        if (!b["quality"]["usable"].get<bool>())
          return "not estimated: " + b["quality"]["status"].get<std::string>();
        return pm({{"value", b["value"]}, {"error", b["standard_error"]}});
      };
      const std::string peak = sp["maximum"]["quality"]["usable"].get<bool>()
                                   ? pm({{"value", sp["maximum"]["time"]}, {"error", nullptr}})
                                   : "no maximum";
      relax.rows.push_back({sp["label"], pm(sp["phi_G"], 4), peak, tau("tau1"), bs("tau1"),
                            tau("tau2"), bs("tau2")});
    }
    const json& st = fits["steady"];
    ReportTable params{"fits_" + cell,
                       "Steady-state fits beside the paper's values, cell " + cell,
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
    // Figures: data from the fit's series.csv.
    if (figures) {
      fs.write_atomic(out + "/figures/series_" + cell + ".csv", fs.read(fdir + "/series.csv"));
      const std::string s = "series_" + cell + ".csv";
      const std::string common = "set datafile separator ','\nset key outside right\nset grid\n";
      bool ok = plot(
          out, "mu_I_" + cell,
          common + "set xlabel 'I_c'\nset ylabel '{/Symbol m}_c'\nmu1=" +
              std::to_string(paper["mu1"].get<double>()) +
              "; mu2=" + std::to_string(paper["mu2"].get<double>()) + "; I0=" +
              std::to_string(paper["I0"].get<double>()) + "\nset xrange [0:*]\nplot for [k=0:" +
              std::to_string(fits["state_points"].size() - 1) + "] '" + s +
              "' using (column(1)==k && $8>0 ? $8 : NaN):6 with linespoints title sprintf('state "
              "point %d', k+1), "
              "mu1 + (mu2-mu1)/(1+I0/x) with lines lw 2 lc 'black' title 'paper {/Symbol m}(I)'\n",
          fs);
      ok = ok && plot(out, "delta_mu_" + cell,
                      common +
                          "set xlabel '{/Symbol g}_w t'\nset ylabel '{/Symbol D}{/Symbol m}'\nset "
                          "logscale x\nplot for [k=0:" +
                          std::to_string(fits["state_points"].size() - 1) + "] '" + s +
                          "' using (column(1)==k ? $3 : NaN):10 with linespoints title "
                          "sprintf('state point %d', k+1)\n",
                      fs);
      ok = ok && plot(out, "phi_c_" + cell,
                      common +
                          "set xlabel '{/Symbol g}_w t'\nset ylabel '{/Symbol f}_c'\nset logscale "
                          "x\nplot for [k=0:" +
                          std::to_string(fits["state_points"].size() - 1) + "] '" + s +
                          "' using (column(1)==k ? $3 : NaN):4 with linespoints title "
                          "sprintf('state point %d', k+1)\n",
                      fs);
      ok =
          ok &&
          plot(out, "collapse_" + cell,
               common +
                   "set xlabel '{/Symbol k}'\nset ylabel '{/Symbol D}{/Symbol m}'\nplot for [k=0:" +
                   std::to_string(fits["state_points"].size() - 1) + "] '" + s +
                   "' using (column(1)==k ? $12 : NaN):10 with points title sprintf('state point "
                   "%d', k+1)\n",
               fs);
      if (!ok)
        figure_md +=
            "\n*gnuplot failed on the figures of cell " + cell + "; the tables are complete.*\n";
      figure_md += "\n### Figures, cell " + cell + "\n\n";
      for (const char* f : {"mu_I", "phi_c", "delta_mu", "collapse"})
        figure_md +=
            std::string("![") + f + " " + cell + "](figures/" + f + "_" + cell + ".svg)\n\n";
    }
  }
  md += "\n## Tables\n";
  for (const ReportTable& t : tables) {
    md += "\n### " + t.caption + "\n\n" + t.markdown();
    fs.write_atomic(out + "/tables/" + t.name + ".csv", t.csv());
    fs.write_atomic(out + "/tables/" + t.name + ".tex", t.latex());
  }
  md += "\n## Figures\n";
  md += figures ? figure_md
                : (p["report"]["figures"].get<bool>()
                       ? "\n*gnuplot is not installed: no figures (apt-get install gnuplot-nox).*\n"
                       : "\n*Figures are switched off in the manifest.*\n");
  fs.write_atomic(out + "/report.md", md);
  // HTML: the same content; tables and headings converted, the rest preformatted.
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>granflow report</title><style>"
      "body{font-family:sans-serif;max-width:60em;margin:auto}table{border-collapse:collapse}"
      "td,th{border:1px solid #999;padding:2px 6px}</style></head><body>\n";
  std::istringstream in(md);
  std::string line;
  bool pre = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      html += pre ? "</pre>\n" : "<pre>\n";
      pre = !pre;
    } else if (pre) {
      html += line + "\n";
    } else if (line.rfind("### ", 0) == 0) {
      html += "<h3>" + line.substr(4) + "</h3>\n";
    } else if (line.rfind("## ", 0) == 0) {
      html += "<h2>" + line.substr(3) + "</h2>\n";
    } else if (line.rfind("# ", 0) == 0) {
      html += "<h1>" + line.substr(2) + "</h1>\n";
    } else if (line.rfind("|", 0) == 0) {
      if (line.find("---") != std::string::npos) continue;
      html += "<tr>";
      std::istringstream cells(line.substr(1));
      for (std::string cell; std::getline(cells, cell, '|');)
        if (!cell.empty() && cell != " ") html += "<td>" + cell + "</td>";
      html += "</tr>\n";
    } else if (line.rfind("![", 0) == 0) {
      const auto a = line.find("](") + 2;
      html += "<p><img src='" + line.substr(a, line.size() - a - 1) + "' width='640'></p>\n";
    } else {
      html += "<p>" + line + "</p>\n";
    }
  }
  html += "</body></html>\n";
  // Wrap runs of table rows.
  std::string wrapped;
  bool in_table = false;
  std::istringstream hs(html);
  while (std::getline(hs, line)) {
    const bool row = line.rfind("<tr>", 0) == 0;
    if (row && !in_table) wrapped += "<table>\n";
    if (!row && in_table) wrapped += "</table>\n";
    in_table = row;
    wrapped += line + "\n";
  }
  fs.write_atomic(out + "/report.html", wrapped);
  // Publish: the whole report directory replaces reports/<study>/ in one rename.
  const std::string target = task["reports"].get<std::string>();
  const std::string staging = target + ".new." + std::to_string(::getpid()),
                    old = target + ".old." + std::to_string(::getpid());
  const auto parent = std::filesystem::path(target).parent_path();
  if (!parent.empty()) fs.make_dirs(parent.string());
  fs.remove_all(staging);
  std::error_code ec;
  std::filesystem::copy(out, staging, std::filesystem::copy_options::recursive, ec);
  if (ec) throw RunError("cannot write the report to " + staging + ": " + ec.message());
  if (fs.exists(target)) fs.rename(target, old);
  fs.rename(staging, target);
  fs.remove_all(old);
}

}  // namespace granflow::workflow
