#include "core/wall_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace pkddem;

namespace {

// Geometry of O(1) sizes after a few dozen flops: 1e-12 leaves room for round-off only.
constexpr double kTol = 1e-12;

void expect_vec(const Vec3 &got, const Vec3 &want, double tol = kTol)
{
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

WallGeometry wall(WallType type)
{
  WallGeometry w;
  w.type = type;
  return w;
}

}    // namespace

TEST(WallGeometry, PlaneFromEitherSideAndExactlyOnIt)
{
  auto w = wall(WallType::Plane);
  w.origin = {0, 0, 1};
  w.orient = {0, 0, 2};
  normalize_wall(w);
  ASSERT_EQ(check_wall(w), "");
  WallContact c;
  ASSERT_TRUE(wall_contact(w, {3, 4, 1.25}, 0.5, c));
  expect_vec(c.normal, {0, 0, 1});
  EXPECT_NEAR(c.overlap, 0.25, kTol);
  expect_vec(c.point, {3, 4, 1});
  ASSERT_TRUE(wall_contact(w, {3, 4, 0.9}, 0.5, c));
  expect_vec(c.normal, {0, 0, -1});    // two-sided
  EXPECT_FALSE(wall_contact(w, {0, 0, 1.6}, 0.5, c));
  // centre exactly on the plane (stock fix wall/gran zplane gives NaN here): orient, overlap R
  ASSERT_TRUE(wall_contact(w, {7, -2, 1}, 0.5, c));
  expect_vec(c.normal, {0, 0, 1});
  EXPECT_EQ(c.overlap, 0.5);
}

TEST(WallGeometry, DiskFaceRimAndHole)
{
  auto w = wall(WallType::Disk);
  w.radius = 1.0;
  w.hole_radius = 0.3;
  ASSERT_EQ(check_wall(w), "");
  WallContact c;
  ASSERT_TRUE(wall_contact(w, {0.5, 0, 0.1}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Face);
  expect_vec(c.normal, {0, 0, 1});
  // beyond the outer rim, level with the disk: pushed radially outward from the rim
  ASSERT_TRUE(wall_contact(w, {1.1, 0, 0}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Rim);
  expect_vec(c.normal, {1, 0, 0});
  EXPECT_NEAR(c.overlap, 0.1, kTol);
  // above the rim at 45 degrees
  ASSERT_TRUE(wall_contact(w, {1.1, 0, 0.1}, 0.2, c));
  expect_vec(c.normal, {std::sqrt(0.5), 0, std::sqrt(0.5)});
  // in the hole, near its rim: pushed towards the hole's centre
  ASSERT_TRUE(wall_contact(w, {0, 0.2, 0}, 0.15, c));
  EXPECT_EQ(c.feature, WallFeature::Rim);
  expect_vec(c.normal, {0, -1, 0});
  EXPECT_NEAR(c.overlap, 0.05, kTol);
  // small enough to fall through the hole's centre
  EXPECT_FALSE(wall_contact(w, {0, 0, 0}, 0.29, c));
  // exactly at the hole's centre, larger than the hole: a finite normal in the plane
  ASSERT_TRUE(wall_contact(w, {0, 0, 0}, 0.31, c));
  EXPECT_TRUE(std::isfinite(c.normal.x) && std::isfinite(c.overlap));
  EXPECT_NEAR(norm(c.normal), 1.0, kTol);
}

TEST(WallGeometry, RectangleFaceEdgesAndCorners)
{
  // the seed's slide: origin 0.5 0 0.2, vertex1 -0.6 0.6 0, vertex2 0.6 0.6 0
  auto w = wall(WallType::Rectangle);
  w.origin = {0.5, 0, 0.2};
  w.vertex1 = {-0.6, 0.6, 0};
  w.vertex2 = {0.6, 0.6, 0};
  ASSERT_EQ(check_wall(w), "");
  WallContact c;
  const Vec3 middle = w.origin + 0.5 * w.vertex1 + 0.5 * w.vertex2;
  ASSERT_TRUE(wall_contact(w, middle + Vec3{0, 0, 0.05}, 0.1, c));
  EXPECT_EQ(c.feature, WallFeature::Face);
  expect_vec(c.normal, {0, 0, 1});
  EXPECT_NEAR(c.overlap, 0.05, kTol);
  // past the edge along vertex1 (outside s = 1), level with the face
  const Vec3 e1 = (1.0 / norm(w.vertex1)) * w.vertex1;
  ASSERT_TRUE(wall_contact(w, w.origin + w.vertex1 + 0.5 * w.vertex2 + 0.05 * e1, 0.1, c));
  EXPECT_EQ(c.feature, WallFeature::Edge);
  expect_vec(c.normal, e1);
  // beyond the corner at the origin, along the diagonal away from the rectangle
  const Vec3 e2 = (1.0 / norm(w.vertex2)) * w.vertex2;
  const Vec3 out = (-1.0 / std::sqrt(2.0)) * (e1 + e2);
  ASSERT_TRUE(wall_contact(w, w.origin + 0.05 * out, 0.1, c));
  EXPECT_EQ(c.feature, WallFeature::Corner);
  expect_vec(c.point, w.origin);
  expect_vec(c.normal, out);
  EXPECT_NEAR(c.overlap, 0.05, kTol);
  auto skew = w;
  skew.vertex2 = {0.6, 0.5, 0};
  EXPECT_NE(check_wall(skew), "");
}

TEST(WallGeometry, TriangleRegions)
{
  auto w = wall(WallType::Triangle);
  w.vertex1 = {1, 0, 0};
  w.vertex2 = {0, 1, 0};
  ASSERT_EQ(check_wall(w), "");
  WallContact c;
  ASSERT_TRUE(wall_contact(w, {0.25, 0.25, -0.1}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Face);
  expect_vec(c.normal, {0, 0, -1});
  // beyond the hypotenuse
  ASSERT_TRUE(wall_contact(w, {0.6, 0.6, 0}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Edge);
  expect_vec(c.point, {0.5, 0.5, 0});
  expect_vec(c.normal, {std::sqrt(0.5), std::sqrt(0.5), 0});
  // beyond each corner
  ASSERT_TRUE(wall_contact(w, {1.1, -0.1, 0}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Corner);
  expect_vec(c.point, {1, 0, 0});
  ASSERT_TRUE(wall_contact(w, {-0.1, 1.1, 0}, 0.2, c));
  expect_vec(c.point, {0, 1, 0});
  ASSERT_TRUE(wall_contact(w, {-0.1, -0.1, 0.05}, 0.2, c));
  expect_vec(c.point, {0, 0, 0});
  // beyond the leg along x
  ASSERT_TRUE(wall_contact(w, {0.5, -0.1, 0}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Edge);
  expect_vec(c.normal, {0, -1, 0});
}

TEST(WallGeometry, InfiniteCylinderInsideOutsideAndOnTheAxis)
{
  auto w = wall(WallType::CylinderInfinite);
  w.origin = {1, 1, 0};
  w.orient = {0, 0, 1};
  w.radius = 2.0;
  WallContact c;
  ASSERT_TRUE(wall_contact(w, {2.9, 1, 5}, 0.2, c));    // inside, near the wall
  expect_vec(c.normal, {-1, 0, 0});
  EXPECT_NEAR(c.overlap, 0.1, kTol);
  ASSERT_TRUE(wall_contact(w, {1, 3.1, -4}, 0.2, c));    // outside
  expect_vec(c.normal, {0, 1, 0});
  EXPECT_FALSE(wall_contact(w, {1.5, 1, 0}, 0.2, c));
  // a sphere on the axis, wider than the cylinder: finite and documented, never NaN
  ASSERT_TRUE(wall_contact(w, {1, 1, 0}, 2.5, c));
  EXPECT_NEAR(norm(c.normal), 1.0, kTol);
  EXPECT_NEAR(dot(c.normal, w.orient), 0.0, kTol);
  EXPECT_NEAR(c.overlap, 0.5, kTol);
}

TEST(WallGeometry, FiniteCylinderWallRimsAndTaper)
{
  auto w = wall(WallType::CylinderFinite);
  w.orient = {0, 0, 1};
  w.radius = 1.0;
  w.length = 2.0;
  ASSERT_EQ(check_wall(w), "");
  WallContact c;
  ASSERT_TRUE(wall_contact(w, {0.9, 0, 0.5}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Face);
  expect_vec(c.normal, {-1, 0, 0});
  // just beyond the top rim, in line with the wall: pushed along the axis
  ASSERT_TRUE(wall_contact(w, {1.0, 0, 1.1}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Rim);
  expect_vec(c.normal, {0, 0, 1});
  EXPECT_NEAR(c.overlap, 0.1, kTol);
  EXPECT_FALSE(wall_contact(w, {0, 0, 1.5}, 0.2, c));    // past the open end
  // a funnel: taper 0.5 makes the radius 1.5 at the bottom and 0.5 at the top
  w.taper = 0.5;
  ASSERT_EQ(check_wall(w), "");
  ASSERT_TRUE(wall_contact(w, {0.5, 0, 1.05}, 0.1, c));
  EXPECT_EQ(c.feature, WallFeature::Rim);
  expect_vec(c.point, {0.5, 0, 1});
  // on the slanted face: the normal is normal to the generatrix (slope 1 radial per 2 axial)
  ASSERT_TRUE(wall_contact(w, {0.9, 0, 0}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Face);
  const Vec3 inward = (-1.0 / std::sqrt(1.25)) * Vec3{1, 0, 0.5};
  expect_vec(c.normal, inward);
  EXPECT_NEAR(c.overlap, 0.2 - 0.1 / std::sqrt(1.25), kTol);
}

TEST(WallGeometry, ShellFaceRimAndCentre)
{
  auto w = wall(WallType::Shell);
  w.orient = {0, 0, 1};
  w.radius = 1.0;
  w.open_angle = M_PI / 2;    // 90 degrees: an opening of half-angle 45 degrees about +z
  ASSERT_EQ(check_wall(w), "");
  WallContact c;
  ASSERT_TRUE(wall_contact(w, {0, 0, -0.9}, 0.2, c));    // inside, near the bottom
  EXPECT_EQ(c.feature, WallFeature::Face);
  expect_vec(c.normal, {0, 0, 1});
  EXPECT_NEAR(c.overlap, 0.1, kTol);
  // in the opening, near the axis: the nearest point is on the rim
  ASSERT_TRUE(wall_contact(w, {0.6, 0, 0.8}, 0.2, c));
  EXPECT_EQ(c.feature, WallFeature::Rim);
  expect_vec(c.point, {std::sqrt(0.5), 0, std::sqrt(0.5)});
  EXPECT_FALSE(wall_contact(w, {0, 0, 1.0}, 0.2, c));    // through the middle of the opening
  // a sphere at the centre, larger than the shell: the pole opposite the opening
  ASSERT_TRUE(wall_contact(w, {0, 0, 0}, 1.1, c));
  expect_vec(c.point, {0, 0, -1});
  expect_vec(c.normal, {0, 0, 1});
  EXPECT_NEAR(c.overlap, 0.1, kTol);
}

TEST(WallGeometry, BadGeometryIsNamed)
{
  auto w = wall(WallType::Disk);
  w.radius = 1;
  w.hole_radius = 1;
  EXPECT_NE(check_wall(w).find("hole-radius"), std::string::npos);
  w = wall(WallType::CylinderFinite);
  w.radius = 1;
  EXPECT_NE(check_wall(w).find("length"), std::string::npos);
  w.length = 1;
  w.taper = 1;
  EXPECT_NE(check_wall(w).find("taper"), std::string::npos);
  w = wall(WallType::Plane);
  w.orient = {0, 0, 0};
  EXPECT_NE(check_wall(w).find("orient"), std::string::npos);
  w = wall(WallType::Triangle);
  w.vertex1 = {1, 0, 0};
  w.vertex2 = {2, 0, 0};
  EXPECT_NE(check_wall(w).find("parallel"), std::string::npos);
}
