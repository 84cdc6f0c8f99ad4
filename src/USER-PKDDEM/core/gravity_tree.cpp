#include "gravity_tree.h"

#include "gravity_ewald.h"
#include "local_expansion.h"
#include "multipole.h"
#include "simd_kernel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <string>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace pkddem {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Added to r^2 before 1/sqrt so a zero distance (self pair, padding) gives a finite value that
// a mask then discards; far below any physical r^2.
constexpr double kTiny = 1e-300;
// Spline kernel at r = 0: potential -(7/5) m / eps.
constexpr double kSplineSelf = 1.4;
// Targets per call of the float cell kernel (a group's, or a large leaf's in slices).
constexpr int kMaxTargets = 256;

double now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Targets {
  int n = 0, padded = 0;
  std::vector<double> x, y, z, eps, ax, ay, az, pot;
  void resize(int size)
  {
    for (auto *v : {&x, &y, &z, &eps, &ax, &ay, &az, &pot}) v->assign(size, 0.0);
  }
};

struct Sources {
  std::vector<double> x, y, z, m, eps;
  void clear()
  {
    for (auto *v : {&x, &y, &z, &m, &eps}) v->clear();
  }
  void add(double xs, double ys, double zs, double ms, double es)
  {
    x.push_back(xs);
    y.push_back(ys);
    z.push_back(zs);
    m.push_back(ms);
    eps.push_back(es);
  }
  // count consecutive particles, positions moved by (dx, dy, dz)
  void add_range(int count, const double *xs, const double *ys, const double *zs,
                 const double *ms, const double *es, double dx, double dy, double dz)
  {
    const size_t at = x.size();
    for (auto *v : {&x, &y, &z, &m, &eps}) v->resize(at + count);
    double *__restrict ox = x.data() + at, *__restrict oy = y.data() + at,
                       *__restrict oz = z.data() + at;
    for (int k = 0; k < count; k++) {
      ox[k] = xs[k] + dx;
      oy[k] = ys[k] + dy;
      oz[k] = zs[k] + dz;
    }
    std::memcpy(m.data() + at, ms, sizeof(double) * count);
    std::memcpy(eps.data() + at, es, sizeof(double) * count);
  }
  int size() const { return static_cast<int>(x.size()); }
};

// Cells of an interaction list: centres of mass and each one's coefficients (the float field
// of the cell kernel, or the folded moments of local_expansion.h).
template <class Coefficient>
struct CellList {
  std::vector<double> x, y, z;
  std::vector<const Coefficient *> coefficients;
  void clear()
  {
    x.clear();
    y.clear();
    z.clear();
    coefficients.clear();
  }
  void add(double cx, double cy, double cz, const Coefficient *c)
  {
    x.push_back(cx);
    y.push_back(cy);
    z.push_back(cz);
    coefficients.push_back(c);
  }
  int size() const { return static_cast<int>(x.size()); }
};
using Cells = CellList<float>;       // evaluated at each target
using FarCells = CellList<double>;   // through one local expansion for the targets

// full[0..kLocalSize) += the local expansion about centre of the far cells
void add_far_expansions(const FarCells &far, int order, const double *centre, double *full)
{
  double independent[kLocalTerms] = {};
  local_add_cells(far.size(), far.x.data(), far.y.data(), far.z.data(), far.coefficients.data(),
                  order, centre, independent);
  local_expand(independent, full);
}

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

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
// The single-precision particle kernel has a hand-written AVX2 + FMA path (pp_float_avx2).
#define PKDDEM_PP_AVX2 1
#endif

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

// A group's targets are padded to a multiple of kLanes (copies of its first target, whose
// results are dropped). The c-list kernel runs over the cells and, for each, over the targets
// in fixed blocks of kLanes, so one cell's coefficients (and the constant multiples of them
// that the gradients need) are loaded once per group and the target loop vectorises without
// a remainder.
constexpr int kLanes = 16;
// Cells summed in single precision before the partial sums go to the double accumulators.
constexpr int kFloatChunk = 16;

// Cell-particle terms are evaluated in single precision (twice the lanes of double), in
// scaled units: lengths times the tree's power of two sL ~ 1 / (tree size), masses times
// sM ~ 1 / (total mass), so float's range always suffices; offsets from the group's centre,
// so the separation keeps float's relative precision. The fields are stored that way
// (field_f_, 35 floats per cell). Measured: the float arithmetic changes forces by ~1e-7
// relative rms, far below the multipole truncation error (1e-6 .. 1e-2 for theta 0.3 .. 1).
struct FloatTargets {
  float x[kMaxTargets], y[kMaxTargets], z[kMaxTargets], e[kMaxTargets];
  float ax[kMaxTargets], ay[kMaxTargets], az[kMaxTargets], pot[kMaxTargets];
};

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

// Scales of the single-precision kernels (see FloatTargets).
struct FloatUnits {
  double sl = 1.0, sm = 1.0;    // powers of two: length and mass factors
  double acc() const { return sl * sl / sm; }
  double pot() const { return sl / sm; }
};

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

#define PKDDEM_PP_FLOAT(NAME, SOFT)                                                          \
  PKDDEM_KERNEL void NAME(int nt, const FloatTargets &t, double *ax, double *ay, double *az,  \
                          double *pot, int ns, const float *sx, const float *sy,              \
                          const float *sz, const float *sm, const float *se, double acc_unit, \
                          double pot_unit)                                                    \
  {                                                                                           \
    pp_float_body<SOFT>(nt, t, ax, ay, az, pot, ns, sx, sy, sz, sm, se, acc_unit, pot_unit);  \
  }
PKDDEM_PP_FLOAT(pp_float_newton, FloatSoftening::none)
PKDDEM_PP_FLOAT(pp_float_plummer, FloatSoftening::plummer)
PKDDEM_PP_FLOAT(pp_float_spline, FloatSoftening::spline)
#undef PKDDEM_PP_FLOAT

#ifdef PKDDEM_PP_AVX2
bool avx2_is_widest()
{
  static const bool widest = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
      !__builtin_cpu_supports("avx512f");
  return widest;
}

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

// The p-list in single precision for the float particle kernel, in the float units, as offsets
// from the group's centre, padded to a multiple of kPpPad with massless sources far away.
constexpr int kPpPad = 8;
struct FloatSources {
  std::vector<float> x, y, z, m, e;
  int padded = 0;
  void assign(const Sources &s, const double *centre, const FloatUnits &u)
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
};

void run_pp_float(GravitySoftening softening, Targets &t, FloatTargets &ft,
                  FloatSources &fs, const Sources &s, const double *centre, const FloatUnits &u)
{
  if (s.size() == 0) return;
  fs.assign(s, centre, u);
  const bool plummer = softening == GravitySoftening::plummer;
  PpFloatKernel kernel = plummer ? pp_float_plummer : pp_float_newton;
#ifdef PKDDEM_PP_AVX2
  if (avx2_is_widest()) kernel = plummer ? pp_float_avx2<true> : pp_float_avx2<false>;
#endif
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

// Accepted cells with at most this many particles go on the p-list: a particle interaction
// costs about a fifth of a hexadecapole cell's, and is exact.
int small_cell_limit(int order)
{
  static const int limit[] = {1, 1, 2, 3, 4};
  return limit[std::clamp(order, 0, kMultipoleMaxOrder)];
}

// The opening test, for the cell of a node (GravityTree::Node or an imported one) whose centre
// of mass is at cm, against the target box lo..hi: accepted when cm lies beyond the cell's
// opening radius from the box and, with softening, every pair lies beyond 2 eps_ij = eps_i +
// eps_j (the expansion then exactly Newtonian).
template <class CellNode>
PKDDEM_INLINE bool opens_far(const CellNode &cell, const double *cm, const double *lo,
                             const double *hi, bool softened, double target_eps_max)
{
  double d2 = 0.0;    // from the centre of mass to the nearest point of the target box
  for (int d = 0; d < 3; d++) {
    const double gap = std::max({lo[d] - cm[d], 0.0, cm[d] - hi[d]});
    d2 += gap * gap;
  }
  if (!(d2 > cell.r_open2)) return false;
  if (softened) {
    const double reach = cell.bmax + cell.eps_max + target_eps_max;
    if (d2 < reach * reach) return false;
  }
  return true;
}

// Walk groups: the targets of a cell of up to this many particles share one walk (and one
// p-list and c-list), its opening tests made against the cell's box. The walk and the list
// set-up are paid once per group; the lists get longer and the forces more accurate at a
// given theta. Measured on Plummer spheres of 1e5: at rms force error 1e-3 groups of 128 cost
// ~10% less than 64 and ~20% less than 32 (and than a walk per bucket).
constexpr int kGroup = 128;

// A walk group: the largest cells of at most kGroup particles, or a larger leaf.
template <class TreeNode>
bool is_walk_group(const TreeNode &nd)
{
  return nd.left < 0 || nd.count <= kGroup;
}

// An accepted cell acts through a local expansion when its centre of mass is more than
// kFarRatio / theta half-diagonals of the target cell's box from the box's centre: the
// expansion's relative error in that cell's force, at most ~2 (half-diagonal / distance)^4,
// then falls with theta like the multipoles' own. Measured on Plummer spheres of 1e4..1e6 at
// rms errors 1e-3 and 5e-5: 3 costs 5-10% less than 4, 2.5 and 6 more.
constexpr double kFarRatio = 3.0;

}    // namespace

// A walk group as the walk sees it: its box, largest softening, centre (the box's) and the
// squared distance from that centre beyond which an accepted cell goes on the far list.
struct GravityTree::WalkTarget {
  double lo[3], hi[3];
  double eps_max;
  double centre[3];
  double radius;    // half the box's diagonal
  double far2;
};

struct GravityTree::Check {
  int node;     // in this tree (shift >= 0) or in the imported forest (shift < 0)
  int shift;    // image shift of this tree's node
};

namespace {

// Whether a cell with centre of mass cm is beyond sqrt(far2) of a target cell's centre.
inline bool far_from(const double *centre, double far2, const double *cm)
{
  const double dx = cm[0] - centre[0], dy = cm[1] - centre[1], dz = cm[2] - centre[2];
  return dx * dx + dy * dy + dz * dz > far2;
}

// The opening test of a checklist entry for a target box lo..hi: the cell is used (accepted,
// or bare: an imported cell accepted for this rank's whole box), its particles are (a leaf, or
// a cell of a few), or it must be opened.
enum class Verdict { cell, particles, open };

template <class CellNode>
PKDDEM_INLINE Verdict judge(const CellNode &nd, const double *cm, const double *lo,
                            const double *hi, double target_eps_max, bool softened, int small,
                            bool leaf, bool bare)
{
  const bool accepted = opens_far(nd, cm, lo, hi, softened, target_eps_max);
  if ((accepted && nd.count > small) || bare) return Verdict::cell;
  if (accepted || leaf) return Verdict::particles;
  return Verdict::open;
}

}    // namespace

struct GravityTree::Lists {
  Sources particles;
  Cells cells;
  FarCells far;
  std::vector<Check> work;    // the checklist entries sift and walk have still to judge
  // an accepted cell with centre of mass (cx, cy, cz): far, or evaluated at each target
  void add_cell(const WalkTarget &target, double cx, double cy, double cz, const float *field,
                const double *folded)
  {
    const double cm[3] = {cx, cy, cz};
    if (far_from(target.centre, target.far2, cm))
      far.add(cx, cy, cz, folded);
    else
      cells.add(cx, cy, cz, field);
  }
};

GravityTree::GravityTree(const GravityOptions &options) : opt_(options)
{
  opt_.order = std::clamp(opt_.order, 0, kMultipoleMaxOrder);
  opt_.bucket = std::max(1, opt_.bucket);
  opt_.ewald_replicas = std::max(1, opt_.ewald_replicas);
}

Vec3 GravityTree::shift_vector(int s) const
{
  if (!opt_.periodic) return {0.0, 0.0, 0.0};
  // s over (-R..R)^3, x fastest; the middle one is the box itself
  const int R = opt_.ewald_replicas, side = 2 * R + 1;
  return {(s % side - R) * opt_.box_len.x, (s / side % side - R) * opt_.box_len.y,
          (s / (side * side) - R) * opt_.box_len.z};
}

namespace {
// what the partition moves: the position and where the rest is (32 bytes, not 48 with the
// mass and softening: the partition's swaps are most of the build)
struct BuildParticle {
  double x[3];
  int index;
};
}    // namespace

bool GravityTree::coincident_unsoftened(int &i, int &j) const
{
  auto same = [&](int a, int b) {
    return x_[a] == x_[b] && y_[a] == y_[b] && z_[a] == z_[b] && eps_[a] + eps_[b] == 0.0;
  };
  for (const Node &nd : nodes_) {
    if (nd.left >= 0) {
      // a cell split only by count (all its particles at one point): its halves' particles
      // coincide across them
      const bool point = nd.lo[0] == nd.hi[0] && nd.lo[1] == nd.hi[1] && nd.lo[2] == nd.hi[2];
      if (!point) continue;
      for (int b = nd.first + 1; b < nd.first + nd.count; b++)
        if (same(nd.first, b)) {
          i = perm_[nd.first];
          j = perm_[b];
          return true;
        }
      continue;
    }
    for (int a = nd.first; a < nd.first + nd.count; a++)
      for (int b = a + 1; b < nd.first + nd.count; b++)
        if (same(a, b)) {
          i = perm_[a];
          j = perm_[b];
          return true;
        }
  }
  return false;
}

void GravityTree::build(int n, const double *x, const double *m, const double *eps)
{
  const double start = now();
  n_ = n;
  std::vector<BuildParticle> p(n);
  for (int i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) p[i].x[d] = x[3 * i + d];
    if (opt_.periodic) {
      const double lo[3] = {opt_.box_lo.x, opt_.box_lo.y, opt_.box_lo.z};
      const double len[3] = {opt_.box_len.x, opt_.box_len.y, opt_.box_len.z};
      for (int d = 0; d < 3; d++) {
        double u = p[i].x[d] - lo[d];
        u -= len[d] * std::floor(u / len[d]);
        if (u >= len[d]) u = 0.0;    // round-off of a coordinate just below lo
        p[i].x[d] = lo[d] + u;
      }
    }
    p[i].index = i;
  }
  auto eps_of = [&](int i) {
    return opt_.softening == GravitySoftening::none ? 0.0 : (eps ? eps[i] : opt_.eps);
  };
  nodes_.clear();
  groups_.clear();
  moments_.clear();
  eps_max_ = 0.0;
  for (int i = 0; i < n; i++) eps_max_ = std::max(eps_max_, eps_of(i));

  // Top-down build over the particle array, partitioning it in place; a node's children are
  // built after it, and its moments once they are done.
  struct Pending {
    int node, first, count;
  };
  std::vector<Pending> todo;
  struct Bounds {
    double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    void add(const double *x)
    {
      for (int d = 0; d < 3; d++) {
        lo[d] = std::min(lo[d], x[d]);
        hi[d] = std::max(hi[d], x[d]);
      }
    }
  };
  auto bounds_of = [&](int first, int count) {
    Bounds b;
    for (int k = first; k < first + count; k++) b.add(p[k].x);
    return b;
  };
  auto make_node = [&](int first, int count, const Bounds &b) {
    Node nd{};
    for (int d = 0; d < 3; d++) {
      nd.lo[d] = b.lo[d];
      nd.hi[d] = b.hi[d];
    }
    nd.first = first;
    nd.count = count;
    nd.left = nd.right = -1;
    nodes_.push_back(nd);
    return static_cast<int>(nodes_.size()) - 1;
  };
  if (n > 0) todo.push_back({make_node(0, n, bounds_of(0, n)), 0, n});
  while (!todo.empty()) {
    const Pending job = todo.back();
    todo.pop_back();
    if (job.count <= opt_.bucket) continue;
    const Node &nd = nodes_[job.node];
    int axis = 0;
    for (int d = 1; d < 3; d++)
      if (nd.hi[d] - nd.lo[d] > nd.hi[axis] - nd.lo[axis]) axis = d;
    const double mid = 0.5 * (nd.lo[axis] + nd.hi[axis]);
    // partition in place (x[axis] < mid first), taking each side's bounds on the way, so
    // the children need no pass of their own
    Bounds lb, rb;
    BuildParticle *a = p.data() + job.first, *b = a + job.count;
    while (true) {
      while (a < b && a->x[axis] < mid) lb.add((a++)->x);
      while (a < b && !((b - 1)->x[axis] < mid)) rb.add((--b)->x);
      if (a >= b) break;
      std::swap(*a, *(b - 1));    // now *a belongs left, *(b - 1) right
      lb.add((a++)->x);
      rb.add((--b)->x);
    }
    int left_count = static_cast<int>(a - (p.data() + job.first));
    if (left_count == 0 || left_count == job.count) {    // coincident
      left_count = job.count / 2;
      lb = bounds_of(job.first, left_count);
      rb = bounds_of(job.first + left_count, job.count - left_count);
    }
    const int left = make_node(job.first, left_count, lb);
    const int right = make_node(job.first + left_count, job.count - left_count, rb);
    nodes_[job.node].left = left;
    nodes_[job.node].right = right;
    todo.push_back({right, job.first + left_count, job.count - left_count});
    todo.push_back({left, job.first, left_count});
  }

  perm_.resize(n);
  for (auto *v : {&x_, &y_, &z_, &m_, &eps_}) v->resize(n);
  for (int k = 0; k < n; k++) {
    const int i = p[k].index;
    perm_[k] = i;
    x_[k] = p[k].x[0];
    y_[k] = p[k].x[1];
    z_[k] = p[k].x[2];
    m_[k] = m[i];
    eps_[k] = eps_of(i);
  }
  // units of the float cell-particle kernel: powers of two near 1 / (tree size), 1 / (mass)
  float_sl_ = float_sm_ = 1.0;
  if (n > 0) {
    const Node &root = nodes_[0];
    double size = 0.0, mass = 0.0;
    for (int d = 0; d < 3; d++) size = std::max(size, root.hi[d] - root.lo[d]);
    if (opt_.periodic) size = std::max({size, opt_.box_len.x, opt_.box_len.y, opt_.box_len.z});
    for (int k = 0; k < n; k++) mass += std::fabs(m_[k]);
    if (size > 0.0 && std::isfinite(size)) float_sl_ = std::ldexp(1.0, -std::ilogb(size));
    if (mass > 0.0 && std::isfinite(mass)) float_sm_ = std::ldexp(1.0, -std::ilogb(mass));
  }
  moments_.assign(nodes_.size() * kMultipoleSize, 0.0);
  field_.assign(nodes_.size() * kMultipoleSize, 0.0);
  field_f_.assign(nodes_.size() * kMultipoleSize, 0.0f);
  local_moments_.assign(nodes_.size() * kLocalTerms, 0.0);
  // children have larger indices than their parent: finish in reverse
  for (int i = static_cast<int>(nodes_.size()) - 1; i >= 0; i--) finish_node(i);
  // walk groups: the largest cells of at most kGroup particles (or leaves, if larger)
  if (!nodes_.empty()) {
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const Node &nd = nodes_[i];
      if (is_walk_group(nd)) {
        groups_.push_back(i);
      } else {
        stack.push_back(nd.right);
        stack.push_back(nd.left);
      }
    }
  }
  build_seconds_ = now() - start;
}

void GravityTree::finish_node(int index)
{
  Node &nd = nodes_[index];
  double *mom = &moments_[index * kMultipoleSize];
  const int order = opt_.order;
  double mass = 0.0, c[3] = {0.0, 0.0, 0.0};
  nd.eps_max = 0.0;
  if (nd.left < 0) {
    for (int k = nd.first; k < nd.first + nd.count; k++) {
      mass += m_[k];
      c[0] += m_[k] * x_[k];
      c[1] += m_[k] * y_[k];
      c[2] += m_[k] * z_[k];
      nd.eps_max = std::max(nd.eps_max, eps_[k]);
    }
  } else {
    for (int child : {nd.left, nd.right}) {
      const Node &ch = nodes_[child];
      const double mc = moments_[child * kMultipoleSize];
      mass += mc;
      for (int d = 0; d < 3; d++) c[d] += mc * ch.cm[d];
      nd.eps_max = std::max(nd.eps_max, ch.eps_max);
    }
  }
  for (int d = 0; d < 3; d++)
    nd.cm[d] = mass > 0.0 ? c[d] / mass : 0.5 * (nd.lo[d] + nd.hi[d]);
  // keep the centre inside the box against round-off
  for (int d = 0; d < 3; d++) nd.cm[d] = std::clamp(nd.cm[d], nd.lo[d], nd.hi[d]);
  const Vec3 cm = Vec3::load(nd.cm);
  double corner2 = 0.0;    // farthest corner of the box from cm
  for (int d = 0; d < 3; d++) {
    const double e = std::max(nd.cm[d] - nd.lo[d], nd.hi[d] - nd.cm[d]);
    corner2 += e * e;
  }
  if (nd.left < 0) {
    double b2 = 0.0;
    for (int k = nd.first; k < nd.first + nd.count; k++) {
      const Vec3 dk = Vec3{x_[k], y_[k], z_[k]} - cm;
      multipole_add_point(mom, order, dk, m_[k]);
      b2 = std::max(b2, norm2(dk));
    }
    nd.bmax = std::sqrt(b2);
  } else {
    double b = 0.0;
    for (int child : {nd.left, nd.right}) {
      const Node &ch = nodes_[child];
      const Vec3 shift = Vec3::load(ch.cm) - cm;
      multipole_shift_add(&moments_[child * kMultipoleSize], order, shift, mom);
      b = std::max(b, norm(shift) + ch.bmax);
    }
    nd.bmax = std::min(b, std::sqrt(corner2));
  }
  if (opt_.theta > 0.0) {
    const double r_open = 2.0 / std::sqrt(3.0) * nd.bmax / opt_.theta;
    nd.r_open2 = r_open * r_open;
  } else {
    nd.r_open2 = kInf;
  }
  multipole_field(mom, order, &field_[index * kMultipoleSize]);
  local_moments(mom, order, &local_moments_[index * kLocalTerms]);
  float_field(&field_[index * kMultipoleSize], {float_sl_, float_sm_},
              &field_f_[index * kMultipoleSize]);
}

bool GravityTree::accepts(const Node &cell, const Vec3 &shift, const double *lo, const double *hi,
                          double target_eps_max, bool &as_particles) const
{
  const double c[3] = {cell.cm[0] + shift.x, cell.cm[1] + shift.y, cell.cm[2] + shift.z};
  if (!opens_far(cell, c, lo, hi, opt_.softening != GravitySoftening::none, target_eps_max))
    return false;
  as_particles = cell.count <= small_cell_limit(opt_.order);
  return true;
}

// The imported trees of evaluate, flattened into one forest with the fields of its cells in
// this tree's float units.
struct GravityTree::Imported {
  struct Node {
    double cm[3];
    double bmax, r_open2, eps_max;
    int count, child, first;    // child, first: -1 for none
  };
  std::vector<Node> nodes;
  std::vector<int> roots;
  std::vector<float> field_f;    // 35 per node (zero for nodes never used as cells)
  std::vector<double> local_moments;    // kLocalTerms per node, likewise
  Sources particles;
};

// The state of one evaluate: the imported forest, the lists, the targets, the checklists of
// the descent (one per depth; a deque, so deeper levels do not move shallower ones) and the
// counts.
struct GravityTree::Descent {
  Descent(const Imported &imported, double *acc_out, double *pot_out, const FloatUnits &u,
          bool use_local, double ratio2)
      : in(imported), acc(acc_out), pot(pot_out), units(u), local_far(use_local),
        far_ratio2(ratio2)
  {
  }
  const Imported &in;
  double *acc, *pot;
  FloatUnits units;
  bool local_far;
  double far_ratio2;
  std::vector<Vec3> shifts;
  Lists lists;
  Targets t;
  FloatTargets ft;
  FloatSources float_particles;
  std::deque<std::vector<Check>> kept;
  double pp = 0.0, pc = 0.0, far = 0.0;
};

GravityTree::WalkTarget GravityTree::walk_target(const Node &nd, const Descent &d) const
{
  WalkTarget target;
  double half_diagonal2 = 0.0;
  for (int k = 0; k < 3; k++) {
    target.lo[k] = nd.lo[k];
    target.hi[k] = nd.hi[k];
    target.centre[k] = 0.5 * (nd.lo[k] + nd.hi[k]);
    half_diagonal2 += 0.25 * (nd.hi[k] - nd.lo[k]) * (nd.hi[k] - nd.lo[k]);
  }
  target.radius = std::sqrt(half_diagonal2);
  target.eps_max = nd.eps_max;
  target.far2 = d.local_far ? half_diagonal2 * d.far_ratio2 : kInf;
  return target;
}

// A checklist entry judged for a target: the verdict, the node's centre of mass (image shift
// included), B_max, coefficients and children (when it is to be opened).
struct GravityTree::Judged {
  Verdict verdict;
  double cm[3];
  double bmax;
  const float *field;
  const double *folded;
  Check children[2];
};

PKDDEM_INLINE GravityTree::Judged GravityTree::judge_entry(const Check &e,
                                                           const WalkTarget &target,
                                                           const Descent &d) const
{
  const bool softened = opt_.softening != GravitySoftening::none;
  const int small = small_cell_limit(opt_.order);
  Judged j;
  if (e.shift >= 0) {
    const Node &nd = nodes_[e.node];
    const Vec3 &S = d.shifts[e.shift];
    j.cm[0] = nd.cm[0] + S.x;
    j.cm[1] = nd.cm[1] + S.y;
    j.cm[2] = nd.cm[2] + S.z;
    j.bmax = nd.bmax;
    j.verdict = judge(nd, j.cm, target.lo, target.hi, target.eps_max, softened, small,
                      nd.left < 0, false);
    j.field = &field_f_[size_t(e.node) * kMultipoleSize];
    j.folded = &local_moments_[size_t(e.node) * kLocalTerms];
    j.children[0] = {nd.left, e.shift};
    j.children[1] = {nd.right, e.shift};
  } else {
    const Imported::Node &nd = d.in.nodes[e.node];
    const bool bare = nd.child < 0 && nd.first < 0;
    for (int k = 0; k < 3; k++) j.cm[k] = nd.cm[k];
    j.bmax = nd.bmax;
    j.verdict = judge(nd, nd.cm, target.lo, target.hi, target.eps_max, softened, small,
                      nd.child < 0, bare);
    if (j.verdict == Verdict::particles && nd.first < 0) j.verdict = Verdict::cell;    // a bad link
    j.field = &d.in.field_f[size_t(e.node) * kMultipoleSize];
    j.folded = &d.in.local_moments[size_t(e.node) * kLocalTerms];
    j.children[0] = {nd.child, -1};
    j.children[1] = {nd.child + 1, -1};
  }
  return j;
}

void GravityTree::sift(const WalkTarget &target, const std::vector<Check> &list,
                       std::vector<Check> &kept, Descent &d) const
{
  std::vector<Check> &work = d.lists.work;
  work.assign(list.rbegin(), list.rend());
  kept.clear();
  d.lists.far.clear();
  while (!work.empty()) {
    const Check e = work.back();
    work.pop_back();
    const Judged j = judge_entry(e, target, d);
    if (j.verdict == Verdict::cell && far_from(target.centre, target.far2, j.cm)) {
      d.lists.far.add(j.cm[0], j.cm[1], j.cm[2], j.folded);
    } else if (j.verdict == Verdict::open && j.bmax > target.radius) {    // the larger one opens
      work.push_back(j.children[1]);
      work.push_back(j.children[0]);
    } else {
      kept.push_back(e);
    }
  }
}

void GravityTree::walk(const WalkTarget &target, const std::vector<Check> &list, Descent &d) const
{
  Lists &lists = d.lists;
  std::vector<Check> &work = lists.work;
  work.assign(list.rbegin(), list.rend());
  while (!work.empty()) {
    const Check e = work.back();
    work.pop_back();
    const Judged j = judge_entry(e, target, d);
    switch (j.verdict) {
      case Verdict::cell:
        lists.add_cell(target, j.cm[0], j.cm[1], j.cm[2], j.field, j.folded);
        break;
      case Verdict::open:
        work.push_back(j.children[1]);
        work.push_back(j.children[0]);
        break;
      case Verdict::particles:
        if (e.shift >= 0) {
          const Node &nd = nodes_[e.node];
          const Vec3 &S = d.shifts[e.shift];
          const int k = nd.first;
          lists.particles.add_range(nd.count, &x_[k], &y_[k], &z_[k], &m_[k], &eps_[k], S.x, S.y,
                                    S.z);
        } else {
          const Imported::Node &nd = d.in.nodes[e.node];
          const Sources &p = d.in.particles;
          for (int k = nd.first; k < nd.first + nd.count; k++)
            lists.particles.add(p.x[k], p.y[k], p.z[k], p.m[k], p.eps[k]);
        }
        break;
    }
  }
}

void GravityTree::descend(int index, const double *parent_local, const double *parent_centre,
                          const std::vector<Check> &list, size_t depth, Descent &d) const
{
  const Node &nd = nodes_[index];
  const WalkTarget target = walk_target(nd, d);
  double local[kLocalSize] = {};
  bool has_local = false;
  if (parent_local) {
    const double shift[3] = {target.centre[0] - parent_centre[0],
                             target.centre[1] - parent_centre[1],
                             target.centre[2] - parent_centre[2]};
    local_shift(parent_local, shift, local);
    has_local = true;
  }
  if (is_walk_group(nd)) {
    evaluate_group(nd, target, list, has_local ? local : nullptr, d);
    return;
  }
  if (d.kept.size() <= depth) d.kept.resize(depth + 1);
  std::vector<Check> &kept = d.kept[depth];
  sift(target, list, kept, d);
  if (d.lists.far.size() > 0) {
    add_far_expansions(d.lists.far, opt_.order, target.centre, local);
    has_local = true;
    d.pc += double(nd.count) * d.lists.far.size();
    d.far += double(nd.count) * d.lists.far.size();
  }
  descend(nd.left, has_local ? local : nullptr, target.centre, kept, depth + 1, d);
  descend(nd.right, has_local ? local : nullptr, target.centre, kept, depth + 1, d);
}

void GravityTree::evaluate_group(const Node &nd, const WalkTarget &target,
                                 const std::vector<Check> &list, double *local, Descent &d) const
{
  Targets &t = d.t;
  Lists &lists = d.lists;
  t.n = nd.count;
  t.padded = (t.n + kLanes - 1) / kLanes * kLanes;
  for (int i = 0; i < t.padded; i++) {
    const int k = nd.first + (i < t.n ? i : 0);
    t.x[i] = x_[k];
    t.y[i] = y_[k];
    t.z[i] = z_[k];
    t.eps[i] = eps_[k];
    t.ax[i] = t.ay[i] = t.az[i] = t.pot[i] = 0.0;
  }
  lists.particles.clear();
  lists.cells.clear();
  lists.far.clear();
  walk(target, list, d);
  if (opt_.theta > 0.0)
    run_pp_float(opt_.softening, t, d.ft, d.float_particles, lists.particles, target.centre,
                 d.units);
  else
    run_pp(opt_.softening, t, lists.particles, float_sl_);
  run_pc(opt_, t, d.ft, lists.cells, target.centre, d.units);
  double full[kLocalSize] = {};
  if (local) std::memcpy(full, local, sizeof full);
  if (lists.far.size() > 0) {
    add_far_expansions(lists.far, opt_.order, target.centre, full);
  }
  if (local || lists.far.size() > 0)
    local_evaluate(full, target.centre, t.n, t.x.data(), t.y.data(), t.z.data(), t.ax.data(),
                   t.ay.data(), t.az.data(), t.pot.data());
  d.pp += double(nd.count) * lists.particles.size();
  d.pc += double(nd.count) * (lists.cells.size() + lists.far.size());
  d.far += double(nd.count) * lists.far.size();
  for (int i = 0; i < nd.count; i++) {
    const int k = nd.first + i;
    double self = 0.0;    // the kernels' r = 0 self pair of a softened particle
    if (eps_[k] > 0.0) {
      if (opt_.softening == GravitySoftening::spline) self = -kSplineSelf * m_[k] / eps_[k];
      if (opt_.softening == GravitySoftening::plummer) self = -m_[k] / eps_[k];
    }
    const int out = perm_[k];
    if (d.acc) {
      d.acc[3 * out] += opt_.G * t.ax[i];
      d.acc[3 * out + 1] += opt_.G * t.ay[i];
      d.acc[3 * out + 2] += opt_.G * t.az[i];
    }
    if (d.pot) d.pot[out] += opt_.G * (t.pot[i] - self);
  }
}

void GravityTree::export_shifted(const Vec3 &lo, const Vec3 &hi, double target_eps_max,
                                 const Vec3 &shift, GravityExport &out) const
{
  const double blo[3] = {lo.x, lo.y, lo.z}, bhi[3] = {hi.x, hi.y, hi.z};
  const int small = small_cell_limit(opt_.order);
  struct Job {
    int node;      // in this tree
    size_t rec;    // in out.nodes
  };
  std::vector<Job> stack{{0, out.nodes.size()}};
  out.roots.push_back(static_cast<int>(out.nodes.size()));
  out.nodes.emplace_back();
  while (!stack.empty()) {
    const Job job = stack.back();
    stack.pop_back();
    const Node &nd = nodes_[job.node];
    GravityNodeRecord rec{};
    rec.cell.center[0] = nd.cm[0] + shift.x;
    rec.cell.center[1] = nd.cm[1] + shift.y;
    rec.cell.center[2] = nd.cm[2] + shift.z;
    rec.cell.radius = nd.bmax;
    rec.eps_max = nd.eps_max;
    rec.count = nd.count;
    rec.child = rec.first = -1.0;
    bool as_particles = false;
    if (nd.count > small)    // smaller ones only ever go on the p-list
      std::memcpy(rec.cell.moments, &moments_[job.node * kMultipoleSize], sizeof rec.cell.moments);
    if (accepts(nd, shift, blo, bhi, target_eps_max, as_particles) && !as_particles) {
      // accepted by every point of the box: a childless cell
    } else if (nd.left < 0 || nd.count <= small) {
      rec.first = static_cast<double>(out.particles.size());
      for (int k = nd.first; k < nd.first + nd.count; k++)
        out.particles.push_back({{x_[k] + shift.x, y_[k] + shift.y, z_[k] + shift.z}, m_[k],
                                 eps_[k]});
    } else {
      const size_t child = out.nodes.size();
      rec.child = static_cast<double>(child);
      out.nodes.resize(child + 2);
      stack.push_back({nd.right, child + 1});
      stack.push_back({nd.left, child});
    }
    out.nodes[job.rec] = rec;
  }
}

void GravityTree::export_for(const Vec3 &lo, const Vec3 &hi, GravityExport &out) const
{
  export_for(lo, hi, out, opt_.softening == GravitySoftening::none ? 0.0 : std::max(eps_max_, opt_.eps));
}

void GravityTree::export_for(const Vec3 &lo, const Vec3 &hi, GravityExport &out,
                             double target_eps_max) const
{
  if (nodes_.empty()) return;
  for (int s = 0; s < shift_count(); s++)
    export_shifted(lo, hi, target_eps_max, shift_vector(s), out);
}

GravityCellRecord GravityTree::total_moments(const Vec3 &center) const
{
  GravityCellRecord rec{};
  center.store(rec.center);
  double r2 = 0.0;
  for (int k = 0; k < n_; k++) {
    const Vec3 d = Vec3{x_[k], y_[k], z_[k]} - center;
    multipole_add_point(rec.moments, kMultipoleMaxOrder, d, m_[k]);
    r2 = std::max(r2, norm2(d));
  }
  rec.radius = std::sqrt(r2);
  return rec;
}

void GravityTree::evaluate(const std::vector<const GravityExport *> &imported,
                           const GravityCellRecord *global_moments, double *acc, double *pot,
                           GravityStats *stats) const
{
  const double start = now();
  // Imported trees: one forest, walked per group like this tree. Links are checked (children
  // after their parent, particles in range); a node with a bad link is used as a cell.
  Imported in;
  const FloatUnits units{float_sl_, float_sm_};
  {
    const int small = small_cell_limit(opt_.order);
    size_t total = 0;
    for (const GravityExport *e : imported)
      if (e) total += e->nodes.size();
    in.nodes.reserve(total);
    in.field_f.assign(total * kMultipoleSize, 0.0f);
    in.local_moments.assign(total * kLocalTerms, 0.0);
    double field[kMultipoleSize];
    for (const GravityExport *e : imported) {
      if (!e) continue;
      const long long base = static_cast<long long>(in.nodes.size());
      const long long pbase = in.particles.size();
      const long long nn = static_cast<long long>(e->nodes.size());
      const long long np = static_cast<long long>(e->particles.size());
      for (const auto &q : e->particles) in.particles.add(q.x[0], q.x[1], q.x[2], q.m, q.eps);
      for (int r : e->roots)
        if (r >= 0 && r < nn) in.roots.push_back(static_cast<int>(base + r));
      for (long long i = 0; i < nn; i++) {
        const GravityNodeRecord &rec = e->nodes[i];
        Imported::Node nd{};
        for (int d = 0; d < 3; d++) nd.cm[d] = rec.cell.center[d];
        nd.bmax = rec.cell.radius;
        nd.eps_max = rec.eps_max;
        nd.count = static_cast<int>(rec.count);
        if (opt_.theta > 0.0) {
          const double r_open = 2.0 / std::sqrt(3.0) * nd.bmax / opt_.theta;    // as finish_node
          nd.r_open2 = r_open * r_open;
        } else {
          nd.r_open2 = kInf;
        }
        const long long child = static_cast<long long>(rec.child);
        const long long first = static_cast<long long>(rec.first);
        nd.child = rec.child >= 0.0 && child > i && child + 1 < nn ? static_cast<int>(base + child) : -1;
        nd.first = rec.first >= 0.0 && nd.count >= 0 && first + nd.count <= np
            ? static_cast<int>(pbase + first)
            : -1;
        if (nd.first < 0 || nd.count > small) {    // may be used as a cell
          multipole_field(rec.cell.moments, opt_.order, field);
          float_field(field, units, &in.field_f[(base + i) * kMultipoleSize]);
          local_moments(rec.cell.moments, opt_.order, &in.local_moments[(base + i) * kLocalTerms]);
        }
        in.nodes.push_back(nd);
      }
    }
  }

  // Far cells act through local expansions, but not with Plummer softening (its accepted
  // cells keep a softened monopole).
  const double far_ratio = kFarRatio / std::max(opt_.theta, 1e-300);
  Descent d(in, acc, pot, units, opt_.theta > 0.0 && opt_.softening != GravitySoftening::plummer,
            far_ratio * far_ratio);
  int max_group = 0;
  for (int g : groups_) max_group = std::max(max_group, nodes_[g].count);
  d.t.resize((max_group + kLanes - 1) / kLanes * kLanes);
  for (int s = 0; s < shift_count(); s++) d.shifts.push_back(shift_vector(s));
  if (!nodes_.empty()) {
    // the root's checklist: this tree under every image shift, and the imported roots
    std::vector<Check> roots;
    for (int s = 0; s < shift_count(); s++) roots.push_back({0, s});
    for (int r : in.roots) roots.push_back({r, -1});
    descend(0, nullptr, nullptr, roots, 0, d);
  }

  if (opt_.periodic && n_ > 0) {
    const Vec3 centre = opt_.box_lo + 0.5 * opt_.box_len;
    const GravityCellRecord own = global_moments ? GravityCellRecord{} : total_moments(centre);
    const EwaldCorrection ewald(opt_, global_moments ? *global_moments : own);
    for (int k = 0; k < n_; k++) {
      double p = 0.0;
      Vec3 a{};
      ewald.add({x_[k], y_[k], z_[k]}, p, a);
      const int out = perm_[k];
      if (acc) {
        acc[3 * out] += a.x;
        acc[3 * out + 1] += a.y;
        acc[3 * out + 2] += a.z;
      }
      if (pot) pot[out] += p;
    }
  }
  if (stats) {
    stats->pp += d.pp;
    stats->pc += d.pc;
    stats->far += d.far;
    stats->build_seconds += build_seconds_;
    stats->walk_seconds += now() - start;
  }
}

void gravity_direct_sum(const GravityOptions &options, int n, const double *x, const double *m,
                        const double *eps, double *acc, double *pot)
{
  // Plain pairwise loop, written independently of the tree's kernels.
  for (int i = 0; i < n; i++) {
    const Vec3 xi = Vec3::load(x + 3 * i);
    const double ei = options.softening == GravitySoftening::none ? 0.0 : (eps ? eps[i] : options.eps);
    Vec3 a{};
    double p = 0.0;
    for (int j = 0; j < n; j++) {
      if (j == i) continue;
      const double ej = options.softening == GravitySoftening::none ? 0.0 : (eps ? eps[j] : options.eps);
      const Vec3 d = Vec3::load(x + 3 * j) - xi;
      const double r = norm(d);
      const double h = 0.5 * (ei + ej);
      double phi, f;    // potential and force factor per unit G m_j: a = f d
      if (options.softening == GravitySoftening::plummer) {
        const double s = std::sqrt(r * r + h * h);
        phi = -1.0 / s;
        f = 1.0 / (s * s * s);
      } else if (options.softening == GravitySoftening::spline && r < 2.0 * h) {
        const double u = r / h;
        if (u < 1.0) {
          phi = (2.0 / 3.0 * std::pow(u, 2) - 3.0 / 10.0 * std::pow(u, 4) +
                 1.0 / 10.0 * std::pow(u, 5) - 7.0 / 5.0) / h;
          f = (4.0 / 3.0 - 6.0 / 5.0 * u * u + 0.5 * u * u * u) / (h * h * h);
        } else {
          phi = (4.0 / 3.0 * u * u - u * u * u + 3.0 / 10.0 * std::pow(u, 4) -
                 1.0 / 30.0 * std::pow(u, 5) - 8.0 / 5.0 + 1.0 / (15.0 * u)) / h;
          f = (-1.0 / 15.0 + 8.0 / 3.0 * std::pow(u, 3) - 3.0 * std::pow(u, 4) +
               6.0 / 5.0 * std::pow(u, 5) - 1.0 / 6.0 * std::pow(u, 6)) / (r * r * r);
        }
      } else {
        if (r == 0.0) continue;    // coincident unsoftened pair: no finite answer
        phi = -1.0 / r;
        f = 1.0 / (r * r * r);
      }
      a += (options.G * m[j] * f) * d;
      p += options.G * m[j] * phi;
    }
    if (acc) {
      acc[3 * i] += a.x;
      acc[3 * i + 1] += a.y;
      acc[3 * i + 2] += a.z;
    }
    if (pot) pot[i] += p;
  }
}

std::string gravity_export_size_problem(std::size_t values, int to_rank, std::size_t nodes,
                                        std::size_t particles, std::size_t limit)
{
  if (values <= limit) return "";
  const double gib = static_cast<double>(values) * sizeof(double) / (1024.0 * 1024.0 * 1024.0);
  char size[32];
  std::snprintf(size, sizeof size, "%.1f", gib);
  return "the locally essential trees this rank sends hold " + std::to_string(values) +
         " doubles (" + size + " GiB) by rank " + std::to_string(to_rank) + " (whose piece has " +
         std::to_string(nodes) + " cells and " + std::to_string(particles) +
         " particles), beyond the " + std::to_string(limit) +
         " one MPI message can count: run on more MPI ranks (smaller domains send less), raise "
         "theta (fewer cells are opened for other ranks), or balance the domains (balance, fix "
         "balance) so that no rank holds far more atoms than the others";
}

}    // namespace pkddem
