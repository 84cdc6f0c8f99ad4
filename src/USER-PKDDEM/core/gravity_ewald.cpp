#include "gravity_ewald.h"

#include "multipole.h"

#include <algorithm>
#include <cmath>

namespace pkddem {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrtPi = 1.77245385090551602730;
// Real-space terms with alpha r beyond this are dropped: erfc(6) / 6 ~ 4e-18.
constexpr double kRealCut = 6.0;
// Reciprocal terms with k^2 / (4 alpha^2) beyond this are dropped: exp(-36) ~ 2e-16.
constexpr double kWaveCut = 36.0;
// -erf(alpha r)/r and its derivatives come from their power series below this alpha r, where
// erfc/r - 1/r would cancel; the series' largest term is ~ e^(alpha r)^2 / ..., a digit lost.
constexpr double kSeriesBelow = 2.0;

// g_m = (1/r d/dr)^m g for m = 0..5 of g = erfc(alpha r)/r, or of -erf(alpha r)/r when near.
void radial_derivatives(double r, double alpha, bool near, double *g)
{
  const double ar = alpha * r;
  if (near && ar < kSeriesBelow) {
    // -erf(alpha r)/r = sum_k c_k u^k, u = r^2, c_k = -(2 alpha / sqrt pi) (-alpha^2)^k /
    // (k! (2k+1)); (1/r d/dr) = 2 d/du
    const double u = r * r, a2 = alpha * alpha;
    for (int m = 0; m <= 5; m++) g[m] = 0.0;
    double ck = -2.0 * alpha / kSqrtPi;    // without the 1/(2k+1)
    for (int k = 0; k < 48; k++) {
      const double c = ck / (2 * k + 1);
      // d^m/du^m u^k = k!/(k-m)! u^(k-m)
      double fall = 1.0;
      for (int m = 0; m <= 5 && m <= k; m++) {
        g[m] += c * fall * std::pow(u, k - m) * std::ldexp(1.0, m);
        fall *= (k - m);
      }
      ck *= -a2 / (k + 1);
    }
    return;
  }
  const double ir2 = 1.0 / (r * r);
  const double gauss = std::exp(-ar * ar) / (alpha * kSqrtPi);
  double b = std::erfc(ar) / r;    // B_m = (-1)^m g_m of erfc(alpha r)/r
  double newton = 1.0 / r;         // the same for 1/r: (2m-1)!! / r^(2m+1)
  double two_a2_m = 1.0;
  for (int m = 0; m <= 5; m++) {
    if (m > 0) {
      two_a2_m *= 2.0 * alpha * alpha;
      b = ((2 * m - 1) * b + two_a2_m * gauss) * ir2;
      newton = (2 * m - 1) * newton * ir2;
    }
    const double sign = (m % 2) ? -1.0 : 1.0;
    g[m] = sign * (near ? b - newton : b);
  }
}

bool is_near(int a, int b, int c, int replicas)
{
  return std::abs(a) <= replicas && std::abs(b) <= replicas && std::abs(c) <= replicas;
}

}    // namespace

EwaldCorrection::EwaldCorrection(const GravityOptions &options, const GravityCellRecord &box_moments)
    : G_(options.G)
{
  const Vec3 L = options.box_len;
  const double lmin = std::min({L.x, L.y, L.z});
  const double volume = L.x * L.y * L.z;
  alpha_ = 2.0 / lmin;
  center_ = Vec3::load(box_moments.center);
  multipole_radial_q(box_moments.moments, kMultipoleMaxOrder, q_);
  background_ = -kPi / (alpha_ * alpha_ * volume) * box_moments.moments[0];

  // Real-space images whose nearest possible distance from a target in the box (|y| <= L/2
  // per axis) is within the cut-off.
  const double lens[3] = {L.x, L.y, L.z};
  int reach[3];
  const int replicas = std::max(1, options.ewald_replicas);
  for (int d = 0; d < 3; d++)
    reach[d] = std::max(replicas, static_cast<int>(std::ceil(kRealCut / (alpha_ * lens[d]) + 0.5)));
  for (int a = -reach[0]; a <= reach[0]; a++)
    for (int b = -reach[1]; b <= reach[1]; b++)
      for (int c = -reach[2]; c <= reach[2]; c++) {
        const int n[3] = {a, b, c};
        double r2 = 0.0;
        for (int d = 0; d < 3; d++) {
          const double gap = std::max(std::abs(n[d]) * lens[d] - 0.5 * lens[d], 0.0);
          r2 += gap * gap;
        }
        const bool near = is_near(a, b, c, replicas);
        if (alpha_ * std::sqrt(r2) > kRealCut && !near) continue;
        images_.push_back({{a * L.x, b * L.y, c * L.z}, near});
      }

  // Reciprocal space, half of it (k and -k give conjugate terms).
  int hmax[3];
  for (int d = 0; d < 3; d++)
    hmax[d] = static_cast<int>(std::ceil(std::sqrt(4.0 * alpha_ * alpha_ * kWaveCut) * lens[d] / (2.0 * kPi)));
  for (int a = 0; a <= hmax[0]; a++)
    for (int b = -hmax[1]; b <= hmax[1]; b++)
      for (int c = -hmax[2]; c <= hmax[2]; c++) {
        if (a == 0 && (b < 0 || (b == 0 && c <= 0))) continue;
        const Vec3 k{2.0 * kPi * a / L.x, 2.0 * kPi * b / L.y, 2.0 * kPi * c / L.z};
        const double k2 = norm2(k);
        if (k2 / (4.0 * alpha_ * alpha_) > kWaveCut) continue;
        const double amp = 2.0 * 4.0 * kPi / volume * std::exp(-k2 / (4.0 * alpha_ * alpha_)) / k2;
        // truncated sum_j m_j exp(-i k.d_j) = sum_alpha (-i)^|alpha| k^alpha M_alpha / alpha!
        double re = 0.0, im = 0.0;
        for (int i = 0; i < kMultipoleSize; i++) {
          const Monomial e = multipole_monomial(i);
          const double fact[] = {1, 1, 2, 6, 24};
          const double t = std::pow(k.x, e.a) * std::pow(k.y, e.b) * std::pow(k.z, e.c) /
              (fact[e.a] * fact[e.b] * fact[e.c]) * box_moments.moments[i];
          switch ((e.a + e.b + e.c) % 4) {
          case 0: re += t; break;
          case 1: im -= t; break;
          case 2: re -= t; break;
          case 3: im += t; break;
          }
        }
        waves_.push_back({k, amp * re, amp * im});
      }
}

void EwaldCorrection::add(const Vec3 &x, double &pot, Vec3 &acc) const
{
  const Vec3 y = x - center_;
  double value = background_;
  Vec3 grad{};
  double mono[kMultipoleSize], dx[kMultipoleSize], dy[kMultipoleSize], dz[kMultipoleSize];
  for (const Image &img : images_) {
    const Vec3 yn = y - img.offset;
    const double r = norm(yn);
    double g[6];
    radial_derivatives(r, alpha_, img.near, g);
    // monomials of yn and their derivatives
    double px[5], py[5], pz[5];
    px[0] = py[0] = pz[0] = 1.0;
    for (int k = 1; k < 5; k++) {
      px[k] = px[k - 1] * yn.x;
      py[k] = py[k - 1] * yn.y;
      pz[k] = pz[k - 1] * yn.z;
    }
    for (int i = 0; i < kMultipoleSize; i++) {
      const Monomial e = multipole_monomial(i);
      mono[i] = px[e.a] * py[e.b] * pz[e.c];
      dx[i] = e.a ? e.a * px[e.a - 1] * py[e.b] * pz[e.c] : 0.0;
      dy[i] = e.b ? e.b * px[e.a] * py[e.b - 1] * pz[e.c] : 0.0;
      dz[i] = e.c ? e.c * px[e.a] * py[e.b] * pz[e.c - 1] : 0.0;
    }
    for (int m = 0; m <= kMultipoleMaxOrder; m++) {
      const double *q = q_ + m * kMultipoleSize;
      double s = 0.0, sx = 0.0, sy = 0.0, sz = 0.0;
      for (int i = 0; i < multipole_size(m); i++) {
        s += q[i] * mono[i];
        sx += q[i] * dx[i];
        sy += q[i] * dy[i];
        sz += q[i] * dz[i];
      }
      // d_i [Q_m(y) g_m(r)] = (d_i Q_m) g_m + Q_m y_i g_{m+1}
      value += s * g[m];
      grad += g[m] * Vec3{sx, sy, sz} + (s * g[m + 1]) * yn;
    }
  }
  for (const Wave &w : waves_) {
    const double phase = dot(w.k, y);
    const double c = std::cos(phase), s = std::sin(phase);
    value += c * w.re - s * w.im;
    grad -= (s * w.re + c * w.im) * w.k;
  }
  pot -= G_ * value;
  acc += G_ * grad;
}

}    // namespace pkddem
