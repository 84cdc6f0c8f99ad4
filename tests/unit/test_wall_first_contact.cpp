#include "core/wall_first_contact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <sstream>

using namespace pkddem;

namespace {

std::vector<std::string> words(const std::string &text)
{
  std::istringstream in(text);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

}    // namespace

TEST(WallFirstContact, TimesForHardSpheres)
{
  const double tol = 1e-12;    // gap at the returned time; times then agree to tol / speed
  WallSpec plane;
  ASSERT_EQ(parse_wall(words("type plane origin 0 0 0 orient 0 0 1"), plane), "");
  // falling at 2 from height 1 with radius 0.1: touches at (1 - 0.1) / 2
  const double t = wall_first_contact(plane, 0.0, {0, 0, 1}, {0, 0, -2}, 0.1, 10.0, tol);
  EXPECT_NEAR(t, 0.45, 1e-11);
  EXPECT_LE(t, 0.45 + 1e-15);    // never past the contact
  EXPECT_EQ(wall_first_contact(plane, 0.0, {0, 0, 1}, {1, 0, 0}, 0.1, 10.0, tol), -1.0);
  EXPECT_EQ(wall_first_contact(plane, 0.0, {0, 0, 1}, {0, 0, -2}, 0.1, 0.4, tol), -1.0);
  EXPECT_EQ(wall_first_contact(plane, 0.0, {0, 0, 0.05}, {0, 0, 1}, 0.1, 1.0, tol), 0.0);

  // a plate rising at 0.5 under a resting sphere at height 1: (1 - 0.1) / 0.5
  WallSpec lift;
  ASSERT_EQ(parse_wall(words("type plane velocity 0 0 0.5"), lift), "");
  EXPECT_NEAR(wall_first_contact(lift, 0.0, {0, 0, 1}, {0, 0, 0}, 0.1, 10.0, tol), 1.8, 1e-11);

  // from inside a cylinder of radius 1, moving off-axis: |(0.5, 0) + t (0, 1)| = 1 - 0.2
  WallSpec drum;
  ASSERT_EQ(parse_wall(words("type cylinder-infinite orient 0 0 1 radius 1"), drum), "");
  EXPECT_NEAR(wall_first_contact(drum, 0.0, {0.5, 0, 3}, {0, 1, 0}, 0.2, 10.0, tol),
              std::sqrt(0.64 - 0.25), 1e-11);

  // past a rectangle's corner at the origin: |(-1, -1, 0) + t (1, 1.2, 0) - 0| = 0.3
  WallSpec plate;
  ASSERT_EQ(parse_wall(words("type rectangle vertex1 1 0 0 vertex2 0 1 0"), plate), "");
  const double a = 1 + 1.44, b = -2 * (1 + 1.2), c = 2 - 0.09;
  const double corner = (-b - std::sqrt(b * b - 4 * a * c)) / (2 * a);
  EXPECT_NEAR(wall_first_contact(plate, 0.0, {-1, -1, 0}, {1, 1.2, 0}, 0.3, 10.0, tol), corner,
              1e-10);
}
