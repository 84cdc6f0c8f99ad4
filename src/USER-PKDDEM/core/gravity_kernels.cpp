// pkddem: the gravity tree's interaction kernels (gravity_kernels.h). Each kernel takes one
// target at a time and vectorises over the interaction list.
#include "gravity_kernels.h"

#include "local_expansion.h"
#include "multipole.h"
#include "simd_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace pkddem {
namespace gravity {

void add_far_expansions(const FarCells &far, int order, const double *centre, double *full)
{
  double independent[kLocalTerms] = {};
  local_add_cells(far.size(), far.x.data(), far.y.data(), far.z.data(), far.coefficients.data(),
                  order, centre, independent);
  local_expand(independent, full);
}

namespace {

// Added to r^2 before 1/sqrt so a zero distance (self pair, padding) gives a finite value that
// a mask then discards; far below any physical r^2.
constexpr double kTiny = 1e-300;

// The kernels take one target at a time and vectorise over the interaction list, summing in
// vector lanes ("omp simd reduction", honoured through -fopenmp-simd without OpenMP).
#define PKDDEM_SIMD_SUM PKDDEM_PRAGMA(omp simd reduction(+ : sax, say, saz, spot))

// ---- particle-particle kernels: d = source - target ----

// 1/sqrt(r2) to double precision (relative error ~2e-14): a single-precision seed from r2
// times scale2 = scale^2 (a power of two that brings the tree's size to about 1, so float's
// range holds any separation above 1e-19 tree sizes), refined by one Newton step in double.
// Under half the cost of a double sqrt and divide. r2 = 0 (a self pair, masked by the
// caller) gives a finite value.
PKDDEM_INLINE double rsqrt_refined(double r2, double scale2, double scale)
{
  const float s = std::max(static_cast<float>(r2 * scale2), std::numeric_limits<float>::min());
  const double y = static_cast<double>(1.0f / std::sqrt(s)) * scale;
  return y * (1.5 - 0.5 * r2 * y * y);
}

PKDDEM_KERNEL void pp_newton(int nt, const double *tx, const double *ty, const double *tz,
                             const double *, double *ax, double *ay, double *az, double *pot,
                             int ns, const double *__restrict sx, const double *__restrict sy,
                             const double *__restrict sz, const double *__restrict sm,
                             const double *, double scale2, double scale)
{
  for (int i = 0; i < nt; i++) {
    const double X = tx[i], Y = ty[i], Z = tz[i];
    double sax = 0.0, say = 0.0, saz = 0.0, spot = 0.0;
    PKDDEM_SIMD_SUM
    for (int j = 0; j < ns; j++) {
      const double dx = sx[j] - X, dy = sy[j] - Y, dz = sz[j] - Z;
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double ir = rsqrt_refined(r2, scale2, scale);
      const double w = r2 > 0.0 ? sm[j] : 0.0;    // self pair: nothing
      const double mir = w * ir;
      const double mir3 = mir * ir * ir;
      sax += dx * mir3;
      say += dy * mir3;
      saz += dz * mir3;
      spot -= mir;
    }
    ax[i] += sax;
    ay[i] += say;
    az[i] += saz;
    pot[i] += spot;
  }
}

PKDDEM_KERNEL void pp_plummer(int nt, const double *tx, const double *ty, const double *tz,
                              const double *te, double *ax, double *ay, double *az, double *pot,
                              int ns, const double *__restrict sx, const double *__restrict sy,
                              const double *__restrict sz, const double *__restrict sm,
                              const double *__restrict se, double scale2, double scale)
{
  for (int i = 0; i < nt; i++) {
    const double X = tx[i], Y = ty[i], Z = tz[i], E = te[i];
    double sax = 0.0, say = 0.0, saz = 0.0, spot = 0.0;
    PKDDEM_SIMD_SUM
    for (int j = 0; j < ns; j++) {
      const double dx = sx[j] - X, dy = sy[j] - Y, dz = sz[j] - Z;
      const double h = 0.5 * (E + se[j]);
      const double s = dx * dx + dy * dy + dz * dz + h * h;
      const double is = rsqrt_refined(s, scale2, scale);
      const double w = s > 0.0 ? sm[j] : 0.0;    // unsoftened self pair: nothing
      const double mis = w * is;
      const double mis3 = mis * is * is;
      sax += dx * mis3;
      say += dy * mis3;
      saz += dz * mis3;
      spot -= mis;
    }
    ax[i] += sax;
    ay[i] += say;
    az[i] += saz;
    pot[i] += spot;
  }
}


// Hernquist & Katz 1989 (Monaghan) spline with h = eps_ij, u = r / h: Newtonian for u >= 2.
// For a pair at r^2 = r2 (ir = 1/r, ih = 1/h): the potential p and force factor f (a = f d) of
// a unit mass, and whether the pair counts (not an unsoftened self pair, whose f and p are
// infinite: selected away, not multiplied by 0). In double and in float (pp_float_body).
template <class Real>
PKDDEM_INLINE bool spline_terms(Real r2, Real ir, Real h, Real ih, Real &p, Real &f)
{
  const Real r = r2 * ir;
  const Real u = r * ih, u2 = u * u, u3 = u2 * u;
  const Real ih3 = ih * ih * ih, ir3 = ir * ir * ir;
  // 0 <= u < 1
  const Real p_in = ih * (Real(2.0 / 3.0) * u2 - Real(0.3) * u2 * u2 + Real(0.1) * u2 * u3 -
                          Real(1.4));
  const Real f_in = ih3 * (Real(4.0 / 3.0) - Real(1.2) * u2 + Real(0.5) * u3);
  // 1 <= u < 2, as Newtonian less the mass outside r, in w = 2 - u: the same polynomials as
  // the expansion in u, without its cancellation (terms ~40 times the result near u = 2,
  // which cost float 2e-6 there)
  const Real w = Real(2.0) - u, w4 = w * w * w * w;
  const Real q = Real(1.0) - Real(0.8) * w + w * w / Real(6.0);
  const Real p_mid = -ir + w4 * (q * ir - ih * (Real(0.5) - Real(0.2) * w));
  const Real f_mid = ir3 * (Real(1.0) - w4 * q);
  const bool newtonian = r2 >= Real(4.0) * h * h;
  const bool inner = u < Real(1.0);
  p = newtonian ? -ir : (inner ? p_in : p_mid);
  f = newtonian ? ir3 : (inner ? f_in : f_mid);
  return r2 > Real(0.0) || h > Real(0.0);
}

PKDDEM_KERNEL void pp_spline(int nt, const double *tx, const double *ty, const double *tz,
                             const double *te, double *ax, double *ay, double *az, double *pot,
                             int ns, const double *__restrict sx, const double *__restrict sy,
                             const double *__restrict sz, const double *__restrict sm,
                             const double *__restrict se, double, double)
{
  for (int i = 0; i < nt; i++) {
    const double X = tx[i], Y = ty[i], Z = tz[i], E = te[i];
    double sax = 0.0, say = 0.0, saz = 0.0, spot = 0.0;
    PKDDEM_SIMD_SUM
    for (int j = 0; j < ns; j++) {
      const double dx = sx[j] - X, dy = sy[j] - Y, dz = sz[j] - Z;
      const double h = 0.5 * (E + se[j]);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double ir = 1.0 / std::sqrt(r2 + kTiny);
      double p, f;
      const bool counted = spline_terms(r2, ir, h, 1.0 / (h + kTiny), p, f);
      const double wf = counted ? sm[j] * f : 0.0, wp = counted ? sm[j] * p : 0.0;
      sax += dx * wf;
      say += dy * wf;
      saz += dz * wf;
      spot += wp;
    }
    ax[i] += sax;
    ay[i] += say;
    az[i] += saz;
    pot[i] += spot;
  }
}

// ---- particle-cell kernel: r = target - centre; see multipole.h for the field ----

// Cells summed in single precision before the partial sums go to the double accumulators.
constexpr int kFloatChunk = 16;

template <int Order, bool SoftMonopole>
PKDDEM_INLINE void pc_body(int nt, FloatTargets &__restrict t, double *__restrict ax,
                           double *__restrict ay, double *__restrict az, double *__restrict pot,
                           int nc, const double *__restrict cx, const double *__restrict cy,
                           const double *__restrict cz, const float *const *__restrict field,
                           const double *centre, double sl, double acc_unit, double pot_unit)
{
  for (int i = 0; i < nt; i++) t.ax[i] = t.ay[i] = t.az[i] = t.pot[i] = 0.0f;
  for (int k = 0; k < nc; k++) {
    const float *__restrict F = field[k];
    const float Cx = static_cast<float>((cx[k] - centre[0]) * sl);
    const float Cy = static_cast<float>((cy[k] - centre[1]) * sl);
    const float Cz = static_cast<float>((cz[k] - centre[2]) * sl);
    const float M = F[0];
    // gradient coefficients of s_2, s_3, s_4 (see multipole.h)
    const float b4 = 2.0f * F[4], b5 = F[5], b6 = F[6], b7 = 2.0f * F[7], b8 = F[8],
                b9 = 2.0f * F[9];
    const float c10 = 3.0f * F[10], c11 = 2.0f * F[11], c12 = 2.0f * F[12], c13 = F[13],
                c14 = F[14], c15 = F[15], d11 = F[11], d13 = 2.0f * F[13], d16 = 3.0f * F[16],
                d17 = 2.0f * F[17], d18 = F[18], e12 = F[12], e15 = 2.0f * F[15], e17 = F[17],
                e18 = 2.0f * F[18], e19 = 3.0f * F[19];
    const float f20 = 4.0f * F[20], f21 = 3.0f * F[21], f22 = 3.0f * F[22], f23 = 2.0f * F[23],
                f24 = 2.0f * F[24], f25 = 2.0f * F[25], f26 = F[26], f27 = F[27], f28 = F[28],
                f29 = F[29];
    const float g21 = F[21], g23 = 2.0f * F[23], g24 = F[24], g26 = 3.0f * F[26],
                g27 = 2.0f * F[27], g28 = F[28], g30 = 4.0f * F[30], g31 = 3.0f * F[31],
                g32 = 2.0f * F[32], g33 = F[33];
    const float h22 = F[22], h24 = F[24], h25 = 2.0f * F[25], h27 = F[27], h28 = 2.0f * F[28],
                h29 = 3.0f * F[29], h31 = F[31], h32 = 2.0f * F[32], h33 = 3.0f * F[33],
                h34 = 4.0f * F[34];
    for (int ib = 0; ib < nt; ib += kLanes) {
      PKDDEM_PRAGMA(omp simd)
      for (int l = 0; l < kLanes; l++) {
        const int i = ib + l;
        const float x = t.x[i] - Cx, y = t.y[i] - Cy, z = t.z[i] - Cz;
        const float r2 = x * x + y * y + z * z;
        const float ir = 1.0f / std::sqrt(r2);
        const float ir2 = ir * ir;
        float phi, radial;    // monopole potential and coefficient of (x, y, z) in its force
        if constexpr (SoftMonopole) {
          const float is = 1.0f / std::sqrt(r2 + t.e[i] * t.e[i]);
          phi = M * is;
          radial = phi * is * is;
        } else {
          phi = M * ir;
          radial = phi * ir2;
        }
        float gx = 0.0f, gy = 0.0f, gz = 0.0f;
        if constexpr (Order >= 2) {
          // degree n contributes g_n / r^(2n+1) - (2n+1) s_n r / r^(2n+3), s_n = (r . g_n) / n;
          // summed by Horner's rule in 1/r^2 from d2 = 1/r^5
          float Gx = b4 * x + b5 * y + b6 * z;
          float Gy = b5 * x + b7 * y + b8 * z;
          float Gz = b6 * x + b8 * y + b9 * z;
          float S = 0.5f * (x * Gx + y * Gy + z * Gz), R = 5.0f * S;
          if constexpr (Order >= 3) {
            const float xx = x * x, xy = x * y, xz = x * z, yy = y * y, yz = y * z, zz = z * z;
            float Hx = c10 * xx + c11 * xy + c12 * xz + c13 * yy + c14 * yz + c15 * zz;
            float Hy = d11 * xx + d13 * xy + c14 * xz + d16 * yy + d17 * yz + d18 * zz;
            float Hz = e12 * xx + c14 * xy + e15 * xz + e17 * yy + e18 * yz + e19 * zz;
            float T = (1.0f / 3.0f) * (x * Hx + y * Hy + z * Hz), U = 7.0f * T;
            if constexpr (Order >= 4) {
              const float xxx = xx * x, xxy = xx * y, xxz = xx * z, xyy = xy * y, xyz = xy * z,
                          xzz = xz * z, yyy = yy * y, yyz = yy * z, yzz = yz * z, zzz = zz * z;
              const float Kx = f20 * xxx + f21 * xxy + f22 * xxz + f23 * xyy + f24 * xyz +
                  f25 * xzz + f26 * yyy + f27 * yyz + f28 * yzz + f29 * zzz;
              const float Ky = g21 * xxx + g23 * xxy + g24 * xxz + g26 * xyy + g27 * xyz +
                  g28 * xzz + g30 * yyy + g31 * yyz + g32 * yzz + g33 * zzz;
              const float Kz = h22 * xxx + h24 * xxy + h25 * xxz + h27 * xyy + h28 * xyz +
                  h29 * xzz + h31 * yyy + h32 * yyz + h33 * yzz + h34 * zzz;
              const float W = x * Kx + y * Ky + z * Kz;    // 4 s_4
              Hx += ir2 * Kx;
              Hy += ir2 * Ky;
              Hz += ir2 * Kz;
              T += ir2 * (0.25f * W);
              U += ir2 * (2.25f * W);
            }
            Gx += ir2 * Hx;
            Gy += ir2 * Hy;
            Gz += ir2 * Hz;
            S += ir2 * T;
            R += ir2 * U;
          }
          const float d2 = ir * ir2 * ir2;
          gx = d2 * Gx;
          gy = d2 * Gy;
          gz = d2 * Gz;
          phi += d2 * S;
          radial += d2 * ir2 * R;
        }
        t.ax[i] += gx - radial * x;
        t.ay[i] += gy - radial * y;
        t.az[i] += gz - radial * z;
        t.pot[i] -= phi;
      }
    }
    if ((k + 1) % kFloatChunk == 0 || k + 1 == nc) {
      for (int i = 0; i < nt; i++) {
        ax[i] += acc_unit * t.ax[i];
        ay[i] += acc_unit * t.ay[i];
        az[i] += acc_unit * t.az[i];
        pot[i] += pot_unit * t.pot[i];
        t.ax[i] = t.ay[i] = t.az[i] = t.pot[i] = 0.0f;
      }
    }
  }
}

#define PKDDEM_PC(NAME, ORDER, SOFT)                                                          \
  PKDDEM_KERNEL void NAME(int nt, FloatTargets &t, double *ax, double *ay, double *az,        \
                          double *pot, int nc, const double *cx, const double *cy,            \
                          const double *cz, const float *const *field, const double *centre,  \
                          double sl, double acc_unit, double pot_unit)                        \
  {                                                                                           \
    pc_body<ORDER, SOFT>(nt, t, ax, ay, az, pot, nc, cx, cy, cz, field, centre, sl, acc_unit, \
                         pot_unit);                                                           \
  }
PKDDEM_PC(pc_order1, 1, false)
PKDDEM_PC(pc_order2, 2, false)
PKDDEM_PC(pc_order3, 3, false)
PKDDEM_PC(pc_order4, 4, false)
PKDDEM_PC(pc_order1_soft, 1, true)
PKDDEM_PC(pc_order2_soft, 2, true)
PKDDEM_PC(pc_order3_soft, 3, true)
PKDDEM_PC(pc_order4_soft, 4, true)
#undef PKDDEM_PC

using PcKernel = void (*)(int, FloatTargets &, double *, double *, double *, double *, int,
                          const double *, const double *, const double *, const float *const *,
                          const double *, double, double, double);

PcKernel pc_kernel(int order, bool soft_monopole)
{
  static const PcKernel plain[] = {pc_order1, pc_order1, pc_order2, pc_order3, pc_order4};
  static const PcKernel soft[] = {pc_order1_soft, pc_order1_soft, pc_order2_soft,
                                  pc_order3_soft, pc_order4_soft};
  return soft_monopole ? soft[order] : plain[order];
}

// Targets first .. first + nt of t as float offsets from centre in units u.
void fill_float_targets(const Targets &t, int first, int nt, const double *centre,
                        const FloatUnits &u, FloatTargets &ft)
{
  for (int i = 0; i < nt; i++) {
    ft.x[i] = static_cast<float>((t.x[first + i] - centre[0]) * u.sl);
    ft.y[i] = static_cast<float>((t.y[first + i] - centre[1]) * u.sl);
    ft.z[i] = static_cast<float>((t.z[first + i] - centre[2]) * u.sl);
    ft.e[i] = static_cast<float>(t.eps[first + i] * u.sl);
  }
}

// ---- particle-particle kernel in single precision (theta > 0) ----
// As pkdgrav3 does: the p-list and the targets as float offsets from the group's centre (in
// the cell kernel's units), partial sums over kPpChunk sources in float, then double. A pair's
// separation then carries an absolute error of ~1e-7 of the distance to the centre, so its
// force a relative one of ~2e-7 (group size / separation): far below the tree error for all
// but the closest unsoftened pairs, and 3.5x faster than double on a Zen 2 core. theta = 0
// (exact summation) keeps the double kernels. The self pair of a softened particle is counted
// as in those (and removed by evaluate_group).
constexpr int kPpChunk = 128;

enum class FloatSoftening { none, plummer, spline };

template <FloatSoftening Soft>
PKDDEM_INLINE void pp_float_body(int nt, const FloatTargets &t, double *__restrict ax,
                                 double *__restrict ay, double *__restrict az,
                                 double *__restrict pot, int ns, const float *__restrict sx,
                                 const float *__restrict sy, const float *__restrict sz,
                                 const float *__restrict sm, const float *__restrict se,
                                 double acc_unit, double pot_unit)
{
  for (int i = 0; i < nt; i++) {
    const float X = t.x[i], Y = t.y[i], Z = t.z[i], E = t.e[i];
    double dax = 0.0, day = 0.0, daz = 0.0, dpot = 0.0;
    for (int first = 0; first < ns; first += kPpChunk) {
      const int end = std::min(ns, first + kPpChunk);
      float sax = 0.0f, say = 0.0f, saz = 0.0f, spot = 0.0f;
      PKDDEM_SIMD_SUM
      for (int j = first; j < end; j++) {
        const float dx = sx[j] - X, dy = sy[j] - Y, dz = sz[j] - Z;
        float r2 = dx * dx + dy * dy + dz * dz;
        if constexpr (Soft == FloatSoftening::spline) {
          const float h = 0.5f * (E + se[j]);
          const float ir = 1.0f / std::sqrt(std::max(r2, std::numeric_limits<float>::min()));
          float p, f;
          const float ih = 1.0f / std::max(h, std::numeric_limits<float>::min());
          const bool counted = spline_terms(r2, ir, h, ih, p, f);
          const float wf = counted ? sm[j] * f : 0.0f, wp = counted ? sm[j] * p : 0.0f;
          sax += dx * wf;
          say += dy * wf;
          saz += dz * wf;
          spot += wp;
        } else {
          if constexpr (Soft == FloatSoftening::plummer) {
            const float h = 0.5f * (E + se[j]);
            r2 += h * h;
          }
          const float ir = 1.0f / std::sqrt(std::max(r2, std::numeric_limits<float>::min()));
          const float w = r2 > 0.0f ? sm[j] : 0.0f;    // self pair: nothing
          const float mir = w * ir, mir3 = mir * ir * ir;
          sax += dx * mir3;
          say += dy * mir3;
          saz += dz * mir3;
          spot -= mir;
        }
      }
      dax += sax;
      day += say;
      daz += saz;
      dpot += spot;
    }
    ax[i] += acc_unit * dax;
    ay[i] += acc_unit * day;
    az[i] += acc_unit * daz;
    pot[i] += pot_unit * dpot;
  }
}

using PpFloatKernel = void (*)(int, const FloatTargets &, double *, double *, double *, double *,
                               int, const float *, const float *, const float *, const float *,
                               const float *, double, double);

#if PKDDEM_KERNEL_HAS_V3
__attribute__((target("avx2,fma"))) inline double sum_lanes(__m256 v)
{
  alignas(32) float lane[8];
  _mm256_store_ps(lane, v);
  double sum = 0.0;
  for (float l : lane) sum += l;
  return sum;
}

// pp_float_body for AVX2 + FMA: rsqrtps and one Newton step (relative error ~2e-7) instead
// of the compiler's square root and divide. ns must be a multiple of 8 (FloatSources pads).
template <bool Plummer>
__attribute__((target("avx2,fma"))) void pp_float_avx2(
    int nt, const FloatTargets &t, double *ax, double *ay, double *az, double *pot, int ns,
    const float *sx, const float *sy, const float *sz, const float *sm, const float *se,
    double acc_unit, double pot_unit)
{
  const __m256 half = _mm256_set1_ps(0.5f), three_halves = _mm256_set1_ps(1.5f),
               zero = _mm256_setzero_ps(),
               smallest = _mm256_set1_ps(std::numeric_limits<float>::min());
  for (int i = 0; i < nt; i++) {
    const __m256 X = _mm256_set1_ps(t.x[i]), Y = _mm256_set1_ps(t.y[i]),
                 Z = _mm256_set1_ps(t.z[i]), E = _mm256_set1_ps(t.e[i]);
    double dax = 0.0, day = 0.0, daz = 0.0, dpot = 0.0;
    for (int first = 0; first < ns; first += kPpChunk) {
      const int end = std::min(ns, first + kPpChunk);
      __m256 sax = zero, say = zero, saz = zero, spot = zero;
      for (int j = first; j < end; j += 8) {
        const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(sx + j), X);
        const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(sy + j), Y);
        const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(sz + j), Z);
        __m256 r2 = _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
        if (Plummer) {
          const __m256 h = _mm256_mul_ps(half, _mm256_add_ps(E, _mm256_loadu_ps(se + j)));
          r2 = _mm256_fmadd_ps(h, h, r2);
        }
        const __m256 r2_safe = _mm256_max_ps(r2, smallest);
        __m256 y = _mm256_rsqrt_ps(r2_safe);
        y = _mm256_mul_ps(y, _mm256_fnmadd_ps(_mm256_mul_ps(half, r2_safe), _mm256_mul_ps(y, y),
                                              three_halves));
        const __m256 w =
            _mm256_and_ps(_mm256_cmp_ps(r2, zero, _CMP_GT_OQ), _mm256_loadu_ps(sm + j));
        const __m256 mir = _mm256_mul_ps(w, y);
        const __m256 mir3 = _mm256_mul_ps(mir, _mm256_mul_ps(y, y));
        sax = _mm256_fmadd_ps(dx, mir3, sax);
        say = _mm256_fmadd_ps(dy, mir3, say);
        saz = _mm256_fmadd_ps(dz, mir3, saz);
        spot = _mm256_sub_ps(spot, mir);
      }
      dax += sum_lanes(sax);
      day += sum_lanes(say);
      daz += sum_lanes(saz);
      dpot += sum_lanes(spot);
    }
    ax[i] += acc_unit * dax;
    ay[i] += acc_unit * day;
    az[i] += acc_unit * daz;
    pot[i] += pot_unit * dpot;
  }
}
#endif

// The single-precision particle kernels. Without softening and with Plummer's, x86-64-v3 (AVX2
// without AVX-512) runs pp_float_avx2; the other instruction sets, and the spline in all, run
// pp_float_body as the compiler vectorises it.
#define PKDDEM_PP_FLOAT_ARGS                                                                   \
  int nt, const FloatTargets &t, double *ax, double *ay, double *az, double *pot, int ns,      \
      const float *sx, const float *sy, const float *sz, const float *sm, const float *se,     \
      double acc_unit, double pot_unit
#define PKDDEM_PP_FLOAT_CALL nt, t, ax, ay, az, pot, ns, sx, sy, sz, sm, se, acc_unit, pot_unit
#if PKDDEM_MULTIVERSION
#define PKDDEM_PP_FLOAT_VERSIONS(NAME, SOFT, PLUMMER)                                          \
  PKDDEM_KERNEL_VERSION("default")                                                           \
  void NAME(PKDDEM_PP_FLOAT_ARGS) { pp_float_body<SOFT>(PKDDEM_PP_FLOAT_CALL); }              \
  PKDDEM_KERNEL_VERSION("arch=x86-64-v4")                                                    \
  void NAME(PKDDEM_PP_FLOAT_ARGS) { pp_float_body<SOFT>(PKDDEM_PP_FLOAT_CALL); }              \
  PKDDEM_KERNEL_VERSION("arch=x86-64-v3")                                                    \
  void NAME(PKDDEM_PP_FLOAT_ARGS) { pp_float_avx2<PLUMMER>(PKDDEM_PP_FLOAT_CALL); }
#elif PKDDEM_KERNEL_HAS_V3    // (x86-64-v3 alone: simd_kernel.h)
#define PKDDEM_PP_FLOAT_VERSIONS(NAME, SOFT, PLUMMER)                                          \
  PKDDEM_KERNEL void NAME(PKDDEM_PP_FLOAT_ARGS) { pp_float_avx2<PLUMMER>(PKDDEM_PP_FLOAT_CALL); }
#else
#define PKDDEM_PP_FLOAT_VERSIONS(NAME, SOFT, PLUMMER)                                          \
  PKDDEM_KERNEL void NAME(PKDDEM_PP_FLOAT_ARGS) { pp_float_body<SOFT>(PKDDEM_PP_FLOAT_CALL); }
#endif
PKDDEM_PP_FLOAT_VERSIONS(pp_float_newton, FloatSoftening::none, false)
PKDDEM_PP_FLOAT_VERSIONS(pp_float_plummer, FloatSoftening::plummer, true)
PKDDEM_KERNEL void pp_float_spline(PKDDEM_PP_FLOAT_ARGS)
{
  pp_float_body<FloatSoftening::spline>(PKDDEM_PP_FLOAT_CALL);
}
#undef PKDDEM_PP_FLOAT_VERSIONS
#undef PKDDEM_PP_FLOAT_CALL
#undef PKDDEM_PP_FLOAT_ARGS

constexpr int kPpPad = 8;    // FloatSources pads the p-list to a multiple of this

}    // namespace

void run_pp(GravitySoftening softening, Targets &t, const Sources &s, double sl)
{
  if (s.size() == 0) return;
  auto *kernel = softening == GravitySoftening::none
      ? pp_newton
      : (softening == GravitySoftening::plummer ? pp_plummer : pp_spline);
  kernel(t.n, t.x.data(), t.y.data(), t.z.data(), t.eps.data(), t.ax.data(), t.ay.data(),
         t.az.data(), t.pot.data(), s.size(), s.x.data(), s.y.data(), s.z.data(), s.m.data(),
         s.eps.data(), sl * sl, sl);
}

// t.n targets, padded to t.padded (a multiple of kLanes, and so is kMaxTargets).
void run_pc(const GravityOptions &opt, Targets &t, FloatTargets &ft, const Cells &c,
            const double *centre, const FloatUnits &u)
{
  if (c.size() == 0) return;
  const int order = std::clamp(opt.order, 0, kMultipoleMaxOrder);
  const PcKernel kernel = pc_kernel(order, opt.softening == GravitySoftening::plummer);
  for (int first = 0; first < t.padded; first += kMaxTargets) {
    const int nt = std::min(kMaxTargets, t.padded - first);
    fill_float_targets(t, first, nt, centre, u, ft);
    kernel(nt, ft, t.ax.data() + first, t.ay.data() + first, t.az.data() + first,
           t.pot.data() + first, c.size(), c.x.data(), c.y.data(), c.z.data(),
           c.coefficients.data(), centre, u.sl, u.acc(), u.pot());
  }
}

void FloatSources::assign(const Sources &s, const double *centre, const FloatUnits &u)
{
  const int n = s.size();
  padded = (n + kPpPad - 1) / kPpPad * kPpPad;
  for (auto *v : {&x, &y, &z, &m, &e}) v->resize(padded);
  for (int j = 0; j < n; j++) {
    x[j] = static_cast<float>((s.x[j] - centre[0]) * u.sl);
    y[j] = static_cast<float>((s.y[j] - centre[1]) * u.sl);
    z[j] = static_cast<float>((s.z[j] - centre[2]) * u.sl);
    m[j] = static_cast<float>(s.m[j] * u.sm);
    e[j] = static_cast<float>(s.eps[j] * u.sl);
  }
  for (int j = n; j < padded; j++) {
    x[j] = y[j] = z[j] = 1e15f;    // r^2 ~ 1e30: finite in float
    m[j] = e[j] = 0.0f;
  }
}

void run_pp_float(GravitySoftening softening, Targets &t, FloatTargets &ft,
                  FloatSources &fs, const Sources &s, const double *centre, const FloatUnits &u)
{
  if (s.size() == 0) return;
  fs.assign(s, centre, u);
  // (assigned, not chosen by ?:, which cannot take the address of a multiversioned function)
  PpFloatKernel kernel = pp_float_newton;
  if (softening == GravitySoftening::plummer) kernel = pp_float_plummer;
  if (softening == GravitySoftening::spline) kernel = pp_float_spline;
  for (int first = 0; first < t.n; first += kMaxTargets) {
    const int nt = std::min(kMaxTargets, t.n - first);
    fill_float_targets(t, first, nt, centre, u, ft);
    kernel(nt, ft, t.ax.data() + first, t.ay.data() + first, t.az.data() + first,
           t.pot.data() + first, fs.padded, fs.x.data(), fs.y.data(), fs.z.data(), fs.m.data(),
           fs.e.data(), u.acc(), u.pot());
  }
}

// A cell's field (multipole_field) in the float kernel's units.
void float_field(const double *field, const FloatUnits &u, float *out)
{
  double f = u.sm;
  for (int n = 0; n <= kMultipoleMaxOrder; n++, f *= u.sl)
    for (int i = multipole_offset(n); i < multipole_offset(n + 1); i++)
      out[i] = static_cast<float>(field[i] * f);
}

}    // namespace gravity
}    // namespace pkddem
