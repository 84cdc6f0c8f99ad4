#include "core/vec3.h"

#include <gtest/gtest.h>

using pkddem::Vec3;

// Tolerances: a few ulps of O(1) quantities after ~20 flops.
constexpr double kRoundoff = 1e-14;

TEST(Vec3, CrossAndDot)
{
  const Vec3 a{1, 2, 3}, b{-2, 0.5, 4};
  const Vec3 c = pkddem::cross(a, b);
  EXPECT_NEAR(pkddem::dot(c, a), 0.0, kRoundoff);
  EXPECT_NEAR(pkddem::dot(c, b), 0.0, kRoundoff);
  EXPECT_DOUBLE_EQ(c.x, 2 * 4 - 3 * 0.5);
}

TEST(Vec3, RotateBetweenTakesFromOntoToAndPreservesLength)
{
  const Vec3 from = (1.0 / std::sqrt(3.0)) * Vec3{1, 1, 1};
  const Vec3 to = (1.0 / std::sqrt(2.0)) * Vec3{1, -1, 0};
  const Vec3 mapped = pkddem::rotate_between(from, from, to);
  EXPECT_NEAR(pkddem::norm(mapped - to), 0.0, kRoundoff);
  const Vec3 v{0.3, -2.0, 1.1};
  EXPECT_NEAR(pkddem::norm(pkddem::rotate_between(v, from, to)), pkddem::norm(v), kRoundoff);
  // a vector along the rotation axis is left alone
  const Vec3 axis = pkddem::cross(from, to);
  EXPECT_NEAR(pkddem::norm(pkddem::rotate_between(axis, from, to) - axis), 0.0, kRoundoff);
}

TEST(Vec3, RotateByIsOrthogonalAndCloseToTheExactAngle)
{
  const Vec3 v{1, 0, 0};
  for (double angle : {1e-6, 1e-3, 1e-2, 0.1}) {
    const Vec3 r = pkddem::rotate_by(v, Vec3{0, 0, angle});
    EXPECT_NEAR(pkddem::norm(r), 1.0, kRoundoff);
    // Cayley form: angle 2 atan(angle/2) = angle - angle^3/12 + ...
    const double got = std::atan2(r.y, r.x);
    EXPECT_NEAR(got, angle, angle * angle * angle / 12.0 * 1.01 + kRoundoff);
    EXPECT_GT(got, 0.0);
  }
}

TEST(Vec3, RotateByThenBetweenIsTheTwoRotationsInTurn)
{
  // the contact law's one-division form of the spring's two rotations
  const Vec3 v{0.3, -2.0, 1.1};
  const Vec3 from = (1.0 / std::sqrt(3.0)) * Vec3{1, 1, 1};
  for (const Vec3 &to : {from, (1.0 / std::sqrt(2.0)) * Vec3{1, -1, 0}, Vec3{0, 0, 1}}) {
    for (const Vec3 &phi : {Vec3{}, Vec3{1e-6, 0, 2e-6}, Vec3{0.1, -0.2, 0.05}}) {
      const Vec3 both = pkddem::rotate_by_then_between(v, phi, from, to);
      const Vec3 in_turn = pkddem::rotate_between(pkddem::rotate_by(v, phi), from, to);
      EXPECT_NEAR(pkddem::norm(both - in_turn), 0.0, kRoundoff);
    }
  }
}
