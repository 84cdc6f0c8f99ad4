#include "core/multipole.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace pkddem;

namespace {

struct Point {
  Vec3 x;
  double m;
};

// Masses 0.5..1.5 uniform in a ball of radius `radius` about `centre`.
std::vector<Point> cluster(int n, const Vec3 &centre, double radius, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Point> p;
  while (static_cast<int>(p.size()) < n) {
    const Vec3 d{u(rng), u(rng), u(rng)};
    if (norm2(d) > 1.0) continue;
    p.push_back({centre + radius * d, 1.0 + 0.5 * u(rng)});
  }
  return p;
}

void brute(const std::vector<Point> &p, const Vec3 &target, double &pot, Vec3 &acc)
{
  pot = 0.0;
  acc = {0.0, 0.0, 0.0};
  for (const auto &q : p) {
    const Vec3 d = q.x - target;
    const double r = norm(d);
    pot -= q.m / r;
    acc += (q.m / (r * r * r)) * d;
  }
}

std::vector<double> moments_about(const std::vector<Point> &p, const Vec3 &c)
{
  std::vector<double> mom(kMultipoleSize, 0.0);
  for (const auto &q : p) multipole_add_point(mom.data(), 4, q.x - c, q.m);
  return mom;
}

}    // namespace

TEST(Multipole, LayoutIndexRoundTrip)
{
  for (int i = 0; i < kMultipoleSize; i++) {
    const Monomial e = multipole_monomial(i);
    EXPECT_EQ(multipole_index(e.a, e.b, e.c), i);
  }
  EXPECT_EQ(multipole_index(0, 0, 0), 0);
  EXPECT_EQ(multipole_index(1, 0, 0), 1);
  EXPECT_EQ(multipole_index(2, 0, 0), 4);
  EXPECT_EQ(multipole_index(0, 0, 4), 34);
}

TEST(Multipole, ShiftIsExact)
{
  const auto p = cluster(40, {0.3, -0.2, 0.1}, 1.0, 7);
  const Vec3 c0{0.1, 0.2, 0.3}, c1{-1.5, 0.7, 2.0};
  const auto about0 = moments_about(p, c0);
  const auto about1 = moments_about(p, c1);
  std::vector<double> shifted(kMultipoleSize, 0.0);
  multipole_shift_add(about0.data(), 4, c0 - c1, shifted.data());
  // binomial re-expansion of sums of ~40 terms of size up to |c0 - c1|^4 ~ 30: round-off only
  for (int i = 0; i < kMultipoleSize; i++)
    EXPECT_NEAR(shifted[i], about1[i], 1e-12 * (std::fabs(about1[i]) + 100.0)) << i;
}

TEST(Multipole, ExpansionConvergesAtTheExpectedPower)
{
  // A cluster of radius 1 about a centre that is not its centre of mass (so the dipole is
  // exercised), seen from distances D = 4 and 8 in a fixed direction.
  const Vec3 c{0.2, -0.1, 0.15};
  const auto p = cluster(60, {0.0, 0.0, 0.0}, 1.0, 11);
  const auto mom = moments_about(p, c);
  const Vec3 dir = (1.0 / std::sqrt(3.0)) * Vec3{1.0, -1.0, 1.0};
  double err[2][5];
  for (int k = 0; k < 2; k++) {
    const Vec3 target = c + (4.0 * (k + 1)) * dir;
    double pot_ref;
    Vec3 acc_ref;
    brute(p, target, pot_ref, acc_ref);
    for (int order = 0; order <= 4; order++) {
      double field[kMultipoleSize];
      multipole_field(mom.data(), order, field);
      double pot = 0.0;
      Vec3 acc{};
      multipole_evaluate(field, order, target - c, pot, acc);
      err[k][order] = norm(acc - acc_ref) / norm(acc_ref);
      std::printf("D=%g order %d: rel force error %.3e, rel pot error %.3e\n", 4.0 * (k + 1), order,
                  err[k][order], std::fabs(pot - pot_ref) / std::fabs(pot_ref));
    }
  }
  for (int order = 0; order <= 4; order++) {
    // the first dropped term is of order (size/D)^(order+1): doubling D divides the error by
    // about 2^(order+1); allow a factor 2 for the next terms and the direction's particulars
    EXPECT_GT(err[0][order] / err[1][order], std::pow(2.0, order + 1) / 2.0) << order;
    if (order > 0) {
      EXPECT_LT(err[0][order], err[0][order - 1]) << order;
    }
  }
  // hexadecapole at D = 4 radii: (1/4)^5 ~ 1e-3 times a prefactor below 1
  EXPECT_LT(err[0][4], 1e-3);
  EXPECT_LT(err[1][4], 1e-4);
}

TEST(Multipole, RadialFormMatchesHarmonicFormForOneOverR)
{
  // For g = 1/r the general radial expansion sum_m Q_m g_m must equal the harmonic one.
  const Vec3 c{0.0, 0.0, 0.0};
  const auto p = cluster(30, {0.1, 0.0, -0.1}, 1.0, 3);
  const auto mom = moments_about(p, c);
  double q[5 * kMultipoleSize], field[kMultipoleSize];
  multipole_radial_q(mom.data(), 4, q);
  multipole_field(mom.data(), 4, field);
  const Vec3 r{2.5, 1.5, -3.0};
  const double rr = norm(r);
  double g[6];    // (1/r d/dr)^m (1/r) = (-1)^m (2m-1)!! / r^(2m+1)
  double df = 1.0;
  for (int m = 0; m < 6; m++) {
    if (m > 0) df *= (2 * m - 1);
    g[m] = ((m % 2) ? -1.0 : 1.0) * df / std::pow(rr, 2 * m + 1);
  }
  double value = 0.0;
  Vec3 grad{};
  for (int m = 0; m <= 4; m++) {
    Vec3 gq;
    const double s = polynomial_value(q + m * kMultipoleSize, r, &gq);
    value += s * g[m];
    grad += g[m] * gq + (s * g[m + 1]) * r;
  }
  double pot = 0.0;
  Vec3 acc{};
  multipole_evaluate(field, 4, r, pot, acc);
  // two exact rewritings of one polynomial sum of O(1) terms: round-off only
  EXPECT_NEAR(-value, pot, 1e-13 * std::fabs(pot));
  EXPECT_NEAR(grad.x, acc.x, 1e-13 * norm(acc));
  EXPECT_NEAR(grad.y, acc.y, 1e-13 * norm(acc));
  EXPECT_NEAR(grad.z, acc.z, 1e-13 * norm(acc));
}
