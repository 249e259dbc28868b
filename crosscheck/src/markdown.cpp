// The Markdown report of the cross-check: part 1's tables and fits, a table per case of
// parts 2 and 3, and any set of parts joined with the conclusion line.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "internal.hpp"

namespace granflow::crosscheck {
namespace {

std::string cell_markdown(const nlohmann::json& part) {
  const auto& sp = part["spec"];
  std::string md = format("## Part %d: %s\n\n", part["part"].get<int>(),
                          part["title"].get<std::string>().c_str());
  md += format(
      "Walled cell N = %zu, L = %g, W = %g, diameters %s, e_n = %g, k_t/k_n = %g, Walton "
      "beta_0 = %.4f (matched: docs/crosscheck.md), eddm's TC collisions %s; constant volume, "
      "|gamma_w| = 2 U_w / H = 1; "
      "eddm equilibrated %g strain from the grown cell, then both engines from that start, the "
      "soft one discarding %g strain, both measuring %g strain. S = k_n / (P d), P the hard wall "
      "pressure. Errors are (soft - hard) / hard with their standard errors; the profile columns "
      "are max |d phi|, max |d u| / U_w and the rms relative deviation of T over the bins.\n\n",
      sp["N"].get<std::size_t>(), sp["L"].get<double>(), sp["W"].get<double>(),
      sp["diameters"].get<std::string>().c_str(), sp["restitution"].get<double>(),
      sp["kt_ratio"].get<double>(), sp["tangential_restitution"].get<double>(),
      sp.value("tc_friction", false) ? "keep Walton's friction" : "smooth",
      sp["equilibrate"].get<double>(), sp["discard"].get<double>(), sp["strain"].get<double>());
  for (const auto& c : part["cases"]) {
    const auto& h = c["hard"];
    if (h.value("collapsed", false)) {
      md += format(
          "### phi_G = %.4f (target %g), mu_p = %g\n\nH = %.3f d. Hard disks (eddm, TC t_c = "
          "%.3g, TC collisions %s): the reference collapsed (%s); no hard limit, no ladder.\n\n",
          c["start"]["phi_G"].get<double>(), c["phi_target"].get<double>(),
          c["friction"].get<double>(), c["start"]["H"].get<double>(), c["tc"].get<double>(),
          sp.value("tc_friction", false) ? "with friction" : "smooth",
          h["message"].get<std::string>().c_str());
      continue;
    }
    md += format(
        "### phi_G = %.4f (target %g), mu_p = %g\n\nH = %.3f d. Hard disks (eddm, TC t_c = %.3g "
        "= soft t_c at S = %g): P = %.4g +- %.2g, mu = %.4f +- %.4f, T = %.4g +- %.2g, mu_c = "
        "%.4f +- %.4f, wall tau top/bottom %.4g / %.4g, bulk sigma_xy %.4g; collision rate %.4g "
        "per disk, mean free time t_f = %.3g, TC fraction %.2e, sliding fraction %.3f.\n\n",
        mean_of(h["global"]["phi_G"]), c["phi_target"].get<double>(), c["friction"].get<double>(),
        c["start"]["H"].get<double>(), c["tc"].get<double>(), c["tc_stiffness"].get<double>(),
        mean_of(h["walls"]["P"]), sem_of(h["walls"]["P"]), mean_of(h["walls"]["mu"]),
        sem_of(h["walls"]["mu"]), mean_of(h["global"]["T"]), sem_of(h["global"]["T"]),
        mean_of(h["central"]["mu"]), sem_of(h["central"]["mu"]), mean_of(h["walls"]["tau_top"]),
        mean_of(h["walls"]["tau_bottom"]), mean_of(h["global"]["sigma_xy_bulk"]),
        mean_of(h["collision_rate"]), mean_of(h["mean_free_time"]), mean_of(h["tc_fraction"]),
        mean_of(h["sliding_fraction"]));
    const auto& hc = c["hard_tc_check"];
    if (hc["collapsed"].get<bool>())
      md += format(
          "With t_c / 10 (%.3g): collapse, the collision rate exceeded 20 times the "
          "one above (%s).\n\n",
          hc["tc"].get<double>(), hc["message"].get<std::string>().c_str());
    else
      md += format(
          "With t_c / 10 (%.3g, %g strain): P = %.4g +- %.2g, mu = %.4f +- %.4f, collision rate "
          "%.4g, TC fraction %.2e.\n\n",
          hc["tc"].get<double>(), hc["strain"].get<double>(), mean_of(hc["walls"]["P"]),
          sem_of(hc["walls"]["P"]), mean_of(hc["walls"]["mu"]), sem_of(hc["walls"]["mu"]),
          mean_of(hc["collision_rate"]), mean_of(hc["tc_fraction"]));
    const bool per_rung = c.value("match_tc_per_rung", false);
    if (per_rung)
      md +=
          "Each row is compared with its own reference (column `reference`): eddm from the "
          "same start with t_c = that rung's soft collision time (k_n = S P, P the hard P "
          "above), run " +
          format("%g strain before measuring %g strain; its P, mu and TC fraction are shown. ",
                 sp["discard"].get<double>(), sp["strain"].get<double>()) +
          "`vs single` gives the errors against the single reference above. `within 1 %`: "
          "|err P| and |err mu| <= 1 % (point estimates) / <= 1 % + 2 sem.\n\n";
    md += per_rung
              ? "| S | k_n | reference: t_c, P, mu, TC frac. | P | err P | mu | err mu | T err "
                "| mu_c err | phi / u / T profiles | Z | t_contact / t_f | vs single: err P "
                "/ err mu | within 1 % |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
                "---|---|\n"
              : "| S | k_n | reference | P | err P | mu | err mu | T err | mu_c err | phi / "
                "u / T profiles | Z | t_contact / t_f | within 1 % |\n|---|---|---|---|---|"
                "---|---|---|---|---|---|---|---|\n";
    for (const auto& r : c["ladder"]) {
      const auto& e = r["errors"];
      const auto& es = r["errors_sem"];
      const auto& pd = r["profile_deviation"];
      std::string ref = "single";
      if (r.contains("hard_rung")) {
        const auto& o = r["hard_rung"];
        ref = o["collapsed"].get<bool>()
                  ? format("own t_c = %.3g: guard (rate > 20x), vs single", o["tc"].get<double>())
                  : format("own t_c = %.3g: %.4g, %.4f, %.2f", o["tc"].get<double>(),
                           mean_of(o["walls"]["P"]), mean_of(o["walls"]["mu"]),
                           mean_of(o["tc_fraction"]));
      }
      const std::string agree =
          std::string(r["agrees"].get<bool>() ? "yes" : "no") + " / " +
          (r.contains("agrees_2sem") ? (r["agrees_2sem"].get<bool>() ? "yes" : "no") : "-");
      std::string vs_single;
      if (per_rung)
        vs_single = " " + percent(r["errors_single"]["P"].get<double>()) + " / " +
                    percent(r["errors_single"]["mu"].get<double>()) + " |";
      md += format(
          "| %.0e | %.3g | %s | %.4g | %s +- %.2f | %.4f | %s +- %.2f | %s | %s | %.3f / %.3f / "
          "%.3f | %.3f | %.3g |%s %s |\n",
          r["S"].get<double>(), r["kn"].get<double>(), ref.c_str(), mean_of(r["walls"]["P"]),
          percent(e["P"].get<double>()).c_str(), 100.0 * es["P"].get<double>(),
          mean_of(r["walls"]["mu"]), percent(e["mu"].get<double>()).c_str(),
          100.0 * es["mu"].get<double>(), percent(e["T"].get<double>()).c_str(),
          percent(e["mu_c"].get<double>()).c_str(), pd["phi"].get<double>(), pd["u"].get<double>(),
          pd["T"].get<double>(), r["indicators"]["Z"].get<double>(),
          r["indicators"]["contact_over_free_time"].get<double>(), vs_single.c_str(),
          agree.c_str());
    }
    const nlohmann::json s = smallest_agreeing(c["ladder"]);
    const nlohmann::json s2 = smallest_agreeing(c["ladder"], "agrees_2sem");
    md += s.is_null()
              ? "\nNo stiffness of the ladder agrees within 1 % (wall P and mu, point estimates)"
              : format("\nWall P and mu agree within 1 %% from S = %.0e on (point estimates)",
                       s.get<double>());
    md += s2.is_null() ? "; none within 1 % + 2 sem.\n\n"
                       : format("; within 1 %% + 2 sem from S = %.0e on.\n\n", s2.get<double>());
  }
  return md;
}

}  // namespace

std::string crosscheck_markdown(const nlohmann::json& r) {
  std::string md = "# Stiff-limit crosscheck: soft engine vs event-driven hard disks\n\n";
  md += format(
      "Elastic frictionless disks (e_n = 1, mu_p = 0), N = %zu, diameters %s, T = 1; "
      "S = k_n d^2 / (k T). Z = P A / (N k T).\n\n",
      r["N"].get<std::size_t>(), r["diameters"].get<std::string>().c_str());
  for (const auto& p : r["parts"]) {
    md += format(
        "## phi = %.3g\n\nHard disks (eddm): Z = %.4f +- %.4f (equation of state: "
        "%.4f)\n\n| S | dt | steps | Z | Z - Z_hard | <overlap>/d | max overlap/d |\n"
        "|---|---|---|---|---|---|---|\n",
        p["phi"].get<double>(), p["Z_hard"]["mean"].get<double>(), p["Z_hard"]["sem"].get<double>(),
        p["Z_eos"].get<double>());
    for (const auto& q : p["ladder"]) {
      md += format("| %.3g | %.3g | %llu | %.4f +- %.4f | %+.4f | %.2e | %.2e |\n",
                   q["S"].get<double>(), q["dt"].get<double>(),
                   static_cast<unsigned long long>(q["steps"].get<std::uint64_t>()),
                   q["Z"]["mean"].get<double>(), q["Z"]["sem"].get<double>(),
                   q["Z"]["mean"].get<double>() - p["Z_hard"]["mean"].get<double>(),
                   q["mean_overlap"].get<double>(), q["max_overlap"].get<double>());
    }
    if (p.contains("fit")) {
      const auto& f = p["fit"];
      md += format(
          "\nFit %s: Z_inf = %.4f +- %.4f (%+.1f sigma from Z_hard), leading "
          "correction a = %.2f +- %.2f, b = %.1f +- %.1f, chi2/dof = %.2f.\n",
          f["model"].get<std::string>().c_str(), f["Z_inf"].get<double>(),
          f["Z_inf_sem"].get<double>(), f["deviation_sigma"].get<double>(), f["a"].get<double>(),
          f["a_sem"].get<double>(), f["b"].get<double>(), f["b_sem"].get<double>(),
          f["chi2_per_dof"].get<double>());
    }
    if (p.contains("exponent")) {
      md += format(
          "Leading correction: |Z - Z_hard| ~ S^a with a = %.3f +- %.3f over %zu "
          "resolved rungs (-1/2 expected).\n",
          p["exponent"]["value"].get<double>(), p["exponent"]["sem"].get<double>(),
          p["exponent"]["points"].get<std::size_t>());
    }
    md += "\n";
  }
  return md;
}

std::string crosscheck_markdown_parts(const nlohmann::json& parts) {
  std::vector<nlohmann::json> sorted(parts.begin(), parts.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return a["part"].template get<int>() < b["part"].template get<int>();
  });
  std::string md = "# Stiff-limit crosscheck: soft engine vs event-driven hard disks\n\n";
  for (const auto& p : sorted) {
    if (p["part"].get<int>() == 1) {
      std::string gas = crosscheck_markdown(p["gas"]);
      gas = gas.substr(gas.find('\n') + 1);  // the document title once
      std::string shifted;
      for (std::size_t at = 0; at < gas.size();) {
        const std::size_t end = std::min(gas.find('\n', at), gas.size());
        std::string line = gas.substr(at, end - at);
        if (line.rfind("## ", 0) == 0) line = "#" + line;
        shifted += line + "\n";
        at = end + 1;
      }
      md += "## Part 1: Elastic frictionless gas\n" + shifted;
    } else {
      md += cell_markdown(p);
    }
  }
  md += crosscheck_conclusion(nlohmann::json(sorted))["text"].get<std::string>() + "\n";
  return md;
}

}  // namespace granflow::crosscheck
