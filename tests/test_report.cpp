// The report task on a fixed dataset (tests/data/report) against its versioned reference:
// tables and report text byte for byte; figures exist and are SVG / PNG when gnuplot is there.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "granflow/geometry/atomic_file.hpp"
#include "granflow/workflow/build_info.hpp"
#include "granflow/workflow/fits_document.hpp"
#include "granflow/workflow/report.hpp"
#include "granflow/workflow/report_html.hpp"

using namespace granflow;
using namespace granflow::workflow;
namespace fs = std::filesystem;

namespace {

/// A report task over the fit tasks \a fits in work/tasks under \a tmp, publishing to
/// reports/ there (inputs numbered 0123456789abcdef0123, ...0124, ...).
nlohmann::json report_task(const fs::path& tmp, const std::vector<std::string>& fits,
                           const std::string& study, const nlohmann::json& report) {
  nlohmann::json inputs = nlohmann::json::array();
  for (std::size_t k = 0; k < fits.size(); ++k)
    inputs.push_back(
        {{"id", "0123456789abcdef012" + std::to_string(3 + k)}, {"kind", "fit"}, {"dir", fits[k]}});
  return {{"id", "fixture"},
          {"kind", "report"},
          {"work", (tmp / "work").string()},
          {"reports", (tmp / "reports").string()},
          {"inputs", inputs},
          {"identity", {{"engine", "granflow 0.1.0"}}},
          {"params",
           {{"study", study},
            {"title", ""},
            {"report", report},
            {"manifest", nlohmann::json::object()},
            {"manifest_sha256", "fixture"}}}};
}

/// Runs \a task in a fresh task directory tmp/task.
void run_in(const nlohmann::json& task, const fs::path& tmp) {
  fs::remove_all(tmp / "task");
  fs::create_directories(tmp / "task");
  RealFileSystem files;
  run_report_task(task, (tmp / "task").string(), files);
}

}  // namespace

TEST_CASE("the report of a fixed dataset equals its versioned reference", "[report]") {
  const std::string data = GRANFLOW_SOURCE_DIR "/tests/data/report";
  const fs::path tmp =
      fs::temp_directory_path() / ("granflow-report-test-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  // The task directory's name holds a quote and a command substitution: the figures must
  // come out (no shell parses the name) and nothing may run.
  const fs::path task_dir = tmp / "o'brien $(touch pwned)" / "task";
  fs::create_directories(task_dir);
  nlohmann::json task = {
      {"id", "fixture"},
      {"kind", "report"},
      {"label", "smoke"},
      {"dir", "report-smoke-fixture"},
      {"work", data + "/study"},
      {"reports", (tmp / "reports" / "smoke").string()},
      {"inputs", {{{"id", "0123456789abcdef0123"}, {"kind", "fit"}, {"dir", "fit-S-fixture"}}}},
      {"identity", {{"engine", "granflow 0.1.0"}}},
      {"params",
       {{"study", "smoke"},
        {"title", "Smoke study: a small cell through every task"},
        {"report",
         {{"figures", true},
          {"paper_reference", "H1"},
          {"discussion_text", "The *fixture* is too small for **fits**; <overlap>/d is text.\n"}}},
        {"manifest", {{"study", "smoke"}, {"schema", 1}}},
        {"manifest_sha256", "fixture"}}}};
  RealFileSystem files;
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp);
  run_report_task(task, task_dir.string(), files);
  fs::current_path(cwd);
  CHECK_FALSE(fs::exists(tmp / "pwned"));
  CHECK_FALSE(fs::exists(task_dir / "report" / "figures" / "pwned"));
  const fs::path out = tmp / "reports" / "smoke";
  const bool regenerate = std::getenv("GRANFLOW_REGENERATE_REFERENCE") != nullptr;
  const std::vector<std::string> compared = {"report.md",
                                             "report.html",
                                             "tables/steady_S.csv",
                                             "tables/steady_S.tex",
                                             "tables/fits_S.csv",
                                             "tables/fits_S.tex",
                                             "tables/relaxation_S.csv",
                                             "tables/relaxation_S.tex",
                                             "tables/laws_S.csv",
                                             "tables/laws_S.tex",
                                             "tables/fidelity_S.csv",
                                             "tables/fidelity_S.tex",
                                             "data/fits_S.json",
                                             "data/state_points.csv",
                                             "data/series.csv",
                                             "data/fits.json"};
  const bool gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  const std::string this_build = build_summary(build_info());
  {
    // Provenance: the fit's record names its build, the aggregates' records have none.
    const std::string md = read_file((out / "report.md").string());
    CHECK(md.find("| granflow 0.1.0, git 0123456789ab, GNU 12.2.0 Release -O3 -DNDEBUG, Boost "
                  "1.74.0, Eigen 3.4.0, GSL 2.7.1, md4c 0.4.8, nlohmann_json 3.11.2 | 1 fit |") !=
          std::string::npos);
    CHECK(md.find("| not recorded | 3 aggregate |") != std::string::npos);
    CHECK(md.find("| " + this_build + " | this report |") != std::string::npos);
  }
  for (const std::string& name : compared) {
    INFO(name);
    REQUIRE(fs::exists(out / name));
    std::string got = read_file((out / name).string());
    // The report names its own build (revision, compiler, flags): one fixed word in the
    // reference, so that it holds for every build.
    for (std::size_t at; (at = got.find(this_build)) != std::string::npos;)
      got.replace(at, this_build.size(), "THIS-BUILD");
    // The embedded figures' bytes are gnuplot's (its version, its fonts): one word too.
    for (std::size_t at = got.find(";base64,"); at != std::string::npos;
         at = got.find(";base64,", at + 1)) {
      const std::size_t end = got.find('"', at);
      got.replace(at + 8, end - at - 8, "BYTES");
    }
    const fs::path expected = fs::path(data) / "expected" / name;
    if (regenerate) {
      fs::create_directories(expected.parent_path());
      write_file_atomic(expected.string(), got);
    }
    if (!gnuplot && (name == "report.md" || name == "report.html"))
      continue;  // figure links differ
    CHECK(got == read_file(expected.string()));
  }
  // The fidelity table: the fixture's phi*_G = 0.80864 +- 0.0059 is 0.6 of its errors from
  // the paper's 0.805, its phi* = 0.79296 +- 0.0044 4.6 from 0.813 (by hand); the paper's
  // values come from data/paper-reference.json.
  {
    const std::string csv = read_file((out / "tables" / "fidelity_S.csv").string());
    CHECK(csv.find("phi*_G (phi_G(I_G)),0.805,0.8086 ± 0.0059,agrees within 2 sigma (0.6 sigma)") !=
          std::string::npos);
    CHECK(csv.find("phi* (phi(I)),0.813,0.793 ± 0.0044,differs by 4.6 sigma") != std::string::npos);
    CHECK(csv.find("mu1 (mu(I)),0.277,not fitted") != std::string::npos);
  }
  // The HTML parses: every tag closed in order, no Markdown left as text, every table of the
  // Markdown a <table> with its header.
  {
    const std::string html = read_file((out / "report.html").string());
    const std::string md = read_file((out / "report.md").string());
    std::vector<std::string> open;
    bool balanced = true;
    for (std::size_t at = html.find('<'); at != std::string::npos; at = html.find('<', at + 1)) {
      if (html.compare(at, 2, "<!") == 0) continue;
      const std::size_t end = html.find_first_of(" >", at);
      const bool closing = html[at + 1] == '/';
      const std::string name = html.substr(at + (closing ? 2 : 1), end - at - (closing ? 2 : 1));
      if (name == "img" || name == "meta" || name == "br" || name == "hr") continue;
      if (!closing) {
        open.push_back(name);
      } else if (open.empty() || open.back() != name) {
        balanced = false;
        break;
      } else {
        open.pop_back();
      }
    }
    CHECK(balanced);
    CHECK(open.empty());
    CHECK(html.find("**") == std::string::npos);
    CHECK(html.find("```") == std::string::npos);
    CHECK(html.find("|---") == std::string::npos);
    std::size_t tables = 0;
    for (std::size_t at = md.find("\n|---"); at != std::string::npos;
         at = md.find("\n|---", at + 1))
      ++tables;
    std::size_t html_tables = 0;
    for (std::size_t at = html.find("<table>"); at != std::string::npos;
         at = html.find("<table>", at + 1))
      ++html_tables;
    CHECK(html_tables == tables);
    CHECK(html.find("<thead>") != std::string::npos);
    CHECK(html.find("<strong>fits</strong>") != std::string::npos);
    CHECK(html.find("&lt;overlap&gt;/d") != std::string::npos);
    // The page works copied alone: every figure is in it (the PNG beside each SVG).
    if (gnuplot) {
      CHECK(html.find("<img src=\"figures/") == std::string::npos);
      const std::string png = read_file((out / "figures" / "tau_S.png").string());
      CHECK(html.find("<img src=\"data:image/png;base64," + base64(png) + "\"") !=
            std::string::npos);
    }
    // Text with Markdown's punctuation in it stays text: the stars of phi*_G in a caption
    // are not emphasis (they were: "<em>Fig. 5: tau_1 against phi</em>_G ...").
    if (gnuplot) {
      CHECK(html.find("<em>Fig. 5: tau_1 against phi*_G - phi_G and tau_2 against (phi*_G - "
                      "phi_G)^(3/2)") != std::string::npos);
      CHECK(html.find("</em>_") == std::string::npos);
    }
  }
  if (gnuplot) {
    for (const char* f : {"profiles_S", "mu_I_S", "phi_I_S", "phi_c_S", "delta_mu_S", "kappa_S",
                          "collapse_S", "tau_S"}) {
      INFO(f);
      const std::string svg = read_file((out / "figures" / (std::string(f) + ".svg")).string());
      const std::string png = read_file((out / "figures" / (std::string(f) + ".png")).string());
      CHECK(svg.find("<svg") != std::string::npos);
      CHECK(png.substr(1, 3) == "PNG");
    }
    // The cell (fig. 1a) is a PNG alone: gnuplot's SVG draws each disk as two polygons of
    // ~100 vertices (3.5 MB for 970 disks). The report and the page show the PNG.
    CHECK_FALSE(fs::exists(out / "figures" / "cell_S.svg"));
    const std::string cell_png = read_file((out / "figures" / "cell_S.png").string());
    CHECK(cell_png.substr(1, 3) == "PNG");
    CHECK(read_file((out / "report.md").string()).find("](figures/cell_S.png)") !=
          std::string::npos);
    CHECK(read_file((out / "report.html").string())
              .find("<img src=\"data:image/png;base64," + base64(cell_png) + "\"") !=
          std::string::npos);
    // Every figure came out: the report does not say that gnuplot failed.
    CHECK(read_file((out / "report.md").string()).find("gnuplot failed") == std::string::npos);
    // Fig. 4c plots the first phase only (the chi fit's points, collapse.csv), not the whole
    // series, and draws the fitted chi(kappa) over them.
    const std::string gp = read_file((out / "figures" / "collapse_S.svg.gp").string());
    CHECK(gp.find("'collapse_S.csv'") != std::string::npos);
    CHECK(gp.find("series_S.csv") == std::string::npos);
    CHECK(gp.find("abs(x))") != std::string::npos);
    // kappa with its bootstrap errors, in figs. 4c (both axes' errors) and 4b.
    CHECK(gp.find("with xyerrorbars") != std::string::npos);
    CHECK(read_file((out / "figures" / "kappa_S.svg.gp").string()).find("with yerrorlines") !=
          std::string::npos);
    const std::string points = read_file((out / "figures" / "collapse_S.csv").string());
    const nlohmann::json fits =
        nlohmann::json::parse(read_file(data + "/study/tasks/fit-S-fixture/fits.json"));
    CHECK(static_cast<std::size_t>(std::count(points.begin(), points.end(), '\n')) ==
          1 + fits["collapse"]["points"].get<std::size_t>());
    // Fig. 1a draws every disk of the fixture's configuration.
    const std::string cell = read_file((out / "figures" / "cell_S.dat").string());
    CHECK(std::count(cell.begin(), cell.end(), '\n') == 1 + 210);
  } else {
    CHECK(read_file((out / "report.md").string()).find("gnuplot is not installed") !=
          std::string::npos);
  }
  fs::remove_all(tmp);
}

TEST_CASE("paper_reference chooses the paper's values beside the fits, and none prints none",
          "[report]") {
  // The fixture's fit (cell S) against the paper's H2 (phi* = 0.818, data/paper-reference.json)
  // and against none: no paper value in the steady fits' table, no fidelity table, and no
  // paper curve in figs. 3a and 3b (before: "none" still printed H1's values and curves).
  const std::string data = GRANFLOW_SOURCE_DIR "/tests/data/report";
  const fs::path tmp =
      fs::temp_directory_path() / ("granflow-paper-reference-test-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp / "work");
  fs::copy(data + "/study/tasks", tmp / "work" / "tasks", fs::copy_options::recursive);
  const bool gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  const fs::path out = tmp / "reports";
  run_in(
      report_task(tmp, {"fit-S-fixture"}, "ref", {{"figures", false}, {"paper_reference", "H2"}}),
      tmp);
  const std::string h2 = read_file((out / "tables" / "fits_S.csv").string());
  INFO(h2);
  const auto phi_at = h2.find("\nphi*,");
  REQUIRE(phi_at != std::string::npos);
  const std::string phi_line = h2.substr(phi_at + 1, h2.find('\n', phi_at + 1) - phi_at - 1);
  CHECK(phi_line.substr(phi_line.rfind(',')) == ",0.818");
  CHECK(fs::exists(out / "tables" / "fidelity_S.csv"));
  run_in(report_task(tmp, {"fit-S-fixture"}, "ref",
                     {{"figures", gnuplot}, {"paper_reference", "none"}}),
         tmp);
  const std::string none = read_file((out / "tables" / "fits_S.csv").string());
  INFO(none);
  for (const char* p : {"mu1", "mu2", "I0", "phi*", "m", "phi*_G"}) {
    const auto at = none.find("\n" + std::string(p) + ",");
    REQUIRE(at != std::string::npos);
    const std::string line = none.substr(at + 1, none.find('\n', at + 1) - at - 1);
    CHECK(line.substr(line.rfind(',')) == ",—");
  }
  CHECK_FALSE(fs::exists(out / "tables" / "fidelity_S.csv"));
  if (gnuplot)
    for (const char* f : {"mu_I_S", "phi_I_S"}) {
      const std::string gp = read_file((out / "figures" / (std::string(f) + ".svg.gp")).string());
      INFO(gp);
      CHECK(gp.find("paper") == std::string::npos);
      CHECK(gp.find("title 'steady'") != std::string::npos);  // the figure is still drawn
    }
  fs::remove_all(tmp);
}

TEST_CASE("with variants the report opens with a sensitivity table, state points by label",
          "[report]") {
  // The fixture's fits as the default variant and as a variant that ran only its densest
  // state point with every phi_c 0.03 higher.
  const std::string data = GRANFLOW_SOURCE_DIR "/tests/data/report";
  const fs::path tmp =
      fs::temp_directory_path() / ("granflow-sensitivity-test-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  nlohmann::json base =
      nlohmann::json::parse(read_file(data + "/study/tasks/fit-S-fixture/fits.json"));
  base["variant"] = "default";
  base["cell_name"] = "S";
  base["cell"] = "default.S";
  nlohmann::json other = base;
  other["variant"] = "dense";
  other["cell"] = "dense.S";
  other["state_points"] = nlohmann::json::array({base["state_points"].back()});
  nlohmann::json& phi = other["state_points"][0]["phi_c"];
  phi["value"] = phi["value"].get<double>() + 0.03;
  for (auto* f : {&base, &other})
    for (auto& sp : (*f)["state_points"])
      sp["label"] = (*f)["variant"].get<std::string>() + "/" + sp["label"].get<std::string>();
  // The fixture's tasks behind the fits (the tidy data reads every state point's axes from
  // them); the dense variant's fit has the densest state point only.
  fs::create_directories(tmp / "work");
  fs::copy(data + "/study/tasks", tmp / "work" / "tasks", fs::copy_options::recursive);
  nlohmann::json fit_task =
      nlohmann::json::parse(read_file(data + "/study/tasks/fit-S-fixture/task.json"));
  const std::string series = read_file(data + "/study/tasks/fit-S-fixture/series.csv");
  std::string dense_series = series.substr(0, series.find('\n') + 1);
  for (std::size_t at = series.find("\n2,"); at != std::string::npos;
       at = series.find("\n2,", at + 1))
    dense_series += "0" + series.substr(at + 2, series.find('\n', at + 1) - at - 1) + "\n";
  for (const char* v : {"default", "dense"}) {
    const fs::path fdir = tmp / "work" / "tasks" / (std::string("fit-") + v);
    fs::create_directories(fdir);
    const bool dense = std::string(v) == "dense";
    write_file_atomic((fdir / "fits.json").string(), (dense ? other : base).dump());
    nlohmann::json t = fit_task;
    if (dense) t["inputs"] = nlohmann::json::array({fit_task["inputs"].back()});
    write_file_atomic((fdir / "task.json").string(), t.dump());
    write_file_atomic((fdir / "series.csv").string(), dense ? dense_series : series);
    fs::copy_file(data + "/study/tasks/fit-S-fixture/collapse.csv", fdir / "collapse.csv");
  }
  nlohmann::json task = report_task(tmp, {"fit-default", "fit-dense"}, "v",
                                    {{"figures", false}, {"paper_reference", "H1"}});
  run_in(task, tmp);
  const std::string csv = read_file((tmp / "reports" / "tables" / "sensitivity_S.csv").string());
  INFO(csv);
  CHECK(csv.rfind("observable,state point,default,dense\n", 0) == 0);
  const std::string label = base["state_points"].back()["label"].get<std::string>().substr(8);
  const auto row = csv.find("phi_c," + label + ",");
  REQUIRE(row != std::string::npos);
  const std::string line = csv.substr(row, csv.find('\n', row) - row);
  CHECK(line.find("(+") != std::string::npos);  // the shift, positive
  // The other state points have no counterpart in the variant.
  const std::string first = base["state_points"][0]["label"].get<std::string>().substr(8);
  const auto r0 = csv.find("phi_c," + first + ",");
  REQUIRE(r0 != std::string::npos);
  const std::string first_line = csv.substr(r0, csv.find('\n', r0) - r0);
  CHECK(first_line.substr(first_line.rfind(',')) == ",—");
  // What each variant moves, in words: the dense variant shifts phi_c at its state point
  // (0.03 in combined errors of 0.0055: +5.4) and nothing else it measured.
  const std::string md = read_file((tmp / "reports" / "report.md").string());
  const auto said = md.find("- **dense**: moves phi_c at " + label + " by +5.4;");
  REQUIRE(said != std::string::npos);
  const std::string sentence = md.substr(said, md.find('\n', said) - said);
  CHECK(sentence.find("mu_c") == std::string::npos);
  CHECK(sentence.find("not measured in both") != std::string::npos);  // the other points
  // The tidy data: one row per variant x state point, the variant a column.
  const std::string points = read_file((tmp / "reports" / "data" / "state_points.csv").string());
  CHECK(std::count(points.begin(), points.end(), '\n') == 1 + 3 + 1);
  CHECK(points.find("\ndense,S,dense/") != std::string::npos);
  const std::string rows = read_file((tmp / "reports" / "data" / "series.csv").string());
  CHECK(rows.find("\ndense,S,dense/S/P_e=180,") != std::string::npos);
  CHECK(rows.find("\ndense,S,dense/S/P_e=20,") == std::string::npos);
  // /report/ladder [default, dense]: dense is the reference. With tau_1 at the shared state
  // point 0.20 +- 0.01 (default) against 0.21 +- 0.01 (dense), -0.7 combined errors, and the
  // steady laws equal, the default agrees on every reversal observable while its phi_c there
  // lies 5.4 below: converged from the default. With dense's tau_1 at 0.25 (-3.5) it is not.
  auto ladder_report = [&](double dense_tau1) {
    for (auto* f : {&base, &other}) {
      nlohmann::json& t1 = (*f)["state_points"].back()["tau1"];
      t1["quality"]["usable"] = true;
      t1["quality"]["status"] = "ok";
      t1["tau"] = {{"value", f == &base ? 0.2 : dense_tau1}, {"error", 0.01}};
    }
    write_file_atomic((tmp / "work" / "tasks" / "fit-default" / "fits.json").string(), base.dump());
    write_file_atomic((tmp / "work" / "tasks" / "fit-dense" / "fits.json").string(), other.dump());
    task["params"]["report"]["ladder"] = {"default", "dense"};
    run_in(task, tmp);
    return read_file((tmp / "reports" / "report.md").string());
  };
  const std::string converged = ladder_report(0.21);
  INFO(converged);
  CHECK(converged.find("### Convergence along default → dense, cell S") != std::string::npos);
  CHECK(converged.find("- **default**: reversal observables: all ") != std::string::npos);
  CHECK(converged.find("steady observables: 1 of ") != std::string::npos);
  CHECK(converged.find("(phi_c at " + label + " by -5.4)") != std::string::npos);
  CHECK(converged.find("Converged: from **default** up") != std::string::npos);
  const std::string table = read_file((tmp / "reports" / "tables" / "ladder_S.csv").string());
  CHECK(table.rfind("observable,state point,default,dense\n", 0) == 0);
  CHECK(table.find("tau1," + label + ",0.2 ± 0.01 (-0.7),0.21 ± 0.01 (ref)") != std::string::npos);
  const std::string apart = ladder_report(0.25);
  CHECK(apart.find("(tau1 at " + label + " by -3.5)") != std::string::npos);
  CHECK(apart.find("Not converged below **dense**, the stiffest rung that measures") !=
        std::string::npos);
  // /report/variant_figures: "default" draws the default model's cell figures alone and
  // says so; "all" (the default) every variant's.
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    for (const char* which : {"default", "all"}) {
      INFO(which);
      task["params"]["report"]["figures"] = true;
      task["params"]["report"]["variant_figures"] = which;
      fs::remove_all(tmp / "reports");
      run_in(task, tmp);
      const bool all = std::string(which) == "all";
      CHECK(fs::exists(tmp / "reports" / "figures" / "tau_default.S.svg"));
      CHECK(fs::exists(tmp / "reports" / "figures" / "tau_dense.S.svg") == all);
      CHECK(fs::exists(tmp / "reports" / "figures" / "cell_dense.S.png") == all);
      CHECK((read_file((tmp / "reports" / "report.md").string())
                 .find("The default model's figures only (`/report/variant_figures`)") ==
             std::string::npos) == all);
    }
  }
  fs::remove_all(tmp);
}

TEST_CASE("two cells: side by side, pooled, each against the paper's cell of its name",
          "[report]") {
  // The fixture's fits as cell H1, and as cell H2 with every phi_c 0.01 higher and the same
  // collapse points. Closed forms: H2's phi* is H1's + 0.01 and m the same; the pooled
  // phi(I) (a phi* per cell, one m) gives back both phi* and that m; the collapse fitted to the
  // same points twice has the same a and b, and its errors (scaled by chi^2 / dof) shrink by
  // sqrt((n - 2) / (2 n - 2)) for its n = 9 points and 2 parameters.
  const std::string data = GRANFLOW_SOURCE_DIR "/tests/data/report";
  const fs::path tmp =
      fs::temp_directory_path() / ("granflow-two-cells-test-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  const std::string fixture = data + "/study/tasks/fit-S-fixture";
  nlohmann::json h1 = nlohmann::json::parse(read_file(fixture + "/fits.json"));
  nlohmann::json h2 = h1;
  for (auto& sp : h2["state_points"])
    sp["phi_c"]["value"] = sp["phi_c"]["value"].get<double>() + 0.01;
  nlohmann::json& h2_phi = h2["steady"]["phi_of_I"]["phi_star"];  // its fit, as the fit task
  h2_phi["value"] = h2_phi["value"].get<double>() + 0.01;         // would have found it
  fs::create_directories(tmp / "work");
  fs::copy(data + "/study/tasks", tmp / "work" / "tasks", fs::copy_options::recursive);
  for (auto [name, doc] : {std::pair<std::string, nlohmann::json*>{"H1", &h1}, {"H2", &h2}}) {
    (*doc)["cell"] = name;
    (*doc)["cell_name"] = name;
    const fs::path fdir = tmp / "work" / "tasks" / ("fit-" + name);
    fs::create_directories(fdir);
    write_file_atomic((fdir / "fits.json").string(), doc->dump());
    for (const char* f : {"task.json", "series.csv", "collapse.csv"})
      fs::copy_file(fixture + "/" + f, fdir / f);
  }
  // Provenance: H1's fit resumed by build b from a checkpoint of build a (its record's
  // "builds"), H2's a record of before "builds" (only "build": a). The builds table counts
  // a task under every build it rests on: a under both fits, b under one.
  const nlohmann::json a = {{"version", "granflow 0.1.0"}, {"git_revision", "aaaa"}},
                       b = {{"version", "granflow 0.1.0"}, {"git_revision", "bbbb"}};
  write_file_atomic((tmp / "work" / "tasks" / "fit-H1" / "record.json").string(),
                    nlohmann::json({{"build", b}, {"builds", {a, b}}}).dump());
  write_file_atomic((tmp / "work" / "tasks" / "fit-H2" / "record.json").string(),
                    nlohmann::json({{"build", a}}).dump());
  const bool gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  nlohmann::json task = report_task(tmp, {"fit-H1", "fit-H2"}, "two",
                                    {{"figures", gnuplot}, {"paper_reference", "by_cell"}});
  run_in(task, tmp);
  RealFileSystem files;
  {
    const std::string md = read_file((tmp / "reports" / "report.md").string());
    INFO(md.substr(md.find("Builds that ran")));
    CHECK(md.find("| " + build_summary(a) + " | 2 fit |") != std::string::npos);
    CHECK(md.find("| " + build_summary(b) + " | 1 fit |") != std::string::npos);
  }
  const fs::path out = tmp / "reports";
  const std::string csv = read_file((out / "tables" / "joint_cells.csv").string());
  INFO(csv);
  CHECK(csv.rfind("quantity,H1,H2,all cells,cells apart (sigma)\n", 0) == 0);
  auto line = [&](const std::string& name) {
    const auto at = csv.find("\n" + name + ",");
    REQUIRE(at != std::string::npos);
    return csv.substr(at + 1, csv.find('\n', at + 1) - at - 1);
  };
  const double phi = h1["steady"]["phi_of_I"]["phi_star"]["value"].get<double>();
  const double phi_e = h1["steady"]["phi_of_I"]["phi_star"]["error"].get<double>();
  char apart[32];
  std::snprintf(apart, sizeof apart, ",%.1f", 0.01 / std::hypot(phi_e, phi_e));
  const std::string phi_row = line("phi*");
  CHECK(phi_row.substr(phi_row.rfind(',')) == apart);
  CHECK(phi_row.find(",per cell with the common m: ") != std::string::npos);
  // The pooled values, from the typed fits of the section (the table rounds them).
  std::vector<FitsDocument> docs{
      read_fits_document(files, (tmp / "work/tasks/fit-H1/fits.json").string()),
      read_fits_document(files, (tmp / "work/tasks/fit-H2/fits.json").string())};
  CHECK(docs[1].steady.phi_of_i.phi_max.value == Approx(phi + 0.01).epsilon(1e-12));
  const PooledSteadyLaws pooled = pooled_steady_laws({&docs[0], &docs[1]});
  REQUIRE(pooled.phi_of_i.phi_max.size() == 2);
  CHECK(pooled.phi_of_i.phi_max[0].value == Approx(phi).epsilon(1e-9));
  CHECK(pooled.phi_of_i.phi_max[1].value == Approx(phi + 0.01).epsilon(1e-9));
  CHECK(pooled.phi_of_i.slope_m.value ==
        Approx(h1["steady"]["phi_of_I"]["m"]["value"].get<double>()).epsilon(1e-9));
  const analysis::NonlocalCollapse c = pooled_collapse_fit(
      {(tmp / "work/tasks/fit-H1").string(), (tmp / "work/tasks/fit-H2").string()}, files);
  const nlohmann::json& one = h1["collapse"];
  CHECK(c.a.value == Approx(one["a"]["value"].get<double>()).epsilon(1e-6));
  CHECK(c.b.value == Approx(one["b"]["value"].get<double>()).epsilon(1e-6));
  CHECK(c.a.error == Approx(one["a"]["error"].get<double>() * std::sqrt(7.0 / 16.0)).epsilon(1e-4));
  // The paper's claims across heights: phi* rises by 0.005 from H1 to H2 (here by 0.01, in
  // sqrt(2) e); identical collapse points in both cells collapse.
  const std::string across = read_file((out / "tables" / "fidelity_cells.csv").string());
  INFO(across);
  char rise[96];
  std::snprintf(rise, sizeof rise, "phi*(H2) - phi*(H1),+0.005,0.01 ± %.2g,",
                std::hypot(phi_e, phi_e));
  CHECK(across.find(rise) != std::string::npos);
  CHECK(across.find("\nm; one slope for both heights (a phi* each),0.28,") != std::string::npos);
  CHECK(across.find("Delta mu collapses on one chi(kappa) across heights,yes,a; b of the heights "
                    "0.0 sigma apart at most") != std::string::npos);
  CHECK(across.find("one mu(I) for both heights,yes,—,not measured") != std::string::npos);
  // Each cell against the paper's cell of its name: phi*_G 0.805 (H1), 0.813 (H2).
  CHECK(
      read_file((out / "tables" / "fidelity_H1.csv").string()).find("phi*_G (phi_G(I_G)),0.805,") !=
      std::string::npos);
  CHECK(
      read_file((out / "tables" / "fidelity_H2.csv").string()).find("phi*_G (phi_G(I_G)),0.813,") !=
      std::string::npos);
  if (gnuplot) {
    for (const char* f : {"tau_cells", "collapse_cells", "steady_cells"}) {
      INFO(f);
      CHECK(read_file((out / "figures" / (std::string(f) + ".svg")).string()).find("<svg") !=
            std::string::npos);
      const std::string gp = read_file((out / "figures" / (std::string(f) + ".svg.gp")).string());
      CHECK(gp.find("_H1.csv'") != std::string::npos);
      CHECK(gp.find("_H2.csv'") != std::string::npos);
    }
    CHECK(read_file((out / "report.md").string()).find("gnuplot failed") == std::string::npos);
  }
  // With the covariances of a and b: the heights' a and b 1.5 apart each (1.1 of the
  // combined errors sqrt(2)), but in opposite directions, which their correlation (0.95)
  // forbids: chi^2 = d^T (C1 + C2)^-1 d = (2 2.25 + 2 2.25 1.9 + 2 2.25) / (4 - 1.9^2) = 45
  // for 2 dof, p = exp(-22.5).
  // The same for mu(I): mu1 = 0.28 +- 0.01 in both (uncorrelated), mu2 and I0 0.15 apart
  // each in opposite directions at errors 0.1 and correlation 0.95: chi^2 = 45 again
  // (the same matrix scaled by 0.01), now for 3 dof, p = 9.3e-10 (scipy.stats.chi2.sf),
  // while one by one they are 0.15 / (0.1 sqrt(2)) = 1.1 sigma apart at most.
  for (nlohmann::json* doc : {&h1, &h2}) {
    nlohmann::json& c = (*doc)["collapse"];
    c["a"]["error"] = 1.0;
    c["b"]["error"] = 1.0;
    c["a_b_covariance"] = 0.95;
    nlohmann::json& mu = (*doc)["steady"]["mu_of_I"];
    mu["quality"] = (*doc)["steady"]["phi_of_I"]["quality"];
    mu["mu1"] = {{"value", 0.28}, {"error", 0.01}};
    mu["mu2"] = {{"value", 0.85}, {"error", 0.1}};
    mu["I0"] = {{"value", 0.36}, {"error", 0.1}};
    mu["covariance"] = {1e-4, 0.0, 0.0, 0.0, 0.01, 0.0095, 0.0, 0.0095, 0.01};
  }
  h2["steady"]["mu_of_I"]["mu2"]["value"] = 1.0;
  h2["steady"]["mu_of_I"]["I0"]["value"] = 0.21;
  h2["collapse"]["a"]["value"] = h1["collapse"]["a"]["value"].get<double>() + 1.5;
  h2["collapse"]["b"]["value"] = h1["collapse"]["b"]["value"].get<double>() - 1.5;
  for (auto [name, doc] : {std::pair<std::string, nlohmann::json*>{"H1", &h1}, {"H2", &h2}})
    write_file_atomic((tmp / "work" / "tasks" / ("fit-" + name) / "fits.json").string(),
                      doc->dump());
  task["params"]["report"]["figures"] = false;
  run_in(task, tmp);
  const std::string joint = read_file((out / "tables" / "fidelity_cells.csv").string());
  INFO(joint);
  CHECK(joint.find("a; b of the heights together: chi^2 45 for 2 dof (p = 1.7e-10) with their "
                   "fits' covariances (apart: 1.1 sigma at most)") != std::string::npos);
  CHECK(joint.find(",differs (the heights' chi apart; p < 0.05)\n") != std::string::npos);
  CHECK(joint.find("one mu(I) for both heights,yes,mu1; mu2; I0 of the heights together: chi^2 "
                   "45 for 3 dof (p = 9.3e-10) with their covariances (apart: 1.1 sigma at "
                   "most),differs (the heights' mu(I) apart; p < 0.05)\n") != std::string::npos);
  // Without a cell's covariance (a fits.json from before it): one by one, 1.1 sigma.
  h2["steady"]["mu_of_I"].erase("covariance");
  write_file_atomic((tmp / "work" / "tasks" / "fit-H2" / "fits.json").string(), h2.dump());
  run_in(task, tmp);
  CHECK(read_file((out / "tables" / "fidelity_cells.csv").string())
            .find("one mu(I) for both heights,yes,largest difference of mu1; mu2; I0: 1.1 sigma "
                  "(their covariance not known),agrees (within 2 sigma)\n") != std::string::npos);
  // With both cells' bootstraps of a and b over half periods (twice the fits' errors, the
  // same correlation 0.95), the verdict takes theirs: C1 + C2 = [[8, 7.6], [7.6, 8]],
  // chi^2 = 11.25 for 2 dof, p = 0.0036 (numpy, scipy.stats.chi2.sf); one by one 1.5 / sqrt(8)
  // = 0.53 sigma. With one cell's only, the fits' again.
  for (nlohmann::json* doc : {&h1, &h2}) {
    nlohmann::json& c = (*doc)["collapse"];
    c["bootstrap"] = {{"a", c["a"]["value"]}, {"b", c["b"]["value"]},   {"a_error", 2.0},
                      {"b_error", 2.0},       {"a_b_covariance", 3.8},  {"resamples", 200},
                      {"failed", 0},          {"quality", c["quality"]}};
    write_file_atomic(
        (tmp / "work" / "tasks" / ("fit-" + (doc == &h1 ? std::string("H1") : "H2")) / "fits.json")
            .string(),
        doc->dump());
  }
  run_in(task, tmp);
  CHECK(read_file((out / "tables" / "fidelity_cells.csv").string())
            .find("a; b of the heights together: chi^2 11.2 for 2 dof (p = 0.0036) with their "
                  "bootstrap (half periods) covariances (apart: 0.5 sigma at most)") !=
        std::string::npos);
  h2["collapse"].erase("bootstrap");
  write_file_atomic((tmp / "work" / "tasks" / "fit-H2" / "fits.json").string(), h2.dump());
  run_in(task, tmp);
  CHECK(read_file((out / "tables" / "fidelity_cells.csv").string())
            .find("chi^2 45 for 2 dof (p = 1.7e-10) with their fits' covariances") !=
        std::string::npos);
  // paper_reference "none": no paper value in the joint section either.
  task["params"]["report"]["paper_reference"] = "none";
  run_in(task, tmp);
  CHECK_FALSE(fs::exists(out / "tables" / "fidelity_cells.csv"));
  CHECK(fs::exists(out / "tables" / "joint_cells.csv"));
  fs::remove_all(tmp);
}

namespace {

/// The report task on the report fixture (tests/data/report) with its fit document replaced
/// by \a fits, in a fresh copy under \a tmp, figures off; returns the tables directory.
fs::path report_of_fixture(const nlohmann::json& fits, const std::string& study,
                           const fs::path& tmp) {
  const std::string data = GRANFLOW_SOURCE_DIR "/tests/data/report";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "work");
  fs::copy(data + "/study/tasks", tmp / "work" / "tasks", fs::copy_options::recursive);
  write_file_atomic((tmp / "work" / "tasks" / "fit-S-fixture" / "fits.json").string(), fits.dump());
  run_in(
      report_task(tmp, {"fit-S-fixture"}, study, {{"figures", false}, {"paper_reference", "H1"}}),
      tmp);
  return tmp / "reports" / "tables";
}

/// A usable bootstrap estimate of fits.json (fits_document.hpp).
nlohmann::json boot(double value, double error) {
  return nlohmann::json{{"value", value},
                        {"standard_error", error},
                        {"lower", value - error},
                        {"upper", value + error},
                        {"resamples", 200},
                        {"failed", 0},
                        {"quality",
                         {{"status", "ok"},
                          {"usable", true},
                          {"reason", ""},
                          {"points", 200},
                          {"dof", 0},
                          {"r_squared", nullptr},
                          {"rms_residual", nullptr},
                          {"errors_scaled", false}}}};
}

/// The fixture's fits with every state point given a second phase whose departures from
/// the laws come from \a departure (state point index -> mu departure, mu's own change).
nlohmann::json with_second_phase(const std::function<std::pair<double, double>(std::size_t)>& mu) {
  nlohmann::json doc = nlohmann::json::parse(
      read_file(GRANFLOW_SOURCE_DIR "/tests/data/report/study/tasks/fit-S-fixture/fits.json"));
  for (std::size_t k = 0; k < doc["state_points"].size(); ++k) {
    nlohmann::json& sp = doc["state_points"][k];
    const auto [departure, change] = mu(k);
    sp["maximum"]["I_c"] = {{"value", 0.02 + 0.01 * static_cast<double>(k)}, {"error", 0.004}};
    sp["second_phase"] = {{"from", 0.5},
                          {"to", 1.5},
                          {"samples", 9},
                          {"mu_first", boot(-0.15, 0.01)},
                          {"mu", boot(departure, 0.004)},
                          {"phi", boot(0.004, 0.0005)},
                          {"phi_relaxation", boot(0.005, 0.0005)},
                          {"mu_relaxation", boot(change, 0.004)},
                          {"mu_ratio", boot(-0.03, 0.03)},
                          {"phi_share", boot(0.8, 0.1)}};
  }
  return doc;
}

}  // namespace

TEST_CASE("the fidelity table tests the tau laws' linearity by their chi^2 probability",
          "[report]") {
  // The fixture's fits with both tau laws made usable lines: tau_1's with chi^2 probability
  // 0.01 (not linear at the 5 % level), tau_2's with 0.5 and an intercept 1.5 of its errors
  // from 0 (linear, finiteness not shown); and again with tau_1's at 0.3 and 4 sigma (both).
  const std::string data = GRANFLOW_SOURCE_DIR "/tests/data/report";
  const fs::path tmp =
      fs::temp_directory_path() / ("granflow-linearity-test-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  const std::string fixture = data + "/study/tasks/fit-S-fixture";
  const nlohmann::json original = nlohmann::json::parse(read_file(fixture + "/fits.json"));
  auto law = [](double intercept, double error, double p) {
    return nlohmann::json{{"intercept", {{"value", intercept}, {"error", error}}},
                          {"slope", {{"value", 4.0}, {"error", 1.0}}},
                          {"quality",
                           {{"status", "ok"},
                            {"usable", true},
                            {"reason", ""},
                            {"points", 5},
                            {"dof", 3},
                            {"r_squared", 0.9},
                            {"chi_squared", 1.0},
                            {"p_value", p},
                            {"rms_residual", 0.01},
                            {"errors_scaled", false}}}};
  };
  auto verdicts = [&](const nlohmann::json& tau1_law, const nlohmann::json& tau2_law) {
    nlohmann::json doc = original;
    doc["laws"]["tau1_vs_distance"] = tau1_law;
    doc["laws"]["tau2_vs_distance_3_2"] = tau2_law;
    return read_file((report_of_fixture(doc, "linearity", tmp) / "fidelity_S.csv").string());
  };
  const std::string first = verdicts(law(0.05, 0.01, 0.01), law(0.3, 0.2, 0.5));
  INFO(first);
  CHECK(first.find(",differs: not linear (chi^2 p = 0.01); intercept 5.0 sigma above 0\n") !=
        std::string::npos);
  CHECK(first.find(",linear (chi^2 p = 0.5); intercept 1.5 sigma from 0: finiteness not "
                   "shown\n") != std::string::npos);
  const std::string second = verdicts(law(0.04, 0.01, 0.3), law(0.3, 0.2, 0.5));
  INFO(second);
  CHECK(second.find(",agrees: linear (chi^2 p = 0.3) and finite at phi*_G (intercept 4.0 sigma "
                    "above 0)\n") != std::string::npos);
  fs::remove_all(tmp);
}

TEST_CASE("the fidelity table judges the second phase and the maximum's I_c per state point",
          "[report]") {
  // The fixture's three state points given I_c at the maximum and the departures from the
  // laws (fits_document.hpp, "second_phase"): phi_c off phi(I) at all three; mu_c within its
  // errors of mu(I) at all three (moving enough to tell at two), then off it at one (a
  // departure of 5 of its errors). The fixture's own fits, from before either was recorded,
  // say "not measured" (the reference report).
  const fs::path tmp =
      fs::temp_directory_path() / ("granflow-second-phase-test-" + std::to_string(::getpid()));
  auto tables = [&](double off_mu) {
    const nlohmann::json doc = with_second_phase([&](std::size_t k) {
      return std::pair{k == 1 ? off_mu : 0.005, k == 2 ? 0.004 : 0.03};
    });
    const fs::path tables = report_of_fixture(doc, "second-phase", tmp);
    return std::pair{read_file((tables / "fidelity_S.csv").string()),
                     read_file((tables / "second_phase_S.csv").string())};
  };
  // Departures of 1.25 errors (chi^2 = 4.7 for 3 dof, p = 0.20); mu_c moves by 0.03 +- 0.004
  // over the window at two state points, by 0.004 at the third:
  // there mu_c's following of mu(I) is not resolved.
  const auto [resolved, per_point] = tables(0.005);
  INFO(resolved);
  CHECK(resolved.find("mu_c - mu(I_c) consistent with 0 over 3 state points (chi^2 p = 0.2); "
                      "below 9 % of the first phase's departure (2 sigma); following resolved "
                      "(mu_c moving) at 2 of 3; phi_c off phi(I) at 3 of 3 (80 % to 80 % of its "
                      "relaxation off phi(I)),agrees for phi_c; mu_c consistent with mu(I); its "
                      "following resolved at 2 of 3 (elsewhere mu_c moves within its errors)\n") !=
        std::string::npos);
  // The fixture's maxima lie below its phi*: the I_c are recorded, the claim fails.
  CHECK(resolved.find("0 of 3 state points above phi* by more than 2 of its errors; at I_c 0.02 "
                      "to 0.04 (3 of 3 more than 2 errors above 0),differs\n") !=
        std::string::npos);
  INFO(per_point);
  CHECK(per_point.find("S/P_e=60,") != std::string::npos);
  CHECK(per_point.find(",on mu(I); off phi(I)\n") != std::string::npos);  // CSV: ',' -> ';'
  CHECK(per_point.find(",near mu(I) (moving within its errors: following not resolved); off "
                       "phi(I)\n") != std::string::npos);
  // A departure of 5 errors at one state point: chi^2 = 27 for 3 dof, mu_c off mu(I).
  const auto [partly, off] = tables(0.02);
  INFO(partly);
  CHECK(partly.find(",partly (phi_c off phi(I) at 3 of 3; mu_c off mu(I); off at 1 of 3)\n") !=
        std::string::npos);
  CHECK(off.find(",off mu(I); off phi(I)\n") != std::string::npos);
  fs::remove_all(tmp);
}

TEST_CASE("the fidelity table judges the non-local law's first phase only per state point",
          "[report]") {
  // The fixture's three state points given a second phase against chi(kappa)
  // (fits_document.hpp, "second_phase"/"nonlocal"): kappa 0.02 +- 0.003 in the window, chi
  // predicting Delta mu to rise by 0.2 from its plateau value. A state point is local when
  // Delta mu stays (0.003 +- 0.01) and so departs from chi by -0.197 +- 0.03, non-local when
  // Delta mu rises by 0.2 (departure 0), not resolved when chi predicts 0.03 +- 0.03.
  const fs::path tmp =
      fs::temp_directory_path() / ("granflow-nonlocal-test-" + std::to_string(::getpid()));
  enum Kind { kLocal, kNonlocal, kUnresolved, kNeither };
  // The first phase's departures from chi: 0.01 +- 0.01 at each (on the curve), or 0.1 at
  // one (off it: chi^2 = 100 + 1 + 1 for 1 dof).
  auto tables = [&](const std::vector<Kind>& kinds, double off_curve = 0.01) {
    nlohmann::json doc = with_second_phase([](std::size_t) { return std::pair{0.005, 0.03}; });
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      // Neither: Delta mu falls by 0.05 while chi predicts a rise of 0.2.
      const double predicted = kinds[k] == kUnresolved ? 0.03 : 0.2;
      const double change = kinds[k] == kNonlocal ? 0.2 : kinds[k] == kNeither ? -0.05 : 0.003;
      doc["state_points"][k]["second_phase"]["nonlocal"] = {
          {"kappa_first", boot(0.1, 0.02)},
          {"kappa", boot(0.02, 0.003)},
          {"kappa_plateau", boot(0.001, 0.002)},
          {"kappa_change", boot(0.019, 0.003)},
          {"kappa_ratio", boot(0.2, 0.05)},
          {"delta_mu", boot(change, 0.01)},
          {"delta_mu_change", boot(change, 0.01)},
          {"chi_change", boot(predicted, 0.03)},
          {"chi_change_parameter_error", 0.01},
          {"departure", boot(change - predicted, 0.028)},
          {"departure_error", 0.03},
          {"first_departure", boot(k == 1 ? off_curve : 0.01, 0.01)},
          {"skipped_samples", 0}};
    }
    const fs::path t = report_of_fixture(doc, "nonlocal", tmp);
    return std::pair{read_file((t / "fidelity_S.csv").string()),
                     read_file((t / "nonlocal_S.csv").string())};
  };
  const auto [agrees, local] = tables({kLocal, kLocal, kLocal});
  INFO(agrees);
  CHECK(agrees.find("second-phase kappa 0.02 to 0.02 (nonzero by more than 2 errors at 3 of 3; "
                    "at most 20 % of the first phase's); Delta mu off chi(kappa) by more than 2 "
                    "errors at 3 of 3 (at its plateau value there at 3); on chi(kappa) at 0; "
                    "not resolved at 0,agrees\n") != std::string::npos);
  INFO(local);
  CHECK(local.find(",-0.197 ± 0.03,local: off chi(kappa); Delta mu at its plateau value\n") !=
        std::string::npos);
  const auto [differs, per_point] = tables({kLocal, kNonlocal, kUnresolved});
  INFO(differs);
  CHECK(differs.find(",differs (on chi(kappa) in the second phase at 1 of 3)\n") !=
        std::string::npos);
  INFO(per_point);
  CHECK(per_point.find(",non-local: on chi(kappa)\n") != std::string::npos);
  CHECK(per_point.find(",not resolved (chi's prediction within its errors; or Delta mu's change "
                       "and the departure both within theirs)\n") != std::string::npos);
  // Off chi while Delta mu moves the other way: counted off chi, not at its plateau value.
  const std::string neither = tables({kLocal, kNeither, kLocal}).first;
  INFO(neither);
  CHECK(neither.find("Delta mu off chi(kappa) by more than 2 errors at 3 of 3 (at its plateau "
                     "value there at 2); on chi(kappa) at 0; not resolved at 0,agrees\n") !=
        std::string::npos);
  CHECK(tables({kLocal, kNeither, kLocal})
            .second.find(",neither (off chi(kappa); but Delta mu off its plateau value too)\n") !=
        std::string::npos);
  // None resolved: chi predicts 0.03 +- 0.03 everywhere.
  CHECK(tables({kUnresolved, kUnresolved, kUnresolved})
            .first.find(",not resolved (chi's prediction within the errors)\n") !=
        std::string::npos);
  const std::string partly = tables({kLocal, kUnresolved, kLocal}).first;
  INFO(partly);
  CHECK(partly.find(",agrees where resolved (2 of 3; elsewhere chi's prediction lies within the "
                    "errors)\n") != std::string::npos);
  // The collapse in the first phase: chi^2 = 3 for 3 - 2 dof, p = 0.083; then one state point
  // off the curve by 10 errors.
  CHECK(agrees.find("each state point's first-phase departure from chi: chi^2 3 for 1 dof (p = "
                    "0.083),agrees for this height: one curve within the errors;") !=
        std::string::npos);
  const std::string off_curve = tables({kLocal, kLocal, kLocal}, 0.1).first;
  INFO(off_curve);
  CHECK(off_curve.find("chi^2 102 for 1 dof (p = 5.6e-24),differs for this height: the state "
                       "points lie off one curve beyond their errors;") != std::string::npos);
  fs::remove_all(tmp);
}

TEST_CASE("base64 is RFC 4648's", "[report]") {
  // The test vectors of RFC 4648, section 10.
  CHECK(base64("").empty());
  CHECK(base64("f") == "Zg==");
  CHECK(base64("fo") == "Zm8=");
  CHECK(base64("foo") == "Zm9v");
  CHECK(base64("foob") == "Zm9vYg==");
  CHECK(base64("fooba") == "Zm9vYmE=");
  CHECK(base64("foobar") == "Zm9vYmFy");
  CHECK(base64(std::string("\xff\x00\xfe", 3)) == "/wD+");
}
