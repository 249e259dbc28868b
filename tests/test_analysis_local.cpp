// Local polynomial fits of profiles: the shear rate du/dy and the curvature number kappa.
#include <catch2/catch.hpp>
#include <cmath>

#include "granflow/analysis/local_fits.hpp"
#include "test_analysis_support.hpp"

using namespace granflow;
using namespace granflow::analysis;
using granflow::test::Coverage;
using granflow::test::gaussian;
using granflow::test::linspace;

namespace {
// u(y) = c0 + c1 y + c2 y^2 + c3 y^3 and its derivative.
constexpr double c0 = 0.1, c1 = 0.5, c2 = -0.02, c3 = 0.003;
double cubic(double y) { return c0 + y * (c1 + y * (c2 + y * c3)); }
double cubic_slope(double y) { return c1 + y * (2.0 * c2 + 3.0 * y * c3); }
}  // namespace

TEST_CASE("a cubic degree local fit differentiates a cubic u(y) exactly", "[analysis]") {
  const auto y = linspace(-8.5, 8.5, 18);  // bins of 1 d over H ~ 18 d
  std::vector<double> u;
  for (double v : y) u.push_back(cubic(v));
  const ShearRateProfile g = shear_rate_profile(y, u, {}, {5, 3});
  REQUIRE(g.quality.usable());
  for (std::size_t k = 0; k < y.size(); ++k)
    CHECK(g.shear_rate[k].value == Approx(cubic_slope(y[k])).margin(1e-12));
}

TEST_CASE("a quadratic local fit of a cubic is biased by c3 <s^4> / <s^2>", "[analysis]") {
  // On a symmetric window s^3 projects on s with coefficient sum s^4 / sum s^2 (s^3 is
  // orthogonal to 1 and s^2): gamma = u'(y) + c3 sum s^4 / sum s^2; for s = -2..2 (d = 1)
  // that is c3 * 34 / 10. Least-squares projection, e.g. Press et al., NR sec. 15.4.
  const auto y = linspace(-8.5, 8.5, 18);
  std::vector<double> u;
  for (double v : y) u.push_back(cubic(v));
  const ShearRateProfile g = shear_rate_profile(y, u, {}, {5, 2});
  REQUIRE(g.quality.usable());
  for (std::size_t k = 2; k + 2 < y.size(); ++k)
    CHECK(g.shear_rate[k].value == Approx(cubic_slope(y[k]) + c3 * 3.4).margin(1e-12));
}

TEST_CASE("the shear rate's error bars cover the truth about 68% of the time", "[analysis]") {
  // Window of 9 bins, degree 2: dof = 6, so the expected 1-sigma coverage with a residual
  // scaled error is P(|t_6| < 1) = 0.64.
  const auto y = linspace(-8.5, 8.5, 18);
  Rng rng(2024);
  Coverage centre, edge;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> u;
    for (double v : y) u.push_back(c1 * v + 0.05 * gaussian(rng));  // linear: no bias
    const ShearRateProfile g = shear_rate_profile(y, u, {}, {9, 2});
    REQUIRE(g.quality.status == FitStatus::kOk);
    centre.add(g.shear_rate[9], c1);
    edge.add(g.shear_rate[0], c1);
  }
  INFO("coverage centre " << centre.fraction() << ", edge " << edge.fraction());
  CHECK(centre.fraction() > 0.55);
  CHECK(centre.fraction() < 0.80);
  CHECK(edge.fraction() > 0.55);
  CHECK(edge.fraction() < 0.80);
}

TEST_CASE("the shear-rate profile refuses what it cannot fit", "[analysis]") {
  const auto y = linspace(0.0, 3.0, 4);
  const std::vector<double> u = {0, 1, 2, 3};
  const ShearRateProfile few = shear_rate_profile(y, u, {}, {5, 2});
  CHECK(few.quality.status == FitStatus::kTooFewPoints);
  CHECK_FALSE(few.quality.reason.empty());
  const ShearRateProfile exact = shear_rate_profile(y, u, {}, {3, 2});
  CHECK(exact.quality.status == FitStatus::kExactlyDetermined);
  CHECK(exact.shear_rate[1].value == Approx(1.0));
  CHECK(std::isnan(exact.shear_rate[1].error));
  const ShearRateProfile unsorted = shear_rate_profile({0, 2, 1, 3}, u, {}, {3, 1});
  CHECK(unsorted.quality.status == FitStatus::kInvalidInput);
  const ShearRateProfile nan = shear_rate_profile(y, {0, NAN, 2, 3}, {}, {3, 1});
  CHECK(nan.quality.status == FitStatus::kInvalidInput);
  CHECK(std::isnan(nan.quality.r_squared));
}

TEST_CASE("kappa of I = I0 (1 + c y^2 + e y^4) is 2c exactly", "[analysis]") {
  // I''(0) = 2 I0 c, so kappa = d^2 I''(0) / I(0) = 2c (d = 1).
  const double i0 = 0.02, c = -0.004, e = 2e-5;
  const auto y = linspace(-8.75, 8.75, 36);  // bins of 0.5 d over H = 18 d
  std::vector<double> inertial;
  for (double v : y) inertial.push_back(i0 * (1.0 + c * v * v + e * v * v * v * v));
  const KappaFit k = fit_kappa(y, inertial, {}, 12.0);
  REQUIRE(k.quality.usable());
  CHECK(k.quality.points == 24);  // |y| <= 6: 12 bins each side
  CHECK(k.kappa.value == Approx(2.0 * c).epsilon(1e-10));
  CHECK(k.a0.value == Approx(i0).epsilon(1e-10));
  CHECK(k.a4.value == Approx(i0 * e).epsilon(1e-8));
  // The same profile off-centre, y_c = 10.
  std::vector<double> shifted = y;
  for (double& v : shifted) v += 10.0;
  CHECK(fit_kappa(shifted, inertial, {}, 12.0, 10.0).kappa.value == Approx(2.0 * c));
}

TEST_CASE("kappa's error bars cover the truth about 68% of the time", "[analysis]") {
  const double i0 = 0.05, c = 0.01, e = -1e-4, sigma = 0.002;
  const auto y = linspace(-8.75, 8.75, 36);
  Rng rng(77);
  Coverage plain, weighted;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> inertial, errors;
    for (double v : y) {
      const double s = sigma * (1.0 + std::abs(v) / 6.0);  // noisier away from the centre
      inertial.push_back(i0 * (1.0 + c * v * v + e * v * v * v * v) + s * gaussian(rng));
      errors.push_back(s);
    }
    plain.add(fit_kappa(y, inertial).kappa, 2.0 * c);
    weighted.add(fit_kappa(y, inertial, errors).kappa, 2.0 * c);
  }
  INFO("coverage unweighted " << plain.fraction() << ", weighted " << weighted.fraction());
  CHECK(plain.fraction() > 0.55);
  CHECK(plain.fraction() < 0.80);
  CHECK(weighted.fraction() > 0.55);
  CHECK(weighted.fraction() < 0.80);
}

TEST_CASE("kappa is ill-posed where I(0) vanishes and refused with too few bins", "[analysis]") {
  const auto y = linspace(-8.75, 8.75, 36);
  std::vector<double> odd;  // I changes sign at the centre: I(0) = 0
  for (double v : y) odd.push_back(0.01 * v * v - 0.001);
  for (std::size_t k = 0; k < y.size(); ++k) odd[k] += (k % 2 ? 1 : -1) * 0.01;
  const KappaFit zero = fit_kappa(y, odd);
  CHECK(zero.quality.status == FitStatus::kIllPosed);
  CHECK(std::isnan(zero.kappa.value));
  const KappaFit few = fit_kappa({-1.0, 1.0, 20.0}, {1.0, 1.0, 1.0});
  CHECK(few.quality.status == FitStatus::kTooFewPoints);
  const KappaFit mirror = fit_kappa({-2.0, -1.0, 1.0, 2.0}, {1.0, 2.0, 2.0, 1.0});
  CHECK(mirror.quality.status == FitStatus::kDegenerate);  // only two distinct |y|
}
