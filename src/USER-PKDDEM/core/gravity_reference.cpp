// pkddem: the gravity tree's references (gravity_reference.h): plain O(N^2) sums, written
// independently of the tree's kernels and of the Ewald correction.
#include "gravity_reference.h"

#include <algorithm>
#include <cmath>

namespace pkddem {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrtPi = 1.77245385090551602730;
}    // namespace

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

void gravity_ewald_direct(const GravityOptions &options, int n, const double *x, const double *m,
                          double *acc, double *pot)
{
  // A plain Ewald sum with its own splitting (alpha = 3 / L_min, not the correction's 2 / L_min):
  // real-space images to |n| <= 3 per axis (erfc(alpha * 2 L) ~ 2e-17 beyond), reciprocal
  // vectors to k^2 / (4 alpha^2) <= 37, structure factors summed over the particles.
  const Vec3 L = options.box_len;
  const double lmin = std::min({L.x, L.y, L.z});
  const double volume = L.x * L.y * L.z;
  const double alpha = 3.0 / lmin;
  const double G = options.G;
  double mass = 0.0;
  for (int j = 0; j < n; j++) mass += m[j];
  const int images = 3;
  for (int i = 0; i < n; i++) {
    const Vec3 xi = Vec3::load(x + 3 * i);
    double p = -kPi / (alpha * alpha * volume) * mass - 2.0 * alpha / kSqrtPi * m[i];
    Vec3 a{};
    for (int j = 0; j < n; j++) {
      const Vec3 d0 = xi - Vec3::load(x + 3 * j);
      for (int u = -images; u <= images; u++)
        for (int v = -images; v <= images; v++)
          for (int w = -images; w <= images; w++) {
            if (j == i && u == 0 && v == 0 && w == 0) continue;
            const Vec3 d = d0 + Vec3{u * L.x, v * L.y, w * L.z};
            const double r = norm(d);
            const double e = std::erfc(alpha * r) / r;
            p += m[j] * e;
            // grad of erfc(alpha r)/r
            const double de = -(e + 2.0 * alpha / kSqrtPi * std::exp(-alpha * alpha * r * r)) / (r * r);
            a += (m[j] * de) * d;
          }
    }
    // p holds psi summed over the sources so far, a its gradient; now the reciprocal part
    const int hmax = static_cast<int>(std::ceil(std::sqrt(4.0 * alpha * alpha * 37.0) * std::max({L.x, L.y, L.z}) / (2.0 * kPi)));
    for (int h1 = -hmax; h1 <= hmax; h1++)
      for (int h2 = -hmax; h2 <= hmax; h2++)
        for (int h3 = -hmax; h3 <= hmax; h3++) {
          if (h1 == 0 && h2 == 0 && h3 == 0) continue;
          const Vec3 k{2.0 * kPi * h1 / L.x, 2.0 * kPi * h2 / L.y, 2.0 * kPi * h3 / L.z};
          const double k2 = norm2(k);
          if (k2 / (4.0 * alpha * alpha) > 37.0) continue;
          const double amp = 4.0 * kPi / volume * std::exp(-k2 / (4.0 * alpha * alpha)) / k2;
          double sc = 0.0, ss = 0.0;    // sum_j m_j cos / sin (k . (x_i - x_j))
          for (int j = 0; j < n; j++) {
            const double ph = dot(k, xi - Vec3::load(x + 3 * j));
            sc += m[j] * std::cos(ph);
            ss += m[j] * std::sin(ph);
          }
          p += amp * sc;
          a -= (amp * ss) * k;
        }
    pot[i] -= G * p;
    a *= G;
    acc[3 * i] += a.x;
    acc[3 * i + 1] += a.y;
    acc[3 * i + 2] += a.z;
  }
}

}    // namespace pkddem
