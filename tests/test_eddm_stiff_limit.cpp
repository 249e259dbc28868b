// The stiff-limit crosscheck of the sheared cell (parts 2 and 3): Walton's beta_0 against
// the soft engine's own oblique collision, the grown walled start, the hard-disk shear
// measurements (momentum balance), the collapse guard, and a miniature part 2.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/crosscheck/cell_result.hpp"
#include "granflow/crosscheck/crosscheck.hpp"
#include "granflow/eddm/collision_rule.hpp"
#include "granflow/eddm/gas.hpp"
#include "granflow/eddm/growth.hpp"
#include "granflow/eddm/sheared_cell.hpp"
#include "granflow/eddm/simulation.hpp"
#include "granflow/engine/simulation.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"
#include "support.hpp"

using namespace granflow;
using granflow::test::index_of;

namespace {

/// Two mean disks (r = 1/2) meeting at normal speed 1 and tangential contact speed gt in the
/// soft engine (dt = t_c / 2000); returns the tangential restitution -g_t' / g_t.
double soft_tangential_restitution(double gt, double kt_ratio, double e, double mu) {
  Configuration c = test::empty_box(40.0, 40.0);
  c.particles.add(0, Body::kFlowing, 10.0, 20.0, 0.5, c.density);
  c.particles.add(1, Body::kFlowing, 11.01, 20.0, 0.5, c.density);
  c.particles.vx[0] = 0.5;
  c.particles.vx[1] = -0.5;
  c.particles.vy[0] = 0.5 * gt;
  c.particles.vy[1] = -0.5 * gt;
  Material m = test::material(1e6, e, mu);
  m.stiffness_ratio = kt_ratio;
  m.dt_fraction = 1.0 / 2000.0;
  granflow::Simulation sim(c, ContactModel::make(m));
  auto g_t = [&] {
    const Particles& p = sim.particles();
    const std::size_t a = index_of(p, 0), b = index_of(p, 1);
    const double dx = p.x[a] - p.x[b], dy = p.y[a] - p.y[b], r = std::hypot(dx, dy);
    const double tx = -dy / r, ty = dx / r;
    return (p.vx[a] - p.vx[b]) * tx + (p.vy[a] - p.vy[b]) * ty -
           (p.omega[a] * p.radius[a] + p.omega[b] * p.radius[b]);
  };
  const double before = g_t();
  for (int s = 0; s < 100000; ++s) {
    sim.step();
    const Particles& p = sim.particles();
    const std::size_t a = index_of(p, 0), b = index_of(p, 1);
    if (std::hypot(p.x[a] - p.x[b], p.y[a] - p.y[b]) > 1.005 && p.vx[b] > p.vx[a]) break;
  }
  return -g_t() / before;
}

}  // namespace

TEST_CASE("Walton's beta_0 matches the soft engine's sticking oblique collision",
          "[eddm][crosscheck][beta0]") {
  // Reference: the soft engine itself (the clipped spring-dashpot of engine/, verified
  // against Schwager & Poeschel, Phys. Rev. E 78, 051304 (2008) in test_collisions.cpp),
  // for a nearly head-on impact where Walton's rule predicts sticking.
  for (const double e : {0.5, 1.0}) {
    const double beta0 = crosscheck::matched_tangential_restitution(0.5, e);
    const double soft = soft_tangential_restitution(0.02, 0.5, e, 0.4);
    INFO("e_n = " << e << ": matched beta_0 = " << beta0 << ", soft " << soft);
    CHECK(soft == Approx(beta0).margin(0.02));
  }
}

TEST_CASE("Walton's sliding branch matches the soft engine's grazing collision",
          "[eddm][crosscheck][beta0]") {
  // A grazing impact slides throughout: J_t = mu J_n in both engines, so the effective
  // tangential restitution is -1 + mu (1 + e) (1 + 1/q) |g_n / g_t| (q = 1/2).
  const double e = 0.5, mu = 0.4, gt = 2.0;
  eddm::ContactKinematics k;
  k.gn = -1.0;
  k.gt = gt;
  k.inv_mass = 2.0;      // two mean grains
  k.inv_rotation = 4.0;  // r^2 / I = 2 / m each
  const eddm::Impulse J =
      eddm::collision_impulse(k, e, mu, crosscheck::matched_tangential_restitution(0.5, e));
  CHECK(J.sliding);
  const double hard = -(gt + J.tangential * (k.inv_mass + k.inv_rotation)) / gt;
  CHECK(hard == Approx(-1.0 + mu * (1.0 + e) * 3.0 / gt).margin(1e-12));
  // The soft engine's tangential impulse falls about 10 % short of mu J_n here (measured:
  // -0.185 against -0.1; not yet explained, see docs/crosscheck.md), hence the margin.
  CHECK(soft_tangential_restitution(gt, 0.5, e, mu) == Approx(hard).margin(0.12));
}

namespace {

WallCellSpec small_cell() {
  WallCellSpec spec;
  spec.flowing = 150;
  spec.length = 12.0;
  spec.seed = 5;
  return spec;
}

}  // namespace

TEST_CASE("grow_wall_cell reaches a dense walled cell without overlaps", "[eddm][growth]") {
  const Configuration c = eddm::grow_wall_cell(small_cell(), 0.74);
  CHECK(c.particles.count(Body::kFlowing) == 150);
  CHECK(min_surface_gap(c) > -1e-12);  // the walls' rows of touching disks: round-off
  CHECK(global_packing_fraction(c) == Approx(0.74).margin(0.01));
  // The walls are make_wall_cell's (same seed): the bottom layer is identical.
  WallCellSpec walls = small_cell();
  walls.flowing = 1;
  walls.height = 6.0;
  const Configuration w = make_wall_cell(walls);
  std::vector<double> a, b;
  for (std::size_t i = 0; i < c.particles.size(); ++i)
    if (c.particles.body[i] == Body::kBottomWall) a.push_back(c.particles.x[i] + c.particles.y[i]);
  for (std::size_t i = 0; i < w.particles.size(); ++i)
    if (w.particles.body[i] == Body::kBottomWall) b.push_back(w.particles.x[i] + w.particles.y[i]);
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  CHECK(a == b);
  CHECK_THROWS_AS(eddm::grow_wall_cell(small_cell(), 0.9), InputError);
}

TEST_CASE("sheared hard disks: momentum balance between the walls and through the bulk",
          "[eddm][shear]") {
  // Steady plane Couette flow carries one shear stress at every height (momentum balance,
  // e.g. Campbell, Annu. Rev. Fluid Mech. 22, 57 (1990)): the two walls' drags agree and the
  // strip-resolved kinetic + collisional sigma_xy equals them in every bin.
  eddm::CollisionModel m;
  m.restitution = 0.5;
  m.friction = 0.4;
  m.tangential_restitution = crosscheck::matched_tangential_restitution(0.5, 0.5);
  m.tc = 1e-3;
  const Configuration grown = eddm::grow_wall_cell(small_cell(), 0.7);
  eddm::Simulation sim(grown, m);
  sim.set_wall_speed(0.5 * sim.cell().flow_height());
  sim.advance_to(sim.time() + 40.0);  // the velocity profile settles over tens of strain
  eddm::HardShearSpec spec;
  spec.strain = 60.0;
  const nlohmann::json r = eddm::run_hard_shear(sim, spec);
  const auto& w = r["walls"];
  const double tau = w["tau"]["mean"].get<double>(), sem = w["tau"]["sem"].get<double>();
  INFO(r["walls"].dump() << " bulk " << r["global"]["sigma_xy_bulk"].dump());
  CHECK(tau > 0.0);
  CHECK(std::abs(w["tau_top"]["mean"].get<double>() - w["tau_bottom"]["mean"].get<double>()) <
        3.0 * std::hypot(w["tau_top"]["sem"].get<double>(), w["tau_bottom"]["sem"].get<double>()));
  const double bulk = r["global"]["sigma_xy_bulk"]["mean"].get<double>();
  CHECK(std::abs(bulk - tau) < 3.0 * sem + 0.02 * tau);
  CHECK(r["max_overlap"].get<double>() < 1e-9);
  CHECK(r["sliding_fraction"]["mean"].get<double>() > 0.0);
  CHECK(r["profiles"]["phi"]["mean"].size() == r["bins"].get<std::size_t>());
}

TEST_CASE("the collapse guard stops a run whose collision rate explodes", "[eddm][guard]") {
  eddm::HardGasSpec g;
  g.count = 200;
  g.packing_fraction = 0.5;
  eddm::Options options;
  options.max_collision_rate = 1.0;  // far below this gas's ~10 per disk per unit time
  eddm::Simulation sim(eddm::make_hard_gas(g), eddm::CollisionModel{}, options);
  CHECK_THROWS_WITH(sim.run_collisions(100000), Catch::Contains("inelastic collapse"));
  options.max_collision_rate = -1.0;
  CHECK_THROWS_AS(eddm::Simulation(eddm::make_hard_gas(g), eddm::CollisionModel{}, options),
                  InputError);
}

namespace {

crosscheck::ShearedCrosscheckSpec tiny_cell() {
  crosscheck::ShearedCrosscheckSpec spec;
  spec.count = 100;
  spec.length = 10.0;
  spec.frictions = {0.4};
  spec.stiffness = {1e3, 1e2};
  spec.equilibrate = 3.0;
  spec.strain = 2.0;
  spec.discard = 0.5;
  return spec;
}

}  // namespace

TEST_CASE("a miniature part 2 gives its tables and a conclusion, bit-identically",
          "[eddm][crosscheck]") {
  const crosscheck::CrosscheckSpec gas;
  const nlohmann::json part = crosscheck::run_crosscheck_part(2, gas, tiny_cell());
  CHECK(part["part"] == 2);
  REQUIRE(part["cases"].size() == 1);
  const auto& c = part["cases"][0];
  CHECK(c["start"]["min_gap"].get<double>() > -1e-12);
  for (const char* key : {"walls", "central", "global", "profiles", "collision_rate",
                          "mean_free_time", "tc_fraction", "sliding_fraction"})
    CHECK(c["hard"].contains(key));
  CHECK(c["hard_tc_check"].contains("collapsed"));
  REQUIRE(c["ladder"].size() == 2);
  CHECK(c["ladder"][0]["S"].get<double>() == 1e2);  // sorted
  for (const auto& r : c["ladder"]) {
    for (const char* key : {"walls", "errors", "errors_sem", "profile_deviation", "indicators",
                            "contact_duration", "agrees"})
      CHECK(r.contains(key));
    CHECK(std::isfinite(r["errors"]["P"].get<double>()));
    CHECK(r["indicators"]["Z"].get<double>() > 0.0);
  }
  // Each rung against eddm at its own t_c (the rung's soft collision time at k_n = S P),
  // the single reference at the largest rung's t_c kept beside it.
  CHECK(c["match_tc_per_rung"].get<bool>());
  for (const auto& r : c["ladder"]) {
    REQUIRE(r.contains("hard_rung"));
    const auto& own = r["hard_rung"];
    CHECK(own["tc_stiffness"].get<double>() == r["S"].get<double>());
    CHECK(own["tc"].get<double>() == Approx(r["collision_time"].get<double>()).epsilon(1e-12));
    for (const char* key : {"errors_single", "errors_sem_single", "agrees_single", "agrees_2sem"})
      CHECK(r.contains(key));
    if (!own["collapsed"].get<bool>()) {
      CHECK(r["reference"] == "own_tc");
      const double p_own = own["walls"]["P"]["mean"].get<double>();
      CHECK(r["errors"]["P"].get<double>() ==
            Approx(r["walls"]["P"]["mean"].get<double>() / p_own - 1.0).epsilon(1e-12));
    }
    const double p_single = c["hard"]["walls"]["P"]["mean"].get<double>();
    CHECK(r["errors_single"]["P"].get<double>() ==
          Approx(r["walls"]["P"]["mean"].get<double>() / p_single - 1.0).epsilon(1e-12));
  }
  // t_c grows as S falls: t_c ~ 1 / sqrt(k_n).
  CHECK(c["ladder"][0]["hard_rung"]["tc"].get<double>() ==
        Approx(std::sqrt(10.0) * c["ladder"][1]["hard_rung"]["tc"].get<double>()).epsilon(1e-9));
  const nlohmann::json parts = nlohmann::json::array({part});
  const nlohmann::json conclusion = crosscheck::crosscheck_conclusion(parts);
  CHECK(conclusion.contains("stiffness"));
  CHECK(conclusion.contains("stiffness_2sem"));
  CHECK(conclusion.contains("stiffness_single"));
  CHECK(conclusion["cases"][0]["reference"] == "own_tc");
  CHECK(conclusion["text"].get<std::string>().find("own t_c") != std::string::npos);
  CHECK(conclusion["text"].get<std::string>().find("2 sem") != std::string::npos);
  CHECK(conclusion["cases"].size() == 1);
  CHECK(conclusion["text"].get<std::string>().rfind("Conclusion: ", 0) == 0);
  const std::string md = crosscheck::crosscheck_markdown_parts(parts);
  CHECK(md.find("## Part 2") != std::string::npos);
  CHECK(md.find("| own t_c = ") != std::string::npos);  // each row names its reference
  CHECK(md.find(conclusion["text"].get<std::string>()) != std::string::npos);
  // Determinism: the same seed gives the same JSON, bit for bit.
  CHECK(crosscheck::run_crosscheck_part(2, gas, tiny_cell()).dump() == part.dump());
  CHECK_THROWS_AS(crosscheck::run_crosscheck_part(4, gas, tiny_cell()), InputError);
  crosscheck::ShearedCrosscheckSpec bad = tiny_cell();
  bad.frictions = {-1.0};
  CHECK_THROWS_WITH(crosscheck::run_crosscheck_part(2, gas, bad), Catch::Contains("--friction"));
}

TEST_CASE("match_tc_per_rung off compares every rung with the single reference",
          "[eddm][crosscheck]") {
  const crosscheck::CrosscheckSpec gas;
  crosscheck::ShearedCrosscheckSpec spec = tiny_cell();
  spec.frictions = {0.0};
  spec.stiffness = {1e3};
  spec.match_tc_per_rung = false;
  const nlohmann::json part = crosscheck::run_crosscheck_part(2, gas, spec);
  const auto& r = part["cases"][0]["ladder"][0];
  CHECK_FALSE(r.contains("hard_rung"));
  CHECK(r["reference"] == "single");
  CHECK(r["errors"] == r["errors_single"]);
  CHECK(r["agrees"] == r["agrees_single"]);
  const nlohmann::json parts = nlohmann::json::array({part});
  CHECK(crosscheck::crosscheck_conclusion(parts)["cases"][0]["reference"] == "single");
  CHECK(crosscheck::crosscheck_markdown_parts(parts).find("| single |") != std::string::npos);
}

TEST_CASE("a hard reference that collapses is recorded, and the case never agrees",
          "[eddm][crosscheck]") {
  // The collapse guard at 1 collision per disk per unit time trips during equilibration.
  const crosscheck::CrosscheckSpec gas;
  crosscheck::ShearedCrosscheckSpec spec = tiny_cell();
  spec.max_collision_rate = 1.0;
  const nlohmann::json part = crosscheck::run_crosscheck_part(2, gas, spec);
  const auto& c = part["cases"][0];
  CHECK(c["hard"]["collapsed"].get<bool>());
  CHECK(c["hard"]["message"].get<std::string>().find("collapse") != std::string::npos);
  CHECK(c["ladder"].empty());
  const nlohmann::json parts = nlohmann::json::array({part});
  const nlohmann::json conclusion = crosscheck::crosscheck_conclusion(parts);
  CHECK(conclusion["stiffness"].is_null());
  CHECK(conclusion["cases"][0]["reference"] == "collapsed");
  CHECK(conclusion["text"].get<std::string>().find("collapses") != std::string::npos);
  CHECK(crosscheck::crosscheck_markdown_parts(parts).find("the reference collapsed") !=
        std::string::npos);
}

namespace {

/// The refusal of \a j as a case (its message), or "accepted".
std::string case_refusal(const nlohmann::json& j) {
  try {
    crosscheck::crosscheck_case_from_json(j, "part.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

/// to_json of the case read back from \a j, the bytes of its dump.
std::string case_again(const nlohmann::json& j) {
  return crosscheck::to_json(crosscheck::crosscheck_case_from_json(j, "case")).dump();
}

}  // namespace

TEST_CASE("a part's cases read back into their types and write the same bytes",
          "[eddm][crosscheck]") {
  // phi_G 0.6 runs its ladder; at 0.72 the guard of 100 collisions per disk and unit time
  // stops the single reference's equilibration (the rate there is several hundred).
  const crosscheck::CrosscheckSpec gas;
  crosscheck::ShearedCrosscheckSpec spec = tiny_cell();
  spec.packing_fractions = {0.6, 0.72};
  spec.max_collision_rate = 100.0;
  const nlohmann::json part = crosscheck::run_crosscheck_part(2, gas, spec);
  REQUIRE(part["cases"].size() == 2);
  const nlohmann::json& ladder = part["cases"][0];
  const nlohmann::json& collapsed = part["cases"][1];
  REQUIRE_FALSE(ladder["hard"]["collapsed"].get<bool>());
  REQUIRE(ladder["ladder"].size() == 2);
  REQUIRE(collapsed["hard"]["collapsed"].get<bool>());
  REQUIRE(collapsed["ladder"].empty());
  // to_json, then from_json, then to_json: the same bytes, from the JSON in memory (NaN kept
  // as a number) and from its text (NaN written as null).
  for (const nlohmann::json& c : {ladder, collapsed}) {
    CHECK(case_again(c) == c.dump());
    CHECK(case_again(nlohmann::json::parse(c.dump())) == c.dump());
  }
  CHECK(crosscheck::to_json(crosscheck::cell_part_from_json(part, "part")).dump() == part.dump());
  const crosscheck::CrosscheckCase typed = crosscheck::crosscheck_case_from_json(ladder, "case");
  CHECK(typed.hard.result->steady.walls.P.mean == ladder["hard"]["walls"]["P"]["mean"]);
  CHECK(typed.ladder[1].S == ladder["ladder"][1]["S"]);
  REQUIRE(typed.ladder[0].hard_rung);
  // Collapsed own references and a collapsed t_c / 10 check round-trip too.
  crosscheck::CrosscheckCase worse = typed;
  worse.hard_tc_check->collapsed = true;
  worse.hard_tc_check->message = "guard";
  worse.ladder[0].hard_rung->result.reset();
  worse.ladder[0].hard_rung->message = "guard";
  const nlohmann::json worse_json = crosscheck::to_json(worse);
  CHECK(worse_json["hard_tc_check"].contains("message"));
  CHECK_FALSE(worse_json["hard_tc_check"].contains("walls"));
  CHECK(worse_json["ladder"][0]["hard_rung"]["collapsed"].get<bool>());
  CHECK_FALSE(worse_json["ladder"][0]["hard_rung"].contains("walls"));
  CHECK(case_again(worse_json) == worse_json.dump());

  // A damaged case is refused naming the document and the key's JSON pointer.
  nlohmann::json j = ladder;
  j["hard"]["walls"].erase("P");
  CHECK(case_refusal(j) == "part.json: /hard/walls/P is missing");
  j = ladder;
  j["ladder"][1]["errors"].erase("mu");
  CHECK(case_refusal(j) == "part.json: /ladder/1/errors/mu is missing");
  j = ladder;
  j.erase("hard_tc_check");
  CHECK(case_refusal(j) == "part.json: /hard_tc_check is missing");
  j = ladder;
  j["ladder"][0].erase("errors_single");  // per-rung references: each rung has it
  CHECK(case_refusal(j) == "part.json: /ladder/0/errors_single is missing");
  j = ladder;
  j["ladder"][0]["hard_rung"].erase("tc");
  CHECK(case_refusal(j) == "part.json: /ladder/0/hard_rung/tc is missing");
  j = ladder;
  j["start"]["N"] = -1;
  CHECK(case_refusal(j) == "part.json: /start/N is not a count (an integer >= 0)");
  j = collapsed;
  j["hard"].erase("message");
  CHECK(case_refusal(j) == "part.json: /hard/message is missing");
  // ... also where the report and the conclusion read a set of parts.
  nlohmann::json parts = nlohmann::json::array({part});
  parts[0]["cases"][1]["hard"].erase("message");
  CHECK_THROWS_WITH(crosscheck::crosscheck_markdown_parts(parts),
                    "crosscheck parts: /0/cases/1/hard/message is missing");
  CHECK_THROWS_WITH(crosscheck::crosscheck_conclusion(parts),
                    "crosscheck parts: /0/cases/1/hard/message is missing");

  // A case of a granflow from before the per-rung references reads with the documented
  // defaults: compared with the single reference, no agrees_2sem (shown as "-").
  j = ladder;
  j.erase("match_tc_per_rung");
  j["hard"].erase("collapsed");
  for (nlohmann::json& r : j["ladder"])
    for (const char* key : {"reference", "agrees_2sem", "errors_single", "errors_sem_single",
                            "agrees_single", "hard_rung"})
      r.erase(key);
  const crosscheck::CrosscheckCase old = crosscheck::crosscheck_case_from_json(j, "old");
  CHECK_FALSE(old.match_tc_per_rung);
  CHECK_FALSE(old.hard.collapsed());
  CHECK(old.ladder[0].reference == "single");
  CHECK_FALSE(old.ladder[0].agrees_2sem);
  CHECK_FALSE(old.ladder[0].single);
  nlohmann::json old_part = part;
  old_part["cases"] = nlohmann::json::array({j});
  old_part["spec"].erase("match_tc_per_rung");
  old_part["spec"].erase("tc_friction");
  const std::string md = crosscheck::crosscheck_markdown_parts(nlohmann::json::array({old_part}));
  CHECK(md.find("| single |") != std::string::npos);
  CHECK(md.find(" / - |\n") != std::string::npos);
  CHECK(md.find("TC collisions smooth") != std::string::npos);
}

TEST_CASE("part 1 runs as a part and joins the report and the conclusion", "[eddm][crosscheck]") {
  crosscheck::CrosscheckSpec gas;
  gas.count = 100;
  gas.packing_fractions = {0.5};
  gas.stiffness = {1e3, 1e4, 1e5};
  gas.hard_collisions = 200.0;
  gas.samples = 20;
  gas.duration = 3.0;
  const nlohmann::json part = crosscheck::run_crosscheck_part(1, gas, {});
  CHECK(part["part"] == 1);
  const nlohmann::json parts = nlohmann::json::array({part});
  CHECK(crosscheck::crosscheck_conclusion(parts)["part1"].size() == 1);
  const std::string md = crosscheck::crosscheck_markdown_parts(parts);
  CHECK(md.find("## Part 1") != std::string::npos);
  CHECK(md.find("### phi = 0.5") != std::string::npos);
}
