// The Markdown report of the cross-check: part 1's tables and fits, a table per case of
// parts 2 and 3, and any set of parts joined with the conclusion line.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "internal.hpp"

namespace granflow::crosscheck {
namespace {

std::string cell_markdown(const CellPart& part) {
  const CellPartSpec& sp = part.spec;
  std::string md = format("## Part %d: %s\n\n", part.part, part.title.c_str());
  md += format(
      "Walled cell N = %zu, L = %g, W = %g, diameters %s, e_n = %g, k_t/k_n = %g, Walton "
      "beta_0 = %.4f (matched: docs/crosscheck.md), eddm's TC collisions %s; constant volume, "
      "|gamma_w| = 2 U_w / H = 1; "
      "eddm equilibrated %g strain from the grown cell, then both engines from that start, the "
      "soft one discarding %g strain, both measuring %g strain. S = k_n / (P d), P the hard wall "
      "pressure. Errors are (soft - hard) / hard with their standard errors; the profile columns "
      "are max |d phi|, max |d u| / U_w and the rms relative deviation of T over the bins.\n\n",
      sp.N, sp.L, sp.W, sp.diameters.c_str(), sp.restitution, sp.kt_ratio,
      sp.tangential_restitution, sp.tc_friction ? "keep Walton's friction" : "smooth",
      sp.equilibrate, sp.discard, sp.strain);
  for (const CrosscheckCase& c : part.cases) {
    if (c.hard.collapsed()) {
      md += format(
          "### phi_G = %.4f (target %g), mu_p = %g\n\nH = %.3f d. Hard disks (eddm, TC t_c = "
          "%.3g, TC collisions %s): the reference collapsed (%s); no hard limit, no ladder.\n\n",
          c.start.phi_G, c.phi_target, c.friction, c.start.H, c.tc,
          sp.tc_friction ? "with friction" : "smooth", c.hard.message.c_str());
      continue;
    }
    const eddm::HardShearResult& h = *c.hard.result;
    const SteadyShearResult& hs = h.steady;
    md += format(
        "### phi_G = %.4f (target %g), mu_p = %g\n\nH = %.3f d. Hard disks (eddm, TC t_c = %.3g "
        "= soft t_c at S = %g): P = %.4g +- %.2g, mu = %.4f +- %.4f, T = %.4g +- %.2g, mu_c = "
        "%.4f +- %.4f, wall tau top/bottom %.4g / %.4g, bulk sigma_xy %.4g; collision rate %.4g "
        "per disk, mean free time t_f = %.3g, TC fraction %.2e, sliding fraction %.3f.\n\n",
        hs.global.phi_G.mean, c.phi_target, c.friction, c.start.H, c.tc, c.tc_stiffness,
        hs.walls.P.mean, hs.walls.P.sem, hs.walls.mu.mean, hs.walls.mu.sem, hs.global.T.mean,
        hs.global.T.sem, hs.central.mu.mean, hs.central.mu.sem, hs.walls.tau_top.value().mean,
        hs.walls.tau_bottom.value().mean, hs.global.sigma_xy_bulk.value().mean,
        h.collision_rate.mean, h.mean_free_time.mean, h.tc_fraction.mean, h.sliding_fraction.mean);
    const TcCheck& hc = c.hard_tc_check.value();
    if (hc.collapsed)
      md += format(
          "With t_c / 10 (%.3g): collapse, the collision rate exceeded 20 times the "
          "one above (%s).\n\n",
          hc.tc, hc.message.c_str());
    else
      md += format(
          "With t_c / 10 (%.3g, %g strain): P = %.4g +- %.2g, mu = %.4f +- %.4f, collision rate "
          "%.4g, TC fraction %.2e.\n\n",
          hc.tc, hc.strain, hc.walls.P.mean, hc.walls.P.sem, hc.walls.mu.mean, hc.walls.mu.sem,
          hc.collision_rate.mean, hc.tc_fraction.mean);
    const bool per_rung = c.match_tc_per_rung;
    if (per_rung)
      md +=
          "Each row is compared with its own reference (column `reference`): eddm from the "
          "same start with t_c = that rung's soft collision time (k_n = S P, P the hard P "
          "above), run " +
          format("%g strain before measuring %g strain; its P, mu and TC fraction are shown. ",
                 sp.discard, sp.strain) +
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
    for (const Rung& r : c.ladder) {
      const RelativeErrors& e = r.errors;
      const RelativeErrors& es = r.errors_sem;
      const ProfileDeviation& pd = r.profile_deviation;
      std::string ref = "single";
      if (r.hard_rung) {
        const HardRung& o = *r.hard_rung;
        ref = o.collapsed()
                  ? format("own t_c = %.3g: guard (rate > 20x), vs single", o.tc)
                  : format("own t_c = %.3g: %.4g, %.4f, %.2f", o.tc, o.result->steady.walls.P.mean,
                           o.result->steady.walls.mu.mean, o.result->tc_fraction.mean);
      }
      const std::string agree = std::string(r.agrees ? "yes" : "no") + " / " +
                                (r.agrees_2sem ? (*r.agrees_2sem ? "yes" : "no") : "-");
      std::string vs_single;
      if (per_rung)
        vs_single = " " + percent(r.single.value().errors.P) + " / " +
                    percent(r.single.value().errors.mu) + " |";
      md += format(
          "| %.0e | %.3g | %s | %.4g | %s +- %.2f | %.4f | %s +- %.2f | %s | %s | %.3f / %.3f / "
          "%.3f | %.3f | %.3g |%s %s |\n",
          r.S, r.kn, ref.c_str(), r.steady.walls.P.mean, percent(e.P).c_str(), 100.0 * es.P,
          r.steady.walls.mu.mean, percent(e.mu).c_str(), 100.0 * es.mu, percent(e.T).c_str(),
          percent(e.mu_c).c_str(), pd.phi, pd.u, pd.T, r.indicators.Z,
          r.indicators.contact_over_free_time, vs_single.c_str(), agree.c_str());
    }
    const std::optional<double> s = smallest_agreeing(c.ladder);
    const std::optional<double> s2 = smallest_agreeing(c.ladder, Agreement::kTwoSem);
    md += !s ? "\nNo stiffness of the ladder agrees within 1 % (wall P and mu, point estimates)"
             : format("\nWall P and mu agree within 1 %% from S = %.0e on (point estimates)", *s);
    md += !s2 ? "; none within 1 % + 2 sem.\n\n"
              : format("; within 1 %% + 2 sem from S = %.0e on.\n\n", *s2);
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
  std::vector<ReadPart> sorted = read_parts(parts);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const ReadPart& a, const ReadPart& b) { return a.part < b.part; });
  std::string md = "# Stiff-limit crosscheck: soft engine vs event-driven hard disks\n\n";
  for (const ReadPart& p : sorted) {
    if (p.part == 1) {
      std::string gas = crosscheck_markdown(*p.gas);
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
      md += cell_markdown(*p.cell);
    }
  }
  md += conclusion_of(sorted)["text"].get<std::string>() + "\n";
  return md;
}

}  // namespace granflow::crosscheck
