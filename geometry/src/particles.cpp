#include "granflow/geometry/particles.hpp"

#include "granflow/geometry/units.hpp"

namespace granflow {

void Particles::add(std::uint32_t disk_id, Body disk_body, double cx, double cy, double r,
                    double density) {
  const double m = density * kPi * r * r;
  x.push_back(cx);
  y.push_back(cy);
  vx.push_back(0.0);
  vy.push_back(0.0);
  omega.push_back(0.0);
  angle.push_back(0.0);
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(disk_inertia(m, r));
  id.push_back(disk_id);
  body.push_back(disk_body);
}

namespace {
template <typename T>
void apply_order(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::vector<T>& tmp) {
  tmp.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
  v.swap(tmp);
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  std::vector<double> tmp;
  for (auto* v : {&x, &y, &vx, &vy, &omega, &angle, &radius, &mass, &inertia})
    apply_order(*v, order, tmp);
  std::vector<std::uint32_t> tmp_id;
  apply_order(id, order, tmp_id);
  std::vector<Body> tmp_body;
  apply_order(body, order, tmp_body);
}

std::size_t Particles::count(Body b) const {
  std::size_t n = 0;
  for (Body k : body) n += (k == b);
  return n;
}

double Particles::area(Body b) const {
  double a = 0.0;
  for (std::size_t i = 0; i < size(); ++i)
    if (body[i] == b) a += kPi * radius[i] * radius[i];
  return a;
}

}  // namespace granflow
