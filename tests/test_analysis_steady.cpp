// Steady-state fits over state points (mu(I), packing laws, straight lines) and the derived
// quantities I and Delta mu.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/steady_fits.hpp"
#include "test_analysis_support.hpp"

using namespace granflow;
using namespace granflow::analysis;
using granflow::test::Coverage;
using granflow::test::gaussian;
using granflow::test::linspace;

TEST_CASE("a line through exact points is recovered with zero error", "[analysis]") {
  const auto x = linspace(0.0, 1.0, 6);
  std::vector<double> y;
  for (double v : x) y.push_back(2.0 - 3.0 * v);
  const LineFit f = fit_line(x, y);
  REQUIRE(f.quality.status == FitStatus::kOk);
  CHECK(f.intercept.value == Approx(2.0));
  CHECK(f.slope.value == Approx(-3.0));
  CHECK(f.slope.error == Approx(0.0).margin(1e-12));
  CHECK(f.quality.r_squared == Approx(1.0));
  CHECK(f.at(0.5) == Approx(0.5));
}

TEST_CASE("with the points' errors given, small residuals do not shrink the fit's errors",
          "[analysis]") {
  // Exact points with errors sigma_i: chi^2 = 0, and the errors are those the data's errors
  // imply (Numerical Recipes, 2nd ed., eq. 15.2.9: sigma_a^2 = Sxx / Delta, sigma_b^2 =
  // S / Delta, S = sum 1 / sigma_i^2, Sx, Sxx likewise, Delta = S Sxx - Sx^2), not zero.
  // Scatter beyond the errors widens them by sqrt(chi^2 / dof) (the PDG scale factor).
  const auto x = linspace(0.0, 0.06, 4);
  const std::vector<double> err = {3e-4, 4e-4, 3e-4, 5e-4};
  double s = 0.0, sx = 0.0, sxx = 0.0;
  std::vector<double> y;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1.0 / (err[i] * err[i]);
    s += w;
    sx += w * x[i];
    sxx += w * x[i] * x[i];
    y.push_back(0.8105 - 0.296 * x[i]);
  }
  const double delta = s * sxx - sx * sx;
  const LineFit f = fit_line(x, y, err);
  REQUIRE(f.quality.status == FitStatus::kOk);
  CHECK_FALSE(f.quality.errors_scaled);
  CHECK(f.quality.p_value == Approx(1.0));
  CHECK(f.intercept.error == Approx(std::sqrt(sxx / delta)).epsilon(1e-9));
  CHECK(f.slope.error == Approx(std::sqrt(s / delta)).epsilon(1e-9));
  // The points pushed 2 sigma off the line in a U (+, -, -, +), which no line absorbs.
  std::vector<double> noisy = y;
  for (std::size_t i = 0; i < x.size(); ++i) noisy[i] += (i % 3 == 0 ? 2.0 : -2.0) * err[i];
  const LineFit g = fit_line(x, noisy, err);
  REQUIRE(g.quality.status == FitStatus::kOk);
  const double ratio = g.quality.chi_squared / static_cast<double>(g.quality.dof);
  REQUIRE(ratio > 1.0);
  CHECK(g.quality.errors_scaled);
  CHECK(g.slope.error == Approx(std::sqrt(s / delta * ratio)).epsilon(1e-9));
}

TEST_CASE("line fits: error bars cover the truth about 68% of the time", "[analysis]") {
  // 12 points: dof = 10, expected coverage P(|t_10| < 1) = 0.66 with residual scaling.
  const auto x = linspace(0.0, 0.04, 12);
  Rng rng(11);
  Coverage slope, intercept, weighted_slope;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> y, yw, err;
    for (double v : x) {
      y.push_back(0.813 - 0.28 * v + 1e-3 * gaussian(rng));
      const double s = 5e-4 * (1.0 + 40.0 * v);  // heteroscedastic, errors known
      yw.push_back(0.813 - 0.28 * v + s * gaussian(rng));
      err.push_back(s);
    }
    const LineFit f = fit_line(x, y);
    slope.add(f.slope, -0.28);
    intercept.add(f.intercept, 0.813);
    weighted_slope.add(fit_line(x, yw, err).slope, -0.28);
  }
  INFO("coverage slope " << slope.fraction() << ", intercept " << intercept.fraction()
                         << ", weighted slope " << weighted_slope.fraction());
  for (const Coverage* c : {&slope, &intercept, &weighted_slope}) {
    CHECK(c->fraction() > 0.55);
    CHECK(c->fraction() < 0.80);
  }
}

TEST_CASE("line fits refuse ill-posed inputs with a reason", "[analysis]") {
  CHECK(fit_line({1.0}, {2.0}).quality.status == FitStatus::kTooFewPoints);
  CHECK(fit_line({1.0, 1.0, 1.0}, {1.0, 2.0, 3.0}).quality.status == FitStatus::kDegenerate);
  CHECK(fit_line({1.0, 2.0}, {1.0, 2.0, 3.0}).quality.status == FitStatus::kInvalidInput);
  CHECK(fit_line({1.0, 2.0, 3.0}, {1.0, 2.0, 3.0}, {0.1, 0.0, 0.1}).quality.status ==
        FitStatus::kInvalidInput);
  const LineFit two = fit_line({0.0, 1.0}, {1.0, 3.0});
  CHECK(two.quality.status == FitStatus::kExactlyDetermined);
  CHECK(two.slope.value == Approx(2.0));
  CHECK(std::isnan(two.slope.error));
  CHECK_FALSE(two.quality.reason.empty());
  // Two points with errors: exact, with the errors the data errors imply:
  // slope = (y1 - y0) / (x1 - x0), sigma = sqrt(s0^2 + s1^2) / (x1 - x0).
  const LineFit two_err = fit_line({0.0, 2.0}, {1.0, 3.0}, {0.3, 0.4});
  CHECK(two_err.quality.status == FitStatus::kExactlyDetermined);
  CHECK(two_err.slope.error == Approx(0.25));
  const LineFit bad = fit_line({0.0, 0.0}, {1.0, 2.0});
  CHECK(std::isnan(bad.slope.value));
}

TEST_CASE("the packing law phi = phi* - m I recovers the paper's values", "[analysis]") {
  const auto i = linspace(0.005, 0.06, 8);
  std::vector<double> phi;
  for (double v : i) phi.push_back(0.813 - 0.28 * v);
  const PackingLawFit f = fit_packing_law(i, phi);
  REQUIRE(f.quality.usable());
  CHECK(f.phi_max.value == Approx(0.813));
  CHECK(f.slope_m.value == Approx(0.28));
}

namespace {
std::vector<double> mu_points(const std::vector<double>& i, const MuOfI& law) {
  std::vector<double> mu;
  for (double v : i) mu.push_back(mu_of_i(law, v));
  return mu;
}
}  // namespace

TEST_CASE("mu(I) fits recover the paper's law, with honest error bars", "[analysis]") {
  const auto i = linspace(0.01, 0.6, 20);
  const MuOfIFit exact = fit_mu_of_i(i, mu_points(i, kPaperMuOfI), {}, {0.3, 0.7, 0.2});
  REQUIRE(exact.quality.status == FitStatus::kOk);
  CHECK(exact.mu1.value == Approx(0.277).epsilon(1e-8));
  CHECK(exact.mu2.value == Approx(0.85).epsilon(1e-8));
  CHECK(exact.i0.value == Approx(0.364).epsilon(1e-8));

  // 20 points, 3 parameters: dof = 17, expected coverage 0.67.
  Rng rng(5);
  Coverage mu1, mu2, i0;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> mu = mu_points(i, kPaperMuOfI);
    for (double& m : mu) m += 0.005 * gaussian(rng);
    const MuOfIFit f = fit_mu_of_i(i, mu);
    REQUIRE(f.quality.status == FitStatus::kOk);
    mu1.add(f.mu1, 0.277);
    mu2.add(f.mu2, 0.85);
    i0.add(f.i0, 0.364);
  }
  INFO("coverage mu1 " << mu1.fraction() << ", mu2 " << mu2.fraction() << ", I0 " << i0.fraction());
  for (const Coverage* c : {&mu1, &mu2, &i0}) {
    CHECK(c->fraction() > 0.55);
    CHECK(c->fraction() < 0.80);
  }
}

TEST_CASE("the steady laws over state points: which point enters which law", "[analysis]") {
  // Synthetic state points on known laws (mu(I): the paper's; phi_c = 0.813 - 0.28 I_c;
  // phi_G = 0.805 - 0.5 I_G), with small errors, plus points that must be left out.
  std::vector<SteadyLawPoint> pts;
  for (double i : linspace(0.005, 0.08, 7)) {
    const double ig = 0.5 * i;
    pts.push_back({{i, 1e-4},
                   {mu_of_i(kPaperMuOfI, i), 1e-4},
                   {0.813 - 0.28 * i, 1e-5},
                   {i, 1e-4},
                   {ig, 1e-4},
                   {0.805 - 0.5 * ig, 1e-5},
                   true,
                   false});
  }
  SteadyLawPoint loose = pts.back();  // a loose point on mu(I), off the packing laws
  loose.i_c = {0.3, 1e-4};
  loose.mu_c = {mu_of_i(kPaperMuOfI, 0.3), 1e-4};
  loose.phi_c = loose.phi_g = {0.5, 1e-5};
  loose.in_range = false;
  loose.mu_only = true;
  SteadyLawPoint outside = loose;  // outside the range and not in mu(I): in no law
  outside.mu_c = {5.0, 1e-4};
  outside.mu_only = false;
  pts.push_back(loose);
  pts.push_back(outside);
  const SteadyLawFits f = fit_steady_laws(pts);
  REQUIRE(f.mu_of_i.quality.usable());
  CHECK(f.mu_of_i.mu1.value == Approx(kPaperMuOfI.mu1).epsilon(1e-6));
  CHECK(f.mu_of_i.mu2.value == Approx(kPaperMuOfI.mu2).epsilon(1e-6));
  CHECK(f.mu_of_i.i0.value == Approx(kPaperMuOfI.i0).epsilon(1e-6));
  // Its covariance, scaled like the errors: their squares on the diagonal, symmetric.
  const std::array<double, 9>& c = f.mu_of_i.covariance;
  CHECK(c[0] == Approx(f.mu_of_i.mu1.error * f.mu_of_i.mu1.error));
  CHECK(c[4] == Approx(f.mu_of_i.mu2.error * f.mu_of_i.mu2.error));
  CHECK(c[8] == Approx(f.mu_of_i.i0.error * f.mu_of_i.i0.error));
  CHECK(c[5] == c[7]);
  CHECK(c[1] == c[3]);
  // Without data errors the covariance is scaled by chi^2 / dof like the errors, and mu2
  // and I0 are positively correlated (a higher mu2 is offset by a higher I0).
  std::vector<double> is, mus;
  for (double i : linspace(0.005, 0.5, 9)) {
    is.push_back(i);
    mus.push_back(mu_of_i(kPaperMuOfI, i) + (is.size() % 2 ? 0.003 : -0.003));
  }
  const MuOfIFit noisy = fit_mu_of_i(is, mus);
  REQUIRE(noisy.quality.usable());
  CHECK(noisy.quality.errors_scaled);
  CHECK(noisy.covariance[4] == Approx(noisy.mu2.error * noisy.mu2.error));
  CHECK(noisy.covariance[8] == Approx(noisy.i0.error * noisy.i0.error));
  CHECK(noisy.covariance[5] / (noisy.mu2.error * noisy.i0.error) > 0.5);
  CHECK(f.phi_of_i.phi_max.value == Approx(0.813).epsilon(1e-9));
  CHECK(f.phi_of_i.slope_m.value == Approx(0.28).epsilon(1e-9));
  CHECK(f.phi_of_i_mean_normal.slope_m.value == Approx(0.28).epsilon(1e-9));
  CHECK(f.phi_g_of_i_g.phi_max.value == Approx(0.805).epsilon(1e-9));
  CHECK(f.phi_g_of_i_g.slope_m.value == Approx(0.5).epsilon(1e-9));
  // Taken as a point in range, the loose point would pull phi(I) off its law.
  pts[pts.size() - 2].in_range = true;
  CHECK(fit_steady_laws(pts).phi_of_i.phi_max.value != Approx(0.813).epsilon(1e-6));
}

TEST_CASE("phi(I) over two cells: a phi* of each cell's own and one m", "[analysis]") {
  // The paper's two heights (phi* = 0.813 and 0.818, m = 0.28 for both), the taller cell
  // at higher I_c. Exact points: the common-slope fit recovers both intercepts and m; one
  // line through both cells does not: its slope takes up part of the jump of phi* between
  // them (m = 0.2145 here, numpy.polyfit on the same points), which is why the joint report
  // does not pool phi(I) so.
  const std::vector<double> i1 = linspace(0.005, 0.04, 6), i2 = linspace(0.03, 0.1, 5);
  std::vector<double> y1, y2, e1(i1.size(), 1e-4), e2(i2.size(), 2e-4);
  for (double i : i1) y1.push_back(0.813 - 0.28 * i);
  for (double i : i2) y2.push_back(0.818 - 0.28 * i);
  const CommonSlopePackingFit f = fit_packing_laws_common_slope({i1, i2}, {y1, y2}, {e1, e2});
  REQUIRE(f.quality.usable());
  CHECK(f.quality.points == 11);
  CHECK(f.quality.dof == 8);
  REQUIRE(f.phi_max.size() == 2);
  CHECK(f.phi_max[0].value == Approx(0.813).epsilon(1e-12));
  CHECK(f.phi_max[1].value == Approx(0.818).epsilon(1e-12));
  CHECK(f.slope_m.value == Approx(0.28).epsilon(1e-10));
  std::vector<double> all_i = i1, all_y = y1;
  all_i.insert(all_i.end(), i2.begin(), i2.end());
  all_y.insert(all_y.end(), y2.begin(), y2.end());
  CHECK(fit_packing_law(all_i, all_y).slope_m.value == Approx(0.21448604).epsilon(1e-6));
  // Noisy points (errors given): the errors are the weighted fit's, the intercepts' errors
  // follow each cell's own points (the cell with more, more precise points: smaller).
  std::vector<double> n1 = y1, n2 = y2;
  for (std::size_t k = 0; k < n1.size(); ++k) n1[k] += (k % 2 ? 1.0 : -1.0) * 1e-4;
  for (std::size_t k = 0; k < n2.size(); ++k) n2[k] += (k % 2 ? -1.0 : 1.0) * 2e-4;
  const CommonSlopePackingFit g = fit_packing_laws_common_slope({i1, i2}, {n1, n2}, {e1, e2});
  REQUIRE(g.quality.usable());
  CHECK(g.phi_max[0].error > 0.0);
  CHECK(g.phi_max[0].error < g.phi_max[1].error);
  CHECK(std::abs(g.slope_m.value - 0.28) < 3.0 * g.slope_m.error);
  // Refused: a cell without points; no spread of I within any cell (each cell's one point
  // sets its own phi*, nothing is left for m).
  CHECK(fit_packing_laws_common_slope({i1, {}}, {y1, {}}).quality.status ==
        FitStatus::kTooFewPoints);
  CHECK(fit_packing_laws_common_slope({{0.01, 0.01}, {0.05}}, {{0.81, 0.81}, {0.80}})
            .quality.status == FitStatus::kDegenerate);
  // From state points: only those in range enter, each in its own cell.
  std::vector<std::vector<SteadyLawPoint>> cells(2);
  for (std::size_t k = 0; k < i1.size(); ++k)
    cells[0].push_back({{i1[k], 1e-4}, {}, {y1[k], 1e-5}, {}, {}, {}, true, false});
  for (std::size_t k = 0; k < i2.size(); ++k)
    cells[1].push_back({{i2[k], 1e-4}, {}, {y2[k], 1e-5}, {}, {}, {}, true, false});
  cells[1].push_back({{0.3, 1e-4}, {}, {0.5, 1e-5}, {}, {}, {}, false, true});  // loose
  const CommonSlopePackingFit c = fit_cells_packing_law(cells);
  REQUIRE(c.quality.usable());
  CHECK(c.quality.points == 11);
  CHECK(c.phi_max[1].value == Approx(0.818).epsilon(1e-10));
  CHECK(c.slope_m.value == Approx(0.28).epsilon(1e-8));
  // A cell with no point in range has no phi* and leaves the fit to the others.
  cells.insert(cells.begin() + 1, std::vector<SteadyLawPoint>{cells[1].back()});  // loose only
  const CommonSlopePackingFit three = fit_cells_packing_law(cells);
  REQUIRE(three.quality.usable());
  REQUIRE(three.phi_max.size() == 3);
  CHECK(std::isnan(three.phi_max[1].value));
  CHECK(three.phi_max[2].value == c.phi_max[1].value);
  CHECK(three.slope_m.value == c.slope_m.value);
}

TEST_CASE("mu(I) with 3 points is exactly determined, fewer are refused", "[analysis]") {
  const std::vector<double> i = {0.02, 0.1, 0.5};
  const std::vector<double> mu = mu_points(i, kPaperMuOfI);
  const MuOfIFit no_errors = fit_mu_of_i(i, mu);
  CHECK(no_errors.quality.status == FitStatus::kExactlyDetermined);
  CHECK(no_errors.mu1.value == Approx(0.277).epsilon(1e-6));
  CHECK(std::isnan(no_errors.mu1.error));
  CHECK_FALSE(no_errors.quality.reason.empty());

  // With data errors the errors come from them alone: linear propagation, which covers
  // the truth about 68% of the time when the errors are small.
  Rng rng(9);
  Coverage mu1;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> noisy = mu, err(3, 0.002);
    for (double& m : noisy) m += 0.002 * gaussian(rng);
    const MuOfIFit f = fit_mu_of_i(i, noisy, err);
    REQUIRE(f.quality.status == FitStatus::kExactlyDetermined);
    mu1.add(f.mu1, 0.277);
  }
  INFO("coverage mu1 (3 points, data errors) " << mu1.fraction());
  CHECK(mu1.fraction() > 0.55);
  CHECK(mu1.fraction() < 0.80);

  CHECK(fit_mu_of_i({0.1, 0.2}, {0.4, 0.5}).quality.status == FitStatus::kTooFewPoints);
  CHECK(fit_mu_of_i({0.1, -0.2, 0.3}, {0.4, 0.5, 0.6}).quality.status == FitStatus::kInvalidInput);
}

TEST_CASE("derived quantities: I, mu(I) and Delta mu", "[analysis]") {
  // I = gamma d / sqrt(P / rho): gamma = 0.5, P = 4, rho = 1 gives 0.25.
  CHECK(inertial_number(0.5, 4.0, 1.0) == Approx(0.25));
  CHECK(std::isnan(inertial_number(0.5, 0.0, 1.0)));
  const auto profile = inertial_number_profile({0.5, 1.0}, {4.0, 1.0}, 1.0);
  CHECK(profile[1] == Approx(1.0));
  // mu(I0) = (mu1 + mu2) / 2; odd extension.
  CHECK(mu_of_i(kPaperMuOfI, 0.364) == Approx(0.5 * (0.277 + 0.85)));
  CHECK(mu_of_i(kPaperMuOfI, -0.364) == Approx(-0.5 * (0.277 + 0.85)));
  CHECK(mu_of_i(kPaperMuOfI, 1e-12) == Approx(0.277));
  // On the law Delta mu = 0; 10% below it Delta mu = 0.1.
  const double i = 0.05, m = mu_of_i(kPaperMuOfI, i);
  CHECK(delta_mu(kPaperMuOfI, i, m) == Approx(0.0).margin(1e-15));
  CHECK(delta_mu(kPaperMuOfI, i, 0.9 * m) == Approx(0.1));
  // Propagated error against a numerical derivative.
  const Estimate d = delta_mu(kPaperMuOfI, Estimate{i, 1e-3}, Estimate{0.9 * m, 0.0});
  const double h = 1e-7;
  const double slope =
      (delta_mu(kPaperMuOfI, i + h, 0.9 * m) - delta_mu(kPaperMuOfI, i - h, 0.9 * m)) / (2 * h);
  CHECK(d.error == Approx(std::abs(slope) * 1e-3).epsilon(1e-5));
  const auto series = delta_mu_series(kPaperMuOfI, {i, i}, {m, 0.9 * m});
  CHECK(series[1] == Approx(0.1));
}
