#include "pair_kernel.hpp"

#include <bit>
#include <cmath>
#include <vector>

#include "contact_force.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace granflow::kernel {
namespace {

// The loops take their arrays as restrict parameters: the force arrays, the springs and
// the inputs are distinct, so nothing is reloaded after a store.
#define GRANFLOW_KERNEL_PARAMS                                                                    \
  std::size_t m, const std::uint32_t *__restrict pi, const std::uint32_t *__restrict pj,          \
      const double *__restrict sx, const double *__restrict sy, const double *__restrict damping, \
      double *__restrict xi, const double *__restrict x, const double *__restrict y,              \
      const double *__restrict vx, const double *__restrict vy, const double *__restrict w,       \
      const double *__restrict rad, double *__restrict fx, double *__restrict fy,                 \
      double *__restrict tq, const Law &c
// (The constants are rebuilt field by field: a copy of the struct compiles to another
// register allocation of the loops.)
#define GRANFLOW_KERNEL_ARGS                                                                     \
  p.count, p.i, p.j, p.shift_x, p.shift_y, p.damping, p.xi, d.x, d.y, d.vx, d.vy, d.w, d.radius, \
      d.fx, d.fy, d.torque, Law {                                                                \
    law.kn, law.kt, law.friction, law.eta_t_ratio, law.guard, law.spring_dt                      \
  }

/// The scalar loop; with kRecord every contact is also appended to \a record.
template <bool kRecord>
bool scalar_loop(std::vector<ContactRecord>* record, GRANFLOW_KERNEL_PARAMS) {
  bool too_deep = false;
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t i = pi[k], j = pj[k];
    const double dx = x[i] - x[j] + sx[k];
    const double dy = y[i] - y[j] + sy[k];
    const double reach = rad[i] + rad[j];
    const double r2 = dx * dx + dy * dy;
    if (r2 >= reach * reach) {
      xi[k] = 0.0;  // contact lost: the tangential spring is released
      continue;
    }
    const Contact f = contact_force(dx, dy, reach, r2, vx[i] - vx[j], vy[i] - vy[j], w[i], rad[i],
                                    w[j], rad[j], damping[k], xi[k], c);
    xi[k] = f.xi;
    GRANFLOW_ADD_CONTACT(f, i, j, fx, fy, tq);
    too_deep |= f.too_deep;
    if constexpr (kRecord)
      record->push_back({i, j, dx, dy, f.fcx, f.fcy, f.fn, f.ft, f.overlap, f.xi});
  }
  return too_deep;
}

/// Pass 1 of the split loops: the indices of the pairs in contact, in list order, without
/// a branch; the springs of the others released. "Not in contact" is r2 >= reach^2 exactly
/// as in the scalar loop (so a NaN distance counts as a contact in both).
inline std::size_t find_touching(std::size_t m, const std::uint32_t* __restrict pi,
                                 const std::uint32_t* __restrict pj, const double* __restrict sx,
                                 const double* __restrict sy, double* __restrict xi,
                                 const double* __restrict x, const double* __restrict y,
                                 const double* __restrict rad, std::uint32_t* __restrict touching) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t i = pi[k], j = pj[k];
    const double dx = x[i] - x[j] + sx[k];
    const double dy = y[i] - y[j] + sy[k];
    const double reach = rad[i] + rad[j];
    const bool touch = !(dx * dx + dy * dy >= reach * reach);
    touching[n] = static_cast<std::uint32_t>(k);
    n += touch;
    // xi, or +0 for a pair not in contact, as a mask on the bits: no branch.
    const std::uint64_t keep = 0 - static_cast<std::uint64_t>(touch);
    xi[k] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(xi[k]) & keep);
  }
  return n;
}

/// Pass 2 from contact \a t on: the forces of the pairs in contact, one at a time.
inline bool split_tail(std::size_t t, std::size_t n, const std::uint32_t* __restrict touching,
                       GRANFLOW_KERNEL_PARAMS) {
  (void)m;
  bool too_deep = false;
  for (; t < n; ++t) {
    const std::uint32_t k = touching[t];
    const std::uint32_t i = pi[k], j = pj[k];
    const double dx = x[i] - x[j] + sx[k];
    const double dy = y[i] - y[j] + sy[k];
    const double reach = rad[i] + rad[j];
    const Contact f = contact_force(dx, dy, reach, dx * dx + dy * dy, vx[i] - vx[j], vy[i] - vy[j],
                                    w[i], rad[i], w[j], rad[j], damping[k], xi[k], c);
    xi[k] = f.xi;
    GRANFLOW_ADD_CONTACT(f, i, j, fx, fy, tq);
    too_deep |= f.too_deep;
  }
  return too_deep;
}

bool split_loop(std::uint32_t* __restrict touching, GRANFLOW_KERNEL_PARAMS) {
  const std::size_t n = find_touching(m, pi, pj, sx, sy, xi, x, y, rad, touching);
  return split_tail(0, n, touching, m, pi, pj, sx, sy, damping, xi, x, y, vx, vy, w, rad, fx, fy,
                    tq, c);
}

#if defined(__x86_64__)

__attribute__((target("avx2"))) inline __m256d gather(const double* __restrict a,
                                                      const std::uint32_t* q) {
  return _mm256_set_pd(a[q[3]], a[q[2]], a[q[1]], a[q[0]]);
}

/// Four contacts at a time: the same operations as contact_force lane by lane (AVX2 has
/// IEEE sqrt, division, products and sums; max(f, 0) and the Coulomb cap are selects that
/// give the scalar code's values, NaN and -0 included), then the sums into the disks one
/// contact after the other, in list order.
__attribute__((target("avx2"))) bool avx2_loop(std::uint32_t* __restrict touching,
                                               GRANFLOW_KERNEL_PARAMS) {
  const std::size_t n = find_touching(m, pi, pj, sx, sy, xi, x, y, rad, touching);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d kn = _mm256_set1_pd(c.kn), kt = _mm256_set1_pd(c.kt);
  const __m256d neg_kt = _mm256_set1_pd(-c.kt);
  const __m256d mu = _mm256_set1_pd(c.friction), guard = _mm256_set1_pd(c.guard);
  const __m256d ratio = _mm256_set1_pd(c.eta_t_ratio), dt = _mm256_set1_pd(c.spring_dt);
  const bool springy = c.kt > 0.0;
  __m256d deep = zero;
  std::size_t t = 0;
  alignas(32) double fcx[4], fcy[4], tqi[4], tqj[4], xi_out[4];
  for (; t + 4 <= n; t += 4) {
    const std::uint32_t ks[4] = {touching[t], touching[t + 1], touching[t + 2], touching[t + 3]};
    const std::uint32_t is[4] = {pi[ks[0]], pi[ks[1]], pi[ks[2]], pi[ks[3]]};
    const std::uint32_t js[4] = {pj[ks[0]], pj[ks[1]], pj[ks[2]], pj[ks[3]]};
    const __m256d dx = _mm256_add_pd(_mm256_sub_pd(gather(x, is), gather(x, js)), gather(sx, ks));
    const __m256d dy = _mm256_add_pd(_mm256_sub_pd(gather(y, is), gather(y, js)), gather(sy, ks));
    const __m256d ri = gather(rad, is), rj = gather(rad, js);
    const __m256d reach = _mm256_add_pd(ri, rj);
    const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d r = _mm256_sqrt_pd(r2);
    const __m256d nx = _mm256_div_pd(dx, r), ny = _mm256_div_pd(dy, r);
    const __m256d overlap = _mm256_sub_pd(reach, r);
    deep = _mm256_or_pd(deep, _mm256_cmp_pd(overlap, _mm256_mul_pd(guard, reach), _CMP_GT_OQ));
    const __m256d dvx = _mm256_sub_pd(gather(vx, is), gather(vx, js));
    const __m256d dvy = _mm256_sub_pd(gather(vy, is), gather(vy, js));
    const __m256d vn = _mm256_add_pd(_mm256_mul_pd(dvx, nx), _mm256_mul_pd(dvy, ny));
    const __m256d eta = gather(damping, ks);
    // normal_force: f = kn overlap - eta vn; f > 0 ? f : 0 (MAXPD gives its second
    // operand, +0, for f = -0 and for NaN, as the ternary does).
    const __m256d fn =
        _mm256_max_pd(_mm256_sub_pd(_mm256_mul_pd(kn, overlap), _mm256_mul_pd(eta, vn)), zero);
    // tangential_velocity with t = (-ny, nx).
    const __m256d tx = _mm256_xor_pd(ny, sign);
    const __m256d spin =
        _mm256_add_pd(_mm256_mul_pd(gather(w, is), ri), _mm256_mul_pd(gather(w, js), rj));
    const __m256d vt =
        _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(dvx, tx), _mm256_mul_pd(dvy, nx)), spin);
    // tangential_force.
    const __m256d eta_t = _mm256_mul_pd(ratio, eta);
    const __m256d spring = _mm256_add_pd(gather(xi, ks), _mm256_mul_pd(vt, dt));
    const __m256d damp_vt = _mm256_mul_pd(eta_t, vt);
    const __m256d f = _mm256_sub_pd(_mm256_mul_pd(neg_kt, spring), damp_vt);
    const __m256d limit = _mm256_mul_pd(mu, fn);
    const __m256d slide = _mm256_cmp_pd(_mm256_andnot_pd(sign, f), limit, _CMP_GT_OQ);
    const __m256d capped = _mm256_or_pd(_mm256_and_pd(f, sign), _mm256_andnot_pd(sign, limit));
    const __m256d ft = _mm256_blendv_pd(f, capped, slide);
    const __m256d xi_slide =
        springy ? _mm256_div_pd(_mm256_xor_pd(_mm256_add_pd(capped, damp_vt), sign), kt) : zero;
    _mm256_store_pd(xi_out, _mm256_blendv_pd(spring, xi_slide, slide));
    _mm256_store_pd(fcx, _mm256_sub_pd(_mm256_mul_pd(fn, nx), _mm256_mul_pd(ft, ny)));
    _mm256_store_pd(fcy, _mm256_add_pd(_mm256_mul_pd(fn, ny), _mm256_mul_pd(ft, nx)));
    // torque_on: -radius ft.
    _mm256_store_pd(tqi, _mm256_mul_pd(_mm256_xor_pd(ri, sign), ft));
    _mm256_store_pd(tqj, _mm256_mul_pd(_mm256_xor_pd(rj, sign), ft));
    for (int l = 0; l < 4; ++l) {
      xi[ks[l]] = xi_out[l];
      const Contact f4{fcx[l], fcy[l], tqi[l], tqj[l], 0.0, false, 0.0, 0.0, 0.0};
      GRANFLOW_ADD_CONTACT(f4, is[l], js[l], fx, fy, tq);
    }
  }
  const bool too_deep = _mm256_movemask_pd(deep) != 0;
  return split_tail(t, n, touching, m, pi, pj, sx, sy, damping, xi, x, y, vx, vy, w, rad, fx, fy,
                    tq, c) ||
         too_deep;
}

#endif

}  // namespace

bool pair_forces_scalar(const Pairs& p, const Disks& d, const Law& law) {
  return scalar_loop<false>(nullptr, GRANFLOW_KERNEL_ARGS);
}

bool pair_forces_recorded(const Pairs& p, const Disks& d, const Law& law,
                          std::vector<ContactRecord>& record) {
  return scalar_loop<true>(&record, GRANFLOW_KERNEL_ARGS);
}

bool pair_forces_split(const Pairs& p, const Disks& d, const Law& law, std::uint32_t* touching) {
  return split_loop(touching, GRANFLOW_KERNEL_ARGS);
}

#if defined(__x86_64__)

bool avx2_available() { return __builtin_cpu_supports("avx2"); }

bool pair_forces_avx2(const Pairs& p, const Disks& d, const Law& law, std::uint32_t* touching) {
  return avx2_loop(touching, GRANFLOW_KERNEL_ARGS);
}

#else

bool avx2_available() { return false; }

bool pair_forces_avx2(const Pairs& p, const Disks& d, const Law& law, std::uint32_t* touching) {
  return pair_forces_split(p, d, law, touching);
}

#endif

}  // namespace granflow::kernel
