#include "local_expansion.h"

#include "simd_kernel.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace pkddem {

namespace {

// Derivatives D^k (1/r) to degree kTaylorOrder, in multipole.h's ordering extended to that
// degree (by degree, then the x exponent descending, then the y exponent). Only those with a z
// exponent up to 2 are needed (the independent moments and coefficients have at most 1 each).
// One more row, kTaylorSize, is kept zero and stands for a multi-index with a negative entry.
constexpr int kTaylorOrder = kLocalOrder + kMultipoleMaxOrder;
constexpr int kTaylorSize = multipole_size(kTaylorOrder);
static_assert(kLocalOrder == kMultipoleMaxOrder,
              "independent moments and coefficients share one index set");
// Cells per block of the coefficient kernel: its vector lanes.
constexpr int kBlock = 4;
using Lanes = double __attribute__((vector_size(kBlock * sizeof(double))));

// Lindsay & Krasny's recurrence for the Taylor coefficients a_k = D^k / k! of 1/r,
//   |k| r^2 a_k = -(2|k| - 1) sum_d x_d a_(k - e_d) - (|k| - 1) sum_d a_(k - 2 e_d),
// written for D^k: r^2 D^k = sum_d c1_d x_d D^(k - e_d) + sum_d c2_d D^(k - 2 e_d).
struct TaylorStep {
  int k;
  int less1[3];    // k - e_d, or the zero row
  int less2[3];    // k - 2 e_d, or the zero row
  double c1[3], c2[3];
};

struct LocalTables {
  int index[kTaylorOrder + 1][kTaylorOrder + 1][kTaylorOrder + 1];
  int exps[kTaylorSize][3];
  int independent[kLocalTerms];                   // layout entry of each independent one
  std::vector<TaylorStep> step;                   // by degree
  int step_end[kTaylorOrder + 1];                 // steps of degree <= d: [0, step_end[d])
  // D^(n + m) of the independent n and m (the moments by degree: those to order o are the
  // first (o + 1)^2)
  int m2l_k[kLocalTerms][kLocalTerms];
  int mono_parent[kLocalSize], mono_axis[kLocalSize];    // y^j = y^parent * y_axis
  struct ShiftTerm {
    int from, power;    // coefficient k, shift monomial k - n
    double coef;        // C(k, n)
  };
  std::vector<ShiftTerm> shift;    // by output n
  int shift_end[kLocalSize + 1];
  int grad_index[3][multipole_size(kLocalOrder - 1)];    // entry of y^j y_d
  double grad_factor[3][multipole_size(kLocalOrder - 1)];
  double factorial[kTaylorSize];    // multi-index k! = a! b! c!

  int at(int a, int b, int c) const
  {
    return a < 0 || b < 0 || c < 0 ? kTaylorSize : index[a][b][c];
  }

  LocalTables()
  {
    int i = 0;
    for (int n = 0; n <= kTaylorOrder; n++)
      for (int a = n; a >= 0; a--)
        for (int b = n - a; b >= 0; b--) {
          exps[i][0] = a;
          exps[i][1] = b;
          exps[i][2] = n - a - b;
          index[a][b][n - a - b] = i++;
        }
    auto fact = [](int n) {
      double f = 1.0;
      for (int j = 2; j <= n; j++) f *= j;
      return f;
    };
    for (int k = 0; k < kTaylorSize; k++)
      factorial[k] = fact(exps[k][0]) * fact(exps[k][1]) * fact(exps[k][2]);
    int j = 0;
    for (int k = 0; k < kLocalSize; k++)
      if (exps[k][2] <= 1) independent[j++] = k;
    for (int d = 0; d <= kTaylorOrder; d++) {
      for (int k = multipole_offset(d); k < multipole_offset(d + 1); k++) {
        if (d == 0 || exps[k][2] > 2) continue;
        const int *e = exps[k];
        TaylorStep s{};
        s.k = k;
        s.less1[0] = at(e[0] - 1, e[1], e[2]);
        s.less1[1] = at(e[0], e[1] - 1, e[2]);
        s.less1[2] = at(e[0], e[1], e[2] - 1);
        s.less2[0] = at(e[0] - 2, e[1], e[2]);
        s.less2[1] = at(e[0], e[1] - 2, e[2]);
        s.less2[2] = at(e[0], e[1], e[2] - 2);
        for (int a = 0; a < 3; a++) {
          s.c1[a] = -(2.0 * d - 1.0) / d * e[a];
          s.c2[a] = -(d - 1.0) / d * e[a] * (e[a] - 1);
        }
        step.push_back(s);
      }
      step_end[d] = static_cast<int>(step.size());
    }
    for (int n = 0; n < kLocalTerms; n++)
      for (int m = 0; m < kLocalTerms; m++) {
        const int *en = exps[independent[n]], *em = exps[independent[m]];
        m2l_k[n][m] = at(en[0] + em[0], en[1] + em[1], en[2] + em[2]);
      }
    auto binomial = [](int n, int k) {
      double c = 1.0;
      for (int q = 1; q <= k; q++) c = c * (n - k + q) / q;
      return c;
    };
    for (int n = 0; n < kLocalSize; n++) {
      shift_end[n] = static_cast<int>(shift.size());
      const int *en = exps[n];
      for (int k = 0; k < kLocalSize; k++) {
        const int *ek = exps[k];
        if (ek[0] < en[0] || ek[1] < en[1] || ek[2] < en[2]) continue;
        shift.push_back({k, at(ek[0] - en[0], ek[1] - en[1], ek[2] - en[2]),
                         binomial(ek[0], en[0]) * binomial(ek[1], en[1]) * binomial(ek[2], en[2])});
      }
    }
    shift_end[kLocalSize] = static_cast<int>(shift.size());
    mono_parent[0] = mono_axis[0] = 0;
    for (int k = 1; k < kLocalSize; k++) {
      const int *e = exps[k];
      const int d = e[0] > 0 ? 0 : (e[1] > 0 ? 1 : 2);
      mono_parent[k] = at(e[0] - (d == 0), e[1] - (d == 1), e[2] - (d == 2));
      mono_axis[k] = d;
    }
    for (int k = 0; k < multipole_size(kLocalOrder - 1); k++)
      for (int d = 0; d < 3; d++) {
        const int *e = exps[k];
        grad_index[d][k] = at(e[0] + (d == 0), e[1] + (d == 1), e[2] + (d == 2));
        grad_factor[d][k] = e[d] + 1;
      }
  }
};

const LocalTables &local_tables()
{
  static const LocalTables t;
  return t;
}

// One block of kBlock cells: r = centre - cm per lane, p[m] their folded moments;
// l[n] += their independent coefficients in derivative form, n! L_n = sum_m D^(n+m) p_m.
PKDDEM_KERNEL void local_block(const LocalTables &t, int order, const Lanes &rx, const Lanes &ry,
                               const Lanes &rz, const Lanes *__restrict p,
                               Lanes *__restrict l)
{
  Lanes a[kTaylorSize + 1];
  const Lanes ir2 = 1.0 / (rx * rx + ry * ry + rz * rz);
  Lanes ir;
  for (int lane = 0; lane < kBlock; lane++) ir[lane] = std::sqrt(ir2[lane]);
  a[0] = ir;    // D^0 = 1/r
  a[kTaylorSize] = Lanes{};
  const int steps = t.step_end[kLocalOrder + order];
  for (int s = 0; s < steps; s++) {
    const TaylorStep &st = t.step[s];
    a[st.k] = ir2 * ((st.c1[0] * rx) * a[st.less1[0]] + (st.c1[1] * ry) * a[st.less1[1]] +
                     (st.c1[2] * rz) * a[st.less1[2]] + st.c2[0] * a[st.less2[0]] +
                     st.c2[1] * a[st.less2[1]] + st.c2[2] * a[st.less2[2]]);
  }
  // four partial sums: one would wait on each multiply-add's latency
  const int moments = (order + 1) * (order + 1);
  for (int n = 0; n < kLocalTerms; n++) {
    const int *k = t.m2l_k[n];
    Lanes s0{}, s1{}, s2{}, s3{};
    int m = 0;
    for (; m + 4 <= moments; m += 4) {
      s0 += a[k[m]] * p[m];
      s1 += a[k[m + 1]] * p[m + 1];
      s2 += a[k[m + 2]] * p[m + 2];
      s3 += a[k[m + 3]] * p[m + 3];
    }
    for (; m < moments; m++) s0 += a[k[m]] * p[m];
    l[n] += (s0 + s1) + (s2 + s3);
  }
}

// Targets per block of the evaluation kernel.
constexpr int kTargetBlock = 8;

PKDDEM_KERNEL void evaluate_block(const LocalTables &t, const double *__restrict local,
                                  const double *__restrict grad, const double *__restrict yx,
                                  const double *__restrict yy, const double *__restrict yz,
                                  double *__restrict value, double *__restrict gx,
                                  double *__restrict gy, double *__restrict gz)
{
  alignas(64) double mono[kLocalSize * kTargetBlock];
  const double *axis[3] = {yx, yy, yz};
  for (int lane = 0; lane < kTargetBlock; lane++) mono[lane] = 1.0;
  for (int j = 1; j < kLocalSize; j++) {
    const double *p = mono + t.mono_parent[j] * kTargetBlock, *c = axis[t.mono_axis[j]];
    PKDDEM_PRAGMA(omp simd)
    for (int lane = 0; lane < kTargetBlock; lane++)
      mono[j * kTargetBlock + lane] = p[lane] * c[lane];
  }
  constexpr int kGrad = multipole_size(kLocalOrder - 1);
  alignas(64) double v[kTargetBlock] = {}, x[kTargetBlock] = {}, y[kTargetBlock] = {},
                     z[kTargetBlock] = {};
  for (int j = 0; j < kLocalSize; j++) {
    const double *mj = mono + j * kTargetBlock;
    const double lj = local[j];
    PKDDEM_PRAGMA(omp simd)
    for (int lane = 0; lane < kTargetBlock; lane++) v[lane] += lj * mj[lane];
    if (j < kGrad) {
      const double g0 = grad[j], g1 = grad[kGrad + j], g2 = grad[2 * kGrad + j];
      PKDDEM_PRAGMA(omp simd)
      for (int lane = 0; lane < kTargetBlock; lane++) {
        x[lane] += g0 * mj[lane];
        y[lane] += g1 * mj[lane];
        z[lane] += g2 * mj[lane];
      }
    }
  }
  for (int lane = 0; lane < kTargetBlock; lane++) {
    value[lane] = v[lane];
    gx[lane] = x[lane];
    gy[lane] = y[lane];
    gz[lane] = z[lane];
  }
}

}    // namespace

void local_moments(const double *raw, int order, double *folded)
{
  const LocalTables &t = local_tables();
  order = std::clamp(order, 0, kMultipoleMaxOrder);
  double p[kMultipoleSize] = {};
  for (int m = 0; m < multipole_size(order); m++) {
    const int *e = t.exps[m];
    p[m] = ((e[0] + e[1] + e[2]) % 2 ? -1.0 : 1.0) * raw[m] / t.factorial[m];
  }
  // D^(k + 2 e_z) = -D^(k + 2 e_x) - D^(k + 2 e_y): a moment with z exponent c >= 2 moves to
  // two with c - 2 (the highest first, so each is moved after it has received its share)
  for (int c = kMultipoleMaxOrder; c >= 2; c--)
    for (int m = 0; m < kMultipoleSize; m++) {
      const int *e = t.exps[m];
      if (e[2] != c || p[m] == 0.0) continue;
      p[t.at(e[0] + 2, e[1], c - 2)] -= p[m];
      p[t.at(e[0], e[1] + 2, c - 2)] -= p[m];
      p[m] = 0.0;
    }
  for (int j = 0; j < kLocalTerms; j++) folded[j] = p[t.independent[j]];
}

void local_add_cells(int count, const double *cx, const double *cy, const double *cz,
                     const double *const *folded, int order, const double *centre,
                     double *local)
{
  if (count <= 0) return;
  const LocalTables &t = local_tables();
  order = std::clamp(order, 0, kMultipoleMaxOrder);
  const int moments = (order + 1) * (order + 1);
  Lanes rx, ry, rz, p[kLocalTerms], l[kLocalTerms] = {};
  for (int first = 0; first < count; first += kBlock) {
    const int lanes = std::min(kBlock, count - first);
    for (int lane = 0; lane < kBlock; lane++) {
      const bool used = lane < lanes;
      const int k = first + (used ? lane : 0);
      // an unused lane: a unit separation and no mass
      rx[lane] = used ? centre[0] - cx[k] : 1.0;
      ry[lane] = used ? centre[1] - cy[k] : 0.0;
      rz[lane] = used ? centre[2] - cz[k] : 0.0;
      for (int m = 0; m < moments; m++) p[m][lane] = used ? folded[k][m] : 0.0;
    }
    local_block(t, order, rx, ry, rz, p, l);
  }
  for (int n = 0; n < kLocalTerms; n++) {
    double s = 0.0;
    for (int lane = 0; lane < kBlock; lane++) s += l[n][lane];
    local[n] += s;
  }
}

void local_expand(const double *independent, double *full)
{
  const LocalTables &t = local_tables();
  // from D^k = k! L_k, the dependent ones by Laplace's equation
  // (D^(k + 2 e_z) = -D^(k + 2 e_x) - D^(k + 2 e_y)), in order of rising z exponent
  double d[kTaylorSize + 1] = {};
  for (int j = 0; j < kLocalTerms; j++) d[t.independent[j]] = independent[j];
  for (int c = 2; c <= kLocalOrder; c++)
    for (int k = 0; k < kLocalSize; k++) {
      const int *e = t.exps[k];
      if (e[2] == c) d[k] = -d[t.at(e[0] + 2, e[1], c - 2)] - d[t.at(e[0], e[1] + 2, c - 2)];
    }
  for (int k = 0; k < kLocalSize; k++) full[k] += d[k] / t.factorial[k];
}

void local_shift(const double *full, const double *shift, double *out)
{
  const LocalTables &t = local_tables();
  double power[kLocalSize];    // shift^k
  power[0] = 1.0;
  for (int k = 1; k < kLocalSize; k++) power[k] = power[t.mono_parent[k]] * shift[t.mono_axis[k]];
  for (int n = 0; n < kLocalSize; n++) {
    double sum = 0.0;
    for (int q = t.shift_end[n]; q < t.shift_end[n + 1]; q++)
      sum += t.shift[q].coef * power[t.shift[q].power] * full[t.shift[q].from];
    out[n] += sum;
  }
}

void local_evaluate(const double *full, const double *centre, int n, const double *x,
                    const double *y, const double *z, double *ax, double *ay, double *az,
                    double *pot)
{
  const LocalTables &t = local_tables();
  constexpr int kGrad = multipole_size(kLocalOrder - 1);
  double grad[3 * kGrad];    // the gradient's coefficients, degree <= 3, per axis
  for (int a = 0; a < 3; a++)
    for (int j = 0; j < kGrad; j++)
      grad[a * kGrad + j] = t.grad_factor[a][j] * full[t.grad_index[a][j]];
  alignas(64) double yx[kTargetBlock], yy[kTargetBlock], yz[kTargetBlock];
  alignas(64) double v[kTargetBlock], gx[kTargetBlock], gy[kTargetBlock], gz[kTargetBlock];
  for (int first = 0; first < n; first += kTargetBlock) {
    const int lanes = std::min(kTargetBlock, n - first);
    for (int lane = 0; lane < kTargetBlock; lane++) {
      const int i = first + (lane < lanes ? lane : 0);
      yx[lane] = x[i] - centre[0];
      yy[lane] = y[i] - centre[1];
      yz[lane] = z[i] - centre[2];
    }
    evaluate_block(t, full, grad, yx, yy, yz, v, gx, gy, gz);
    for (int lane = 0; lane < lanes; lane++) {
      const int i = first + lane;
      if (pot) pot[i] -= v[lane];
      ax[i] += gx[lane];
      ay[i] += gy[lane];
      az[i] += gz[lane];
    }
  }
}

}    // namespace pkddem
