#include "core/hard_sphere.h"
#include "hsdem_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace pkddem;
using pkddem::testing::sphere;

namespace {

Vec3 momentum(const HardSphere &a, const HardSphere &b) { return a.m * a.v + b.m * b.v; }

// orbital + spin angular momentum about p
Vec3 angular_momentum(const HardSphere &s, const Vec3 &p)
{
  return s.m * cross(s.x - p, s.v) + (kHsdemInertiaFactor * s.m * s.r * s.r) * s.w;
}

// relative velocity of b's contact point over a's (hard_sphere.h's u)
Vec3 contact_velocity(const HardSphere &a, const HardSphere &b)
{
  const Vec3 n = (1.0 / norm(b.x - a.x)) * (b.x - a.x);
  return (b.v + cross(b.w, -b.r * n)) - (a.v + cross(a.w, a.r * n));
}

void expect_vec(const Vec3 &got, const Vec3 &want, double tol)
{
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

// An oblique pair at exact contact: x2 - x1 = (2, 3, 6), |.| = 7 = r1 + r2 in binary.
void oblique_pair(HardSphere &a, HardSphere &b)
{
  a = sphere({0.3, -0.2, 0.1}, 3.0, 2.5, {1.0, 0.5, 2.0}, {0.7, -1.1, 0.4});
  b = sphere({2.3, 2.8, 6.1}, 4.0, 7.0, {-0.3, 0.2, -1.0}, {-0.2, 0.9, 1.3});
}

}    // namespace

TEST(HardSphere, ObliqueCollisionWithSpinsMatchesTheFormulasWorkedByHand)
{
  // a at the origin, b at (2,0,0), unit radii and masses: n = x, s1 = x, s2 = -x.
  // sigma1 = 0, sigma2 = (0,0,-1) x (-1,0,0) = (0,1,0); u = (-1,1,0) + (0,1,0) = (-1,2,0),
  // u_n = (-1,0,0), u_t = (0,2,0). en = et = 1/2, M = 2, mu = 1/2, I = 2/5, beta = 2/7:
  // [.] = 3/2 u_n + (2/7)(1/2) u_t = (-3/2, 2/7, 0);
  // v1' = v1 + [.]/2 = (1/4, 1/7, 0), v2' = v2 - [.]/2 = (3/4, 6/7, 0);
  // beta mu / I (1 - et) = 5/28; s1 x u = (0,0,2), s2 x u = (0,0,-2):
  // w1' = (0,0,5/14), w2' = (0,0,-1) + (0,0,5/14) = (0,0,-9/14).
  HardSphere a = sphere({0, 0, 0}, 1.0, 1.0, {1, 0, 0}, {0, 0, 0});
  HardSphere b = sphere({2, 0, 0}, 1.0, 1.0, {0, 1, 0}, {0, 0, -1});
  hsdem_bounce(a, b, {0.5, 0.5});
  const double tol = 1e-15;    // a few roundings of O(1) numbers
  expect_vec(a.v, {0.25, 1.0 / 7.0, 0.0}, tol);
  expect_vec(b.v, {0.75, 6.0 / 7.0, 0.0}, tol);
  expect_vec(a.w, {0.0, 0.0, 5.0 / 14.0}, tol);
  expect_vec(b.w, {0.0, 0.0, -9.0 / 14.0}, tol);
  // and so the contact points' u' = (1/2, 1, 0): u'_n = -en u_n, u'_t = et u_t
  expect_vec(contact_velocity(a, b), {0.5, 1.0, 0.0}, tol);
}

TEST(HardSphere, SmoothCollisionLeavesSpinsAndTangentialVelocityAlone)
{
  // et = 1 is perfectly smooth: the beta terms vanish
  HardSphere a, b;
  oblique_pair(a, b);
  const HardSphere a0 = a, b0 = b;
  hsdem_bounce(a, b, {0.8, 1.0});
  EXPECT_EQ(a.w.x, a0.w.x);
  EXPECT_EQ(a.w.y, a0.w.y);
  EXPECT_EQ(a.w.z, a0.w.z);
  EXPECT_EQ(b.w.z, b0.w.z);
  const Vec3 n = (1.0 / 7.0) * Vec3(2, 3, 6);
  const Vec3 dva = a.v - a0.v;
  EXPECT_NEAR(norm(dva - dot(dva, n) * n), 0.0, 1e-15);    // the change is along n only
}

TEST(HardSphere, ConservesMomentumAndAngularMomentumForEveryEt)
{
  for (double et : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    for (double en : {0.0, 0.3, 1.0}) {
      HardSphere a, b;
      oblique_pair(a, b);
      const Vec3 p{5.0, -3.0, 2.0};    // any point
      const Vec3 P0 = momentum(a, b);
      const Vec3 L0 = angular_momentum(a, p) + angular_momentum(b, p);
      const Vec3 u0 = contact_velocity(a, b);
      hsdem_bounce(a, b, {en, et});
      const Vec3 P1 = momentum(a, b);
      const Vec3 L1 = angular_momentum(a, p) + angular_momentum(b, p);
      // relative to the sizes of the terms summed (|m v| ~ 20, |m x v| ~ 300): round-off
      const double pscale = a.m * norm(a.v) + b.m * norm(b.v);
      const double lscale = norm(angular_momentum(a, p)) + norm(angular_momentum(b, p));
      EXPECT_LT(norm(P1 - P0), 1e-14 * pscale) << "en " << en << " et " << et;
      EXPECT_LT(norm(L1 - L0), 1e-14 * lscale) << "en " << en << " et " << et;
      // the restitution the formulas promise: u'_n = -en u_n, u'_t = et u_t
      const Vec3 n = (1.0 / 7.0) * Vec3(2, 3, 6);
      const Vec3 u1 = contact_velocity(a, b);
      EXPECT_NEAR(dot(u1, n), -en * dot(u0, n), 1e-14 * norm(u0));
      expect_vec(u1 - dot(u1, n) * n, et * (u0 - dot(u0, n) * n), 1e-14 * norm(u0));
    }
  }
}

TEST(HardSphere, ElasticSmoothAndRoughCollisionsConserveEnergy)
{
  for (double et : {1.0, -1.0}) {
    HardSphere a, b;
    oblique_pair(a, b);
    const double E0 = hsdem_kinetic_energy(a) + hsdem_kinetic_energy(b);
    hsdem_bounce(a, b, {1.0, et});
    const double E1 = hsdem_kinetic_energy(a) + hsdem_kinetic_energy(b);
    EXPECT_NEAR(E1, E0, 1e-14 * E0) << "et " << et;    // round-off
  }
  // and a partly rough one loses energy
  HardSphere a, b;
  oblique_pair(a, b);
  const double E0 = hsdem_kinetic_energy(a) + hsdem_kinetic_energy(b);
  hsdem_bounce(a, b, {1.0, 0.0});
  EXPECT_LT(hsdem_kinetic_energy(a) + hsdem_kinetic_energy(b), E0 * (1.0 - 1e-3));
}

TEST(HardSphere, PredictTouchingApproachingIsNowAndReceedingNever)
{
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(hsdem_predict({2, 0, 0}, {-1, 0, 0}, 2.0, 1.0), 0.0);
  EXPECT_EQ(hsdem_predict({1.5, 0, 0}, {-1, 0.3, 0}, 2.0, 1.0), 0.0);    // overlapping
  EXPECT_EQ(hsdem_predict({2, 0, 0}, {1, 0, 0}, 2.0, 1.0), inf);
  EXPECT_EQ(hsdem_predict({3, 0, 0}, {1, 0, 0}, 2.0, 1e9), inf);
  EXPECT_EQ(hsdem_predict({3, 0, 0}, {0, 1, 0}, 2.0, 1e9), inf);    // b = 0: not approaching
  EXPECT_EQ(hsdem_predict({3, 0, 0}, {0, 0, 0}, 2.0, 1e9), inf);
}

TEST(HardSphere, PredictCatchesTunnellingPairs)
{
  // 1000 per unit time would carry them through each other (gap 8) many times in one step
  EXPECT_DOUBLE_EQ(hsdem_predict({10, 0, 0}, {-1000, 0, 0}, 2.0, 1.0), 0.008);
  // and outside the step: none
  EXPECT_EQ(hsdem_predict({10, 0, 0}, {-1, 0, 0}, 2.0, 7.9),
            std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(hsdem_predict({10, 0, 0}, {-1, 0, 0}, 2.0, 8.0), 8.0);
}

TEST(HardSphere, PredictGrazingMissesAndHits)
{
  // offset just outside / inside the contact distance
  EXPECT_EQ(hsdem_predict({10, 2.0000001, 0}, {-1, 0, 0}, 2.0, 100.0),
            std::numeric_limits<double>::infinity());
  const double t = hsdem_predict({10, 1.9999, 0}, {-1, 0, 0}, 2.0, 100.0);
  EXPECT_NEAR(t, 10.0 - std::sqrt(4.0 - 1.9999 * 1.9999), 1e-12);    // cond. ~ 1/sqrt(1e-4)
}

TEST(HardSphere, PredictRootIsAccurateNearContact)
{
  // gap 1e-9 over contact 2: the naive (-b - sqrt(disc)) / v^2 loses 7 digits to cancellation
  const double x = 2.0 + 1e-9;
  const double t = hsdem_predict({x, 0, 0}, {-1, 0, 0}, 2.0, 1.0);
  EXPECT_NEAR(t, x - 2.0, 4e-16 * (x - 2.0));    // x - 2 is exact (Sterbenz); a few ulp
  // oblique, unequal speeds: the root lands on contact to round-off of the positions
  const Vec3 dx{30.0, -4.0, 12.0}, dv{-3.7, 0.45, -1.2};
  const double t2 = hsdem_predict(dx, dv, 3.0, 100.0);
  ASSERT_LT(t2, 100.0);
  EXPECT_NEAR(norm(dx + t2 * dv), 3.0, 1e-13);    // ~ eps |dx| / (closing fraction)
}

TEST(HardSphere, WallBounceNormalRestitution)
{
  // static floor, n = +z: the normal part reverses scaled by en, smooth et keeps the rest
  HardSphere s = sphere({0, 0, 1}, 1.0, 2.0, {1, 0, -2}, {0.3, 0.2, 0.1});
  hsdem_bounce_wall(s, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0.5, 1.0});
  expect_vec(s.v, {1, 0, 1}, 1e-15);
  expect_vec(s.w, {0.3, 0.2, 0.1}, 0.0);
  // a floor moving up at 1 meets a sphere falling at 1: relative 2 in, 1 out (en = 1/2)
  HardSphere f = sphere({0, 0, 1}, 1.0, 2.0, {0, 0, -1});
  hsdem_bounce_wall(f, {0, 0, 1}, {0, 0, 1}, {0, 0, 0}, {0.5, 1.0});
  expect_vec(f.v, {0, 0, 2}, 1e-15);
}

TEST(HardSphere, WallBounceWithEtZeroLeavesTheSphereRolling)
{
  // sliding at 1 along the floor: et = 0 stops the contact point, v' = 5/7, w' = 5/(7R) y
  const double R = 0.5;
  HardSphere s = sphere({0, 0, R}, R, 1.0, {1, 0, -1});
  hsdem_bounce_wall(s, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0.0, 0.0});
  expect_vec(s.v, {5.0 / 7.0, 0.0, 0.0}, 1e-15);
  expect_vec(s.w, {0.0, 5.0 / (7.0 * R), 0.0}, 1e-15);
  expect_vec(s.v + cross(s.w, {0, 0, -R}), {0, 0, 0}, 1e-15);
  // rough and elastic against a wall: energy kept (infinite-mass limit of the pair case)
  HardSphere r = sphere({0, 0, R}, R, 1.0, {1, 0.4, -1}, {2.0, -1.0, 0.5});
  const double E0 = hsdem_kinetic_energy(r);
  hsdem_bounce_wall(r, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {1.0, -1.0});
  EXPECT_NEAR(hsdem_kinetic_energy(r), E0, 1e-14 * E0);
}

TEST(HardSphere, MergeConservesMassMomentumAndAngularMomentum)
{
  HardSphere a, b;
  oblique_pair(a, b);
  const Vec3 p{-1.0, 4.0, 2.5};
  const Vec3 P0 = momentum(a, b);
  const Vec3 L0 = angular_momentum(a, p) + angular_momentum(b, p);
  const HardSphere c = hsdem_merge(a, b);
  EXPECT_EQ(c.m, a.m + b.m);
  expect_vec(c.m * c.v, P0, 1e-14 * (a.m * norm(a.v) + b.m * norm(b.v)));
  expect_vec(angular_momentum(c, p), L0,
             1e-14 * (norm(angular_momentum(a, p)) + norm(angular_momentum(b, p))));
  expect_vec(c.x, (1.0 / c.m) * (a.m * a.x + b.m * b.x), 1e-14);
  EXPECT_NEAR(c.r * c.r * c.r, 27.0 + 64.0, 1e-13);    // volume kept
}

TEST(HardSphere, ShouldMergeOnBothSidesOfTheSpeedAndSpinThresholds)
{
  // unit masses and radii, G = 1: v_esc = sqrt(2 G M / (r1 + r2)) = sqrt(2)
  const double vesc = std::sqrt(2.0);
  auto pair = [](double speed, double spin) {
    return std::make_pair(sphere({0, 0, 0}, 1.0, 1.0, {0.5 * speed, 0, 0}, {0, 0, spin}),
                          sphere({2, 0, 0}, 1.0, 1.0, {-0.5 * speed, 0, 0}, {0, 0, spin}));
  };
  auto p = pair(0.99 * vesc, 0.0);
  EXPECT_TRUE(hsdem_should_merge(p.first, p.second, 1.0, 1.0));
  p = pair(1.01 * vesc, 0.0);
  EXPECT_FALSE(hsdem_should_merge(p.first, p.second, 1.0, 1.0));
  EXPECT_TRUE(hsdem_should_merge(p.first, p.second, 1.0, 1.05));    // f scales v_esc
  // head-on, so the merged spin is the spins' only: 2 (0.4 w) / (0.4 * 2 * 2^(2/3)) =
  // w / 2^(2/3) against sqrt(G M / R^3) = 1 (R^3 = 2)
  const double wcrit = std::cbrt(4.0);
  p = pair(0.5 * vesc, 0.99 * wcrit);
  EXPECT_TRUE(hsdem_should_merge(p.first, p.second, 1.0, 1.0));
  p = pair(0.5 * vesc, 1.01 * wcrit);
  EXPECT_FALSE(hsdem_should_merge(p.first, p.second, 1.0, 1.0));
}

TEST(HardSphere, SeparateMovesToTouchingAboutTheCentreOfMass)
{
  HardSphere a = sphere({0.1, 0.2, 0.3}, 1.0, 1.0);
  HardSphere b = sphere({1.1, 0.9, 0.0}, 1.5, 3.0);
  const Vec3 com0 = (1.0 / 4.0) * (a.m * a.x + b.m * b.x);
  hsdem_separate(a, b);
  EXPECT_NEAR(norm(b.x - a.x), 2.5, 1e-15);
  expect_vec((1.0 / 4.0) * (a.m * a.x + b.m * b.x), com0, 1e-15);
  // the light one moved three times as far
  EXPECT_NEAR(norm(a.x - Vec3(0.1, 0.2, 0.3)), 3.0 * norm(b.x - Vec3(1.1, 0.9, 0.0)), 1e-14);
}
