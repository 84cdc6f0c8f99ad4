// Walls as triangles for viewers (core/wall_tessellation.h): every point lies on its wall's
// analytic surface, the areas converge to the analytic areas, moved walls are moved, and the
// VTK file holds what was tessellated.
#include "core/wall_tessellation.h"
#include "core/wall_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace pkddem;

namespace {

constexpr double kPi = 3.14159265358979323846;
const Vec3 kLo{-1.0, -1.0, -1.0}, kHi{2.0, 1.0, 3.0};    // the clipping box

WallGeometry geometry(WallType type)
{
  WallGeometry g;
  g.type = type;
  g.origin = {0.1, -0.2, 0.3};
  g.orient = {1.0, 2.0, 2.0};
  normalize_wall(g);
  g.radius = 0.7;
  return g;
}

// the walls of every type, with radii, holes, taper and opening
std::vector<WallGeometry> all_walls()
{
  std::vector<WallGeometry> out;
  out.push_back(geometry(WallType::Plane));
  WallGeometry disk = geometry(WallType::Disk);
  out.push_back(disk);
  disk.hole_radius = 0.3;
  out.push_back(disk);
  WallGeometry rect = geometry(WallType::Rectangle);
  rect.vertex1 = {0.5, 0.0, 0.0};
  rect.vertex2 = {0.0, 0.3, 0.4};
  rect.orient = cross(rect.vertex1, rect.vertex2);    // (parse_wall's default)
  normalize_wall(rect);
  out.push_back(rect);
  WallGeometry tri = rect;
  tri.type = WallType::Triangle;
  tri.vertex2 = {0.2, 0.3, 0.4};
  tri.orient = cross(tri.vertex1, tri.vertex2);
  normalize_wall(tri);
  out.push_back(tri);
  out.push_back(geometry(WallType::CylinderInfinite));
  WallGeometry cyl = geometry(WallType::CylinderFinite);
  cyl.length = 1.5;
  out.push_back(cyl);
  cyl.taper = 0.4;
  out.push_back(cyl);
  WallGeometry shell = geometry(WallType::Shell);
  out.push_back(shell);
  shell.open_angle = 100.0 * kPi / 180.0;
  out.push_back(shell);
  return out;
}

Tessellation tessellated(const WallGeometry &g, int segments = kTessellationSegments,
                         double azimuth = 0.0)
{
  Tessellation t;
  tessellate_geometry(g, azimuth, kLo, kHi, 7, t, segments);
  return t;
}

// the analytic area of a bounded wall
double analytic_area(const WallGeometry &g)
{
  switch (g.type) {
    case WallType::Disk: return kPi * (g.radius * g.radius - g.hole_radius * g.hole_radius);
    case WallType::Rectangle: return norm(g.vertex1) * norm(g.vertex2);
    case WallType::Triangle: return 0.5 * norm(cross(g.vertex1, g.vertex2));
    case WallType::CylinderFinite: {
      const double r1 = g.radius * (1 + g.taper), r2 = g.radius * (1 - g.taper);
      return kPi * (r1 + r2) * std::sqrt(g.length * g.length + (r1 - r2) * (r1 - r2));
    }
    case WallType::Shell:
      return 2.0 * kPi * g.radius * g.radius * (1.0 + std::cos(0.5 * g.open_angle));
    default: return -1.0;
  }
}

}    // namespace

TEST(WallTessellation, PointsLieOnTheAnalyticSurface)
{
  for (const WallGeometry &g : all_walls()) {
    SCOPED_TRACE(static_cast<int>(g.type));
    const Tessellation t = tessellated(g, 64, 0.3);
    ASSERT_GT(t.triangles.size(), 0u);
    EXPECT_EQ(t.wall.size(), t.triangles.size());
    for (int w : t.wall) EXPECT_EQ(w, 7);
    for (const Vec3 &p : t.points) EXPECT_LT(wall_distance(g, p), 1e-15 * 8);
    for (const auto &tri : t.triangles)
      for (int k : tri) {
        EXPECT_GE(k, 0);
        EXPECT_LT(k, static_cast<int>(t.points.size()));
      }
  }
}

TEST(WallTessellation, AreasConvergeToTheAnalyticAreas)
{
  for (const WallGeometry &g : all_walls()) {
    const double exact = analytic_area(g);
    if (exact < 0.0) continue;
    SCOPED_TRACE(static_cast<int>(g.type));
    const double coarse = std::fabs(tessellated(g, 16).area() - exact) / exact;
    const double fine = std::fabs(tessellated(g, 256).area() - exact) / exact;
    if (g.type == WallType::Rectangle || g.type == WallType::Triangle) {
      EXPECT_LT(fine, 1e-14);
      continue;
    }
    // second order: 16 times the segments, about 256 times closer
    EXPECT_LT(fine, 2e-4);
    EXPECT_LT(fine, coarse / 100.0);
  }
}

TEST(WallTessellation, PlaneIsItsCutThroughTheBox)
{
  // z = 0.5 through [-1,2]x[-1,1]x[-1,3]: the 3 x 2 rectangle, its points on the box faces
  WallGeometry g;
  g.origin = {0, 0, 0.5};
  Tessellation t = tessellated(g);
  EXPECT_NEAR(t.area(), 6.0, 1e-14);
  // a plane through the box centre with normal (1,1,0) in the unit cube: a 1 x sqrt 2 rectangle
  g.origin = {0.5, 0.5, 0.5};
  g.orient = {1, 1, 0};
  normalize_wall(g);
  Tessellation c;
  tessellate_geometry(g, 0.0, {0, 0, 0}, {1, 1, 1}, 1, c);
  EXPECT_NEAR(c.area(), std::sqrt(2.0), 1e-14);
  for (const Vec3 &p : c.points) {
    EXPECT_LT(std::fabs(dot(p - g.origin, g.orient)), 1e-15);
    EXPECT_GE(p.x, -1e-15);
    EXPECT_LE(p.x, 1 + 1e-15);
  }
  // a floor on the box's face: the face
  g.origin = {0, 0, 0};
  g.orient = {0, 0, 1};
  Tessellation f;
  tessellate_geometry(g, 0.0, {0, 0, 0}, {1, 2, 1}, 1, f);
  EXPECT_NEAR(f.area(), 2.0, 1e-15);
  // a plane that misses the box: a square of the box's diagonal (3) about the box centre's
  // projection
  g.origin = {0, 0, 5};
  Tessellation m;
  tessellate_geometry(g, 0.0, {0, 0, 0}, {1, 2, 2}, 1, m);
  EXPECT_NEAR(m.area(), 9.0, 1e-13);
  for (const Vec3 &p : m.points) EXPECT_EQ(p.z, 5.0);
}

TEST(WallTessellation, InfiniteCylinderSpansTheBox)
{
  WallGeometry g;
  g.type = WallType::CylinderInfinite;
  g.origin = {0.5, 0.5, 7.0};
  g.orient = {0, 0, 1};
  g.radius = 0.25;
  Tessellation t;
  tessellate_geometry(g, 0.0, {0, 0, -1}, {1, 1, 2}, 1, t);
  double zlo = 1e300, zhi = -1e300;
  for (const Vec3 &p : t.points) {
    zlo = std::min(zlo, p.z);
    zhi = std::max(zhi, p.z);
  }
  EXPECT_EQ(zlo, -1.0);
  EXPECT_EQ(zhi, 2.0);
  EXPECT_NEAR(t.area(), 2 * kPi * 0.25 * 3.0, 2e-3 * 2 * kPi * 0.25 * 3.0);
}

TEST(WallTessellation, MovedWallsAreMoved)
{
  for (const WallGeometry &g : all_walls()) {
    SCOPED_TRACE(static_cast<int>(g.type));
    WallSpec w;
    w.geometry = g;
    w.motion.velocity = {0.3, -0.1, 0.2};
    w.motion.osc_ampl = 0.05;
    w.motion.osc_freq = 2.0;
    w.motion.osc_phase = 0.4;
    w.motion.osc_vec = {0, 0, 1};
    const double t = 0.37;
    const Vec3 shift = t * w.motion.velocity +
        (0.05 * (std::sin(2 * kPi * 2.0 * t + 0.4) - std::sin(0.4))) * w.motion.osc_vec;
    Tessellation at0, at_t;
    tessellate_wall(w, 0.0, kLo, kHi, 1, at0);
    tessellate_wall(w, t, kLo, kHi, 1, at_t);
    if (g.type == WallType::Plane || g.type == WallType::CylinderInfinite) {
      // clipped to the same box: on the moved surface
      for (const Vec3 &p : at_t.points) EXPECT_LT(wall_distance(wall_at(w, t), p), 1e-14);
      continue;
    }
    ASSERT_EQ(at0.points.size(), at_t.points.size());
    for (std::size_t k = 0; k < at0.points.size(); k++) {
      const Vec3 d = at_t.points[k] - at0.points[k] - shift;
      EXPECT_LT(norm(d), 1e-15 * 8);
    }
  }
}

TEST(WallTessellation, SpinTurnsTheSymmetricShapesAndTheEdges)
{
  WallSpec w;
  w.geometry = geometry(WallType::Disk);
  w.motion.ang_speed = 2.0;
  const double t = 0.25;    // half a radian
  Tessellation at0, at_t;
  tessellate_wall(w, 0.0, kLo, kHi, 1, at0);
  tessellate_wall(w, t, kLo, kHi, 1, at_t);
  const Vec3 &c = w.geometry.origin, &n = w.geometry.orient;
  const Vec3 a = at0.points[0] - c, b = at_t.points[0] - c;    // the first rim point
  EXPECT_NEAR(std::atan2(dot(cross(a, b), n), dot(a, b)), 0.5, 1e-14);
  for (const Vec3 &p : at_t.points) EXPECT_LT(wall_distance(w.geometry, p), 1e-14);
  // a rectangle's edges turn about orient through its corner
  w.geometry = all_walls()[3];
  Tessellation r0, rt;
  tessellate_wall(w, 0.0, kLo, kHi, 1, r0);
  tessellate_wall(w, t, kLo, kHi, 1, rt);
  const Vec3 e0 = r0.points[1] - r0.points[0], et = rt.points[1] - rt.points[0];
  const Vec3 axis = w.geometry.orient;
  EXPECT_NEAR(std::atan2(dot(cross(e0, et), axis), dot(e0, et)), 0.5, 1e-14);
  EXPECT_EQ(norm(rt.points[0] - r0.points[0]), 0.0);
}

TEST(WallTessellation, MeshIsItsFacetsShifted)
{
  MeshSurface mesh;
  const std::vector<std::array<Vec3, 3>> tri = {
      {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}}, {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}}};
  ASSERT_EQ(mesh.build(tri), "");
  Tessellation t;
  WallPose shifted;
  shifted.pivot = {0, 0, 0.5};
  tessellate_mesh(mesh, shifted, 3, t);
  EXPECT_EQ(t.points.size(), 4u);    // welded
  EXPECT_EQ(t.triangles.size(), 2u);
  EXPECT_NEAR(t.area(), 1.0, 1e-15);
  for (const Vec3 &p : t.points) EXPECT_EQ(p.z, 0.5);
  for (int w : t.wall) EXPECT_EQ(w, 3);
  // turned a quarter about z through (1, 0, 0): (0, 1, 0) goes to (0, -1, 0)... from the pivot
  WallPose turned;
  turned.pivot0 = turned.pivot = {1, 0, 0};
  turned.angle = 0.5 * 3.14159265358979323846;
  Tessellation r;
  tessellate_mesh(mesh, turned, 3, r);
  ASSERT_EQ(r.points.size(), 4u);
  for (std::size_t v = 0; v < 4; v++) {
    const Vec3 p = mesh.vertex(static_cast<int>(v));
    const Vec3 want{1.0 - p.y, p.x - 1.0, p.z};
    EXPECT_NEAR(norm(r.points[v] - want), 0.0, 1e-15) << v;
  }
  EXPECT_NEAR(r.area(), 1.0, 1e-15);
}

TEST(WallPose, TurnsAndShiftsAndGoesBack)
{
  WallSpec spin;
  spin.geometry.origin = {1, 2, 3};
  spin.geometry.orient = (1.0 / std::sqrt(3.0)) * Vec3{1, 1, 1};
  spin.motion.velocity = {0.5, 0, 0};
  spin.motion.ang_speed = 0.7;
  const WallPose pose = wall_pose_at(spin, 2.0);
  EXPECT_EQ(pose.pivot.x, 2.0);
  EXPECT_NEAR(pose.angle, 1.4, 1e-15);
  const Vec3 x{0.3, -2.0, 5.0};
  EXPECT_NEAR(norm(pose.from_body(pose.to_body(x)) - x), 0.0, 1e-14);
  // a point on the axis through the pivot only moves with the pivot
  const Vec3 on_axis = spin.geometry.origin + 2.0 * spin.geometry.orient;
  EXPECT_NEAR(norm(pose.from_body(on_axis) - (on_axis + Vec3{1.0, 0, 0})), 0.0, 1e-14);
  // distances from the pivot are kept, and a direction turns as a difference of points
  const Vec3 a{0, 0, 0}, b{1, -1, 2};
  EXPECT_NEAR(norm(pose.from_body(b) - pose.from_body(a)), norm(b - a), 1e-14);
  EXPECT_NEAR(norm(pose.turn(b - a) - (pose.from_body(b) - pose.from_body(a))), 0.0, 1e-14);
  // without spin, a shift only
  spin.motion.ang_speed = 0.0;
  const WallPose still = wall_pose_at(spin, 2.0);
  EXPECT_EQ(still.turn(b).x, b.x);
  EXPECT_EQ(still.from_body(a).x, 1.0);
}

TEST(WallTessellation, VtkFileHoldsTheTriangles)
{
  EXPECT_EQ(vtk_file_name("walls.*.vtk", 1200), "walls.1200.vtk");
  EXPECT_EQ(vtk_file_name("walls.vtk", 5), "walls.vtk");
  Tessellation t;
  tessellate_geometry(all_walls()[3], 0.0, kLo, kHi, 1, t);
  tessellate_geometry(all_walls()[4], 0.0, kLo, kHi, 2, t);
  const std::string path = ::testing::TempDir() + "walls.vtk";
  ASSERT_EQ(write_vtk_polydata(path, "two\nwalls", t), "");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "# vtk DataFile Version 3.0");
  std::getline(in, line);
  EXPECT_EQ(line, "two walls");
  std::string word;
  std::size_t count = 0;
  in >> word >> word >> word;    // ASCII DATASET POLYDATA
  EXPECT_EQ(word, "POLYDATA");
  in >> word >> count >> word;
  ASSERT_EQ(count, 7u);
  for (std::size_t k = 0; k < count; k++) {
    Vec3 p;
    in >> p.x >> p.y >> p.z;
    EXPECT_EQ(p.x, t.points[k].x);    // (17 digits: the same doubles)
    EXPECT_EQ(p.z, t.points[k].z);
  }
  std::size_t size = 0;
  in >> word >> count >> size;
  EXPECT_EQ(word, "POLYGONS");
  EXPECT_EQ(count, 3u);
  EXPECT_EQ(size, 12u);
  for (std::size_t k = 0; k < 4 * count; k++) in >> word;
  in >> word >> count;
  EXPECT_EQ(word, "CELL_DATA");
  std::getline(in, line);
  std::getline(in, line);
  EXPECT_EQ(line, "SCALARS wall int 1");
  std::getline(in, line);
  int w[3];
  in >> w[0] >> w[1] >> w[2];
  EXPECT_EQ(w[0], 1);
  EXPECT_EQ(w[1], 1);
  EXPECT_EQ(w[2], 2);
  EXPECT_NE(write_vtk_polydata("/nonexistent-dir/x.vtk", "", t), "");
}
