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
