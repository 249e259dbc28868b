// The conclusion of any set of part results.
#include <cmath>

#include "internal.hpp"

namespace granflow::crosscheck {

namespace {

nlohmann::json value_or_null(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

std::vector<ReadPart> read_parts(const nlohmann::json& parts) {
  const std::string source = "crosscheck parts";
  const JsonReader all(parts, source);
  std::vector<ReadPart> out;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const JsonReader p = all[k];
    ReadPart r;
    r.part = static_cast<int>(p["part"].integer());
    if (r.part == 1)
      r.gas = &p["gas"].value();
    else
      r.cell = cell_part_from_json(p);
    out.push_back(std::move(r));
  }
  return out;
}

nlohmann::json conclusion_of(const std::vector<ReadPart>& parts) {
  nlohmann::json out;
  out["tolerance"] = kTolerance;
  out["cases"] = nlohmann::json::array();
  out["part1"] = nlohmann::json::array();
  bool have2 = false;
  for (const ReadPart& p : parts) have2 |= p.part == 2;
  nlohmann::json overall = nullptr, overall2 = nullptr, overall_single = nullptr;
  bool none = false, none2 = false, none_single = false, any = false, per_rung = false;
  std::string detail;
  for (const ReadPart& p : parts) {
    const int n = p.part;
    if (n == 1) {
      for (const auto& g : (*p.gas)["parts"]) {
        nlohmann::json best = nullptr;
        const double zh = mean_of(g["Z_hard"]);
        const auto& ladder = g["ladder"];
        for (auto it = ladder.rbegin(); it != ladder.rend(); ++it) {
          if (std::abs(mean_of((*it)["Z"]) / zh - 1.0) > kTolerance) break;
          best = (*it)["S"];
        }
        out["part1"].push_back({{"phi", g["phi"]}, {"stiffness", best}});
      }
      continue;
    }
    for (const CrosscheckCase& c : p.cell->cases) {
      const nlohmann::json s = value_or_null(smallest_agreeing(c.ladder));
      const nlohmann::json s2 = value_or_null(smallest_agreeing(c.ladder, Agreement::kTwoSem));
      const nlohmann::json s1 = value_or_null(smallest_agreeing(c.ladder, Agreement::kSingle));
      const bool own = c.match_tc_per_rung;
      if (c.hard.collapsed()) {
        out["cases"].push_back({{"part", n},
                                {"phi_target", c.phi_target},
                                {"phi_G", c.start.phi_G},
                                {"friction", c.friction},
                                {"stiffness", nullptr},
                                {"stiffness_2sem", nullptr},
                                {"stiffness_single", nullptr},
                                {"reference", "collapsed"}});
        detail += format("; part %d, phi_G %.3f, mu_p %g: none (the hard reference collapses)", n,
                         c.start.phi_G, c.friction);
        if (have2 && n != 2) continue;
        any = true;
        per_rung |= own;
        none = none2 = none_single = true;
        continue;
      }
      const eddm::HardShearResult& hard = *c.hard.result;
      // How far the hard reference itself moves when its TC duration is divided by 10.
      const TcCheck& hc = c.hard_tc_check.value();
      const nlohmann::json shift =
          hc.collapsed ? nlohmann::json(nullptr)
                       : nlohmann::json(hc.walls.P.mean / hard.steady.walls.P.mean - 1.0);
      out["cases"].push_back({{"part", n},
                              {"phi_target", c.phi_target},
                              {"phi_G", hard.steady.global.phi_G.mean},
                              {"friction", c.friction},
                              {"stiffness", s},
                              {"stiffness_2sem", s2},
                              {"stiffness_single", s1},
                              {"reference", own ? "own_tc" : "single"},
                              {"tc_fraction", hard.tc_fraction.mean},
                              {"hard_P_shift_tc_over_10", shift}});
      auto at = [](const nlohmann::json& v) {
        return v.is_null() ? std::string("none") : format("S = %.0e", v.get<double>());
      };
      std::string why;
      if (s.is_null() && !c.ladder.empty()) {
        // What prevents agreement: the stiffest rung's errors against its reference.
        const Rung& r = c.ladder.back();
        why = format(" (at S = %.0e: P %s +- %.2f %%, mu %s +- %.2f %%", r.S,
                     percent(r.errors.P).c_str(), 100.0 * r.errors_sem.P,
                     percent(r.errors.mu).c_str(), 100.0 * r.errors_sem.mu);
        if (r.hard_rung && r.hard_rung->collapsed())
          why += ", its own reference tripped the guard (rate > 20x: heating or collapse)";
        why += ")";
      }
      detail += format(
          "; part %d, phi_G %.3f, mu_p %g: %s%s, within 2 sem %s, vs the single reference %s (TC "
          "fraction %.2f, single hard P %s with t_c/10)",
          n, hard.steady.global.phi_G.mean, c.friction, at(s).c_str(), why.c_str(), at(s2).c_str(),
          at(s1).c_str(), hard.tc_fraction.mean,
          shift.is_null() ? "collapses" : percent(shift.get<double>()).c_str());
      if (have2 && n != 2) continue;
      any = true;
      per_rung |= own;
      auto fold = [](const nlohmann::json& v, nlohmann::json& worst, bool& missing) {
        if (v.is_null())
          missing = true;
        else if (worst.is_null() || v.get<double>() > worst.get<double>())
          worst = v;
      };
      fold(s, overall, none);
      fold(s2, overall2, none2);
      fold(s1, overall_single, none_single);
    }
  }
  if (none) overall = nullptr;
  if (none2) overall2 = nullptr;
  if (none_single) overall_single = nullptr;
  out["stiffness"] = overall;
  out["stiffness_2sem"] = overall2;
  out["stiffness_single"] = overall_single;
  const std::string cases = have2 ? "part-2" : "part-3";
  // How errors are treated, said in the line itself.
  const std::string rule =
      std::string(per_rung ? " (each rung against eddm at its own t_c" : " (against one eddm run") +
      "; agreement: |err P| and |err mu| <= 1 % as point estimates; with the standard errors: "
      "<= 1 % + 2 sem, i.e. 1 % not excluded at two sem";
  const std::string with_sem =
      overall2.is_null()
          ? "; with the standard errors: none in every " + cases + " case"
          : format("; with the standard errors from S = %.0e on", overall2.get<double>());
  std::string text;
  if (!any)
    text =
        "Conclusion: no sheared-cell part was run, so no stiffness for the rheology is "
        "established.";
  else if (overall.is_null())
    text =
        "Conclusion: no stiffness number of the ladder gives wall P and mu within 1 % of the "
        "hard limit in every " +
        cases + " case" + with_sem + rule + ")" + detail + ".";
  else
    text = format(
               "Conclusion: the soft engine's rheology (wall P and mu) agrees with the hard "
               "limit within 1 %% from S = k_n / (P d) = %.0e on, in every %s case",
               overall.get<double>(), cases.c_str()) +
           with_sem + rule + ")" + detail + ".";
  out["text"] = text;
  return out;
}

nlohmann::json crosscheck_conclusion(const nlohmann::json& parts) {
  return conclusion_of(read_parts(parts));
}

}  // namespace granflow::crosscheck
