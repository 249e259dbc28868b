// Aggregation of reversal samples: folding of both directions and means/errors over half
// periods against a direct computation.
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "granflow/workflow/aggregate.hpp"

using namespace granflow::workflow;

namespace {

std::vector<double> column(const std::string& csv, const std::string& name, std::size_t row) {
  std::istringstream in(csv);
  std::string header, line;
  std::getline(in, header);
  std::size_t col = 0, k = 0;
  std::istringstream hs(header);
  for (std::string h; std::getline(hs, h, ','); ++k)
    if (h == name) col = k;
  std::vector<double> values;
  for (std::size_t r = 0; std::getline(in, line); ++r) {
    if (r != row) continue;
    std::istringstream ls(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(ls, cell, ','); ++c)
      if (c == col) values.push_back(std::stod(cell));
  }
  return values;
}

SampleRow row(std::size_t half, double direction, std::size_t bin, bool band, double y, double phi,
              double u, double P, double tau) {
  SampleRow r;
  r.half = half;
  r.direction = direction;
  r.bin = bin;
  r.band = band;
  r.y = y;
  r.phi = phi;
  r.u = u;
  r.P = P;
  r.tau = tau;
  return r;
}

}  // namespace

TEST_CASE("aggregation folds both directions and averages over half periods", "[aggregate]") {
  // Two chunks (e.g. two replicas), each with two half periods of opposite directions; the
  // rows already carry u and tau along the drive. One sample time, three bins and the band.
  const double H = 6.0, rho = 1.0;
  std::vector<std::vector<SampleRow>> chunks(2);
  const double phis[4] = {0.70, 0.72, 0.71, 0.73}, slopes[4] = {1.0, 1.2, 0.8, 1.0},
               Ps[4] = {10, 12, 11, 9}, taus[4] = {4, 5, 3.5, 4.5};
  for (int h = 0; h < 4; ++h) {
    auto& c = chunks[h / 2];
    const double dir = h % 2 ? -1.0 : 1.0;
    for (std::size_t b = 0; b < 3; ++b) {
      const double y = -1.0 + static_cast<double>(b);  // all three bins inside |y| <= H/6 = 1
      c.push_back(row(h % 2, dir, b, false, y, phis[h], slopes[h] * y, Ps[h], taus[h]));
    }
    c.push_back(row(h % 2, dir, 0, true, 0.0, phis[h], 0.0, Ps[h], taus[h]));
  }
  const Aggregate a = aggregate_samples(chunks, H, rho);
  CHECK(a.half_periods == 4);
  // Direct computation: mean and standard error over the four half periods.
  auto mean = [](const double* v) { return (v[0] + v[1] + v[2] + v[3]) / 4.0; };
  auto sem = [&](const double* v) {
    const double m = mean(v);
    double s = 0;
    for (int k = 0; k < 4; ++k) s += (v[k] - m) * (v[k] - m);
    return std::sqrt(s / 3.0 / 4.0);
  };
  CHECK(column(a.central, "phi_c", 0)[0] == Approx(mean(phis)));
  CHECK(column(a.central, "phi_c_sem", 0)[0] == Approx(sem(phis)));
  CHECK(column(a.central, "gamma_c", 0)[0] ==
        Approx(mean(slopes)));  // band slope of u(y), per half
  CHECK(column(a.central, "gamma_c_sem", 0)[0] == Approx(sem(slopes)));
  CHECK(column(a.central, "mu_c", 0)[0] == Approx(mean(taus) / mean(Ps)));
  CHECK(column(a.central, "I_c", 0)[0] == Approx(mean(slopes) / std::sqrt(mean(Ps) / rho)));
  CHECK(column(a.central, "halves", 0)[0] == 4);
  // Profiles: bin 2 (y = 1) has u = slope, averaged over the halves of both directions.
  CHECK(column(a.profiles, "u", 2)[0] == Approx(mean(slopes)));
  CHECK(column(a.profiles, "P", 2)[0] == Approx(mean(Ps)));
  // Every half period's profile, in the order chunk, half, time, bin: 4 x 3 rows.
  for (std::size_t r = 0; r < 12; ++r) {
    const std::size_t h = r / 3, b = r % 3, chunk = h / 2;
    INFO("row " << r);
    CHECK(column(a.half_profiles, "chunk", r)[0] == static_cast<double>(chunk));
    CHECK(column(a.half_profiles, "half", r)[0] == static_cast<double>(h % 2));
    CHECK(column(a.half_profiles, "bin", r)[0] == static_cast<double>(b));
    CHECK(column(a.half_profiles, "u", r)[0] == slopes[h] * (-1.0 + static_cast<double>(b)));
    CHECK(column(a.half_profiles, "P", r)[0] == Ps[h]);
  }
  CHECK(column(a.half_profiles, "u", 12).empty());
  CHECK_THROWS(parse_samples("header\n1,2,3\n", "bad.csv"));
}

TEST_CASE("halves.csv lists the half periods in the order they were run, with the walls",
          "[aggregate]") {
  // Twelve chunks of one half period each: chunk 10 comes after chunk 9 (a string order of
  // "chunk#half" would put "10#0" before "2#0" and scramble the blocks of the plateau's
  // block errors). The walls' P and tau travel with every row.
  std::vector<std::vector<SampleRow>> chunks(12);
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    SampleRow r = row(0, 1.0, 0, true, 0.0, 0.7, 0.0, 10.0 + static_cast<double>(c), 4.0);
    r.wall_P = 100.0 + static_cast<double>(c);
    r.wall_tau = 40.0 + static_cast<double>(c);
    chunks[c].push_back(row(0, 1.0, 0, false, 0.0, 0.7, 0.0, 10.0, 4.0));
    chunks[c].push_back(r);
  }
  const Aggregate a = aggregate_samples(chunks, 6.0, 1.0);
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    INFO("row " << c);
    CHECK(column(a.halves, "chunk", c)[0] == static_cast<double>(c));
    CHECK(column(a.halves, "half", c)[0] == 0.0);
    CHECK(column(a.halves, "P_c", c)[0] == 10.0 + c);
    CHECK(column(a.halves, "wall_P", c)[0] == 100.0 + c);
    CHECK(column(a.halves, "wall_tau", c)[0] == 40.0 + c);
  }
}

TEST_CASE("the band's contact fabric folds like tau: a_s = -4 direction F_xy, NaN from old samples",
          "[aggregate][fabric]") {
  // Two half periods of opposite directions whose band fabrics are mirror images (F_xy of
  // opposite signs): along the drive both have a_s = 0.2 (the normals along the compression
  // axis, F_xy < 0 for du/dy > 0), so the mean is 0.2 with no scatter.
  std::vector<std::vector<SampleRow>> chunks(1);
  for (int h = 0; h < 2; ++h) {
    const double dir = h ? -1.0 : 1.0;
    chunks[0].push_back(row(h, dir, 0, false, 0.0, 0.7, 0.0, 10.0, 4.0));
    SampleRow band = row(h, dir, 0, true, 0.0, 0.7, 0.0, 10.0, 4.0);
    band.fabric_xx = 0.45;  // more vertical normals: a_n = 2 (F_xx - F_yy) = -0.2, which the
    band.fabric_yy = 0.55;  // mirror image of the other half period leaves unchanged
    band.fabric_xy = -0.05 * dir;
    chunks[0].push_back(band);
  }
  const Aggregate a = aggregate_samples(chunks, 6.0, 1.0);
  CHECK(column(a.halves, "fabric_c", 0)[0] == Approx(0.2));
  CHECK(column(a.halves, "fabric_c", 1)[0] == Approx(0.2));
  CHECK(column(a.central, "fabric_c", 0)[0] == Approx(0.2));
  CHECK(column(a.central, "fabric_c_sem", 0)[0] == Approx(0.0).margin(1e-15));
  CHECK(column(a.halves, "fabric_n_c", 0)[0] == Approx(-0.2));
  CHECK(column(a.halves, "fabric_n_c", 1)[0] == Approx(-0.2));
  CHECK(column(a.central, "fabric_n_c", 0)[0] == Approx(-0.2));
  CHECK(column(a.central, "fabric_n_c_sem", 0)[0] == Approx(0.0).margin(1e-15));
  // samples.csv: 19 columns with the fabric, 15 from an older granflow (NaN, no contacts).
  const std::string head =
      "half,direction,time_index,time,region,bin,y,phi,u,P,tau,T,Z,wall_P,wall_tau\n";
  const std::vector<SampleRow> now =
      parse_samples(head + "0,1,0,0.5,band,0,0,0.7,0,10,4,1,3,10,4,0.6,-0.05,0.4,120\n", "s.csv");
  REQUIRE(now.size() == 1);
  CHECK(now[0].fabric_xy == -0.05);
  CHECK(now[0].contacts == 120);
  CHECK(now[0].fabric_shear() == Approx(0.2));
  const std::vector<SampleRow> old =
      parse_samples(head + "0,1,0,0.5,band,0,0,0.7,0,10,4,1,3,10,4\n", "s.csv");
  REQUIRE(old.size() == 1);
  CHECK(std::isnan(old[0].fabric_shear()));
  CHECK_THROWS_WITH(parse_samples(head + "0,1,0,0.5,band,0,0,0.7,0,10,4,1,3,10,4,0.6\n", "s.csv"),
                    "s.csv:2: expected 19 columns, found 16");
}
