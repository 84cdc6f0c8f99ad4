// Mesh walls: topology, the one-contact-per-surface rule, the grid search and the
// per-atom contact slots of core/mesh_surface.h.
#include "core/mesh_surface.h"
#include "core/wall_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pkddem;

namespace {

using Tri = std::array<Vec3, 3>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-12;

void expect_vec(const Vec3 &got, const Vec3 &want, double tol = kTol)
{
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

// a quad a b c d (in order) as two triangles, split along a-c
void quad(std::vector<Tri> &out, const Vec3 &a, const Vec3 &b, const Vec3 &c, const Vec3 &d)
{
  out.push_back({a, b, c});
  out.push_back({a, c, d});
}

// the square [0, size]^2 of z = 0 in n x n cells, each split along the same diagonal: inner
// vertices are shared by 6 facets
std::vector<Tri> flat_grid(int n, double size)
{
  std::vector<Tri> t;
  const double h = size / n;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      quad(t, {i * h, j * h, 0}, {(i + 1) * h, j * h, 0}, {(i + 1) * h, (j + 1) * h, 0},
           {i * h, (j + 1) * h, 0});
  return t;
}

MeshSurface mesh_of(const std::vector<Tri> &t)
{
  MeshSurface m;
  EXPECT_EQ(m.build(t), "");
  return m;
}

// the unit cube's 12 facets, each face split along a diagonal through its centre
std::vector<Tri> cube()
{
  std::vector<Tri> t;
  const Vec3 p[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                     {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  quad(t, p[0], p[3], p[2], p[1]);
  quad(t, p[4], p[5], p[6], p[7]);
  quad(t, p[0], p[1], p[5], p[4]);
  quad(t, p[1], p[2], p[6], p[5]);
  quad(t, p[2], p[3], p[7], p[6]);
  quad(t, p[3], p[0], p[4], p[7]);
  return t;
}

// a closed cylinder about z through the origin: n sides of two facets each, fan caps
std::vector<Tri> cylinder(int n, double radius, double length)
{
  std::vector<Tri> t;
  const double h = 0.5 * length;
  auto rim = [&](int k, double z) {
    const double phi = 2.0 * kPi * k / n;
    return Vec3{radius * std::cos(phi), radius * std::sin(phi), z};
  };
  for (int k = 0; k < n; k++) {
    quad(t, rim(k, -h), rim(k + 1, -h), rim(k + 1, h), rim(k, h));
    t.push_back({Vec3{0, 0, -h}, rim(k + 1, -h), rim(k, -h)});
    t.push_back({Vec3{0, 0, h}, rim(k, h), rim(k + 1, h)});
  }
  return t;
}

}    // namespace

TEST(MeshSurface, WeldsSharedCornersAndLinksEdges)
{
  const MeshSurface m = mesh_of(flat_grid(10, 10.0));
  EXPECT_EQ(m.facet_count(), 200u);
  EXPECT_EQ(m.vertex_count(), 121u);
  EXPECT_EQ(m.edge_count(), 320u);    // 2 * 10 * 11 grid lines + 100 diagonals
  int interior_edges = 0;
  for (std::size_t e = 0; e < m.edge_count(); e++) interior_edges += m.edge(e).facets.size() == 2;
  EXPECT_EQ(interior_edges, 320 - 40);
  // corners a little apart (an STL written in single precision) are still one vertex
  std::vector<Tri> t = flat_grid(1, 1.0);
  t[1][1] = t[1][1] + Vec3{1e-9, -1e-9, 0};
  MeshSurface welded;
  ASSERT_EQ(welded.build(t), "");
  EXPECT_EQ(welded.vertex_count(), 4u);
  EXPECT_EQ(welded.edge_count(), 5u);
  // a facet given twice and one collapsed by the weld are dropped
  t.push_back(t[0]);
  t.push_back({Vec3{0, 0, 0}, Vec3{1e-9, 0, 0}, Vec3{0, 1, 0}});
  ASSERT_EQ(welded.build(t), "");
  EXPECT_EQ(welded.facet_count(), 2u);
  EXPECT_NE(welded.build({}), "");
}

// A flat square of two triangles is the plane: one contact, the plane's overlap and normal,
// for a sphere anywhere over it (inside a facet, on the diagonal, on a vertex, on the border).
TEST(MeshSurface, FlatSquareIsThePlane)
{
  const MeshSurface m = mesh_of(flat_grid(1, 1.0));
  const double r = 0.1, h = 0.07;
  std::vector<Vec3> spots = {{0.3, 0.6, 0}, {0.5, 0.5, 0}, {0, 0, 0},    {1, 1, 0},
                             {1, 0, 0},     {0, 1, 0},     {0.5, 0, 0}, {0.25, 0.25, 0}};
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 500; k++) spots.push_back({u(rng), u(rng), 0});
  std::vector<MeshContact> found;
  for (const Vec3 &s : spots) {
    for (double side : {1.0, -1.0}) {
      m.contacts(s + Vec3{0, 0, side * h}, r, found);
      ASSERT_EQ(found.size(), 1u) << s.x << " " << s.y;
      EXPECT_NEAR(found[0].overlap, r - h, kTol);
      expect_vec(found[0].normal, {0, 0, side});
    }
  }
  // on the diagonal both facets find the same edge, at a shared vertex the same vertex: the
  // deduplication is what makes them one
  m.contacts_without_dedup({0.5, 0.5, h}, r, found);
  EXPECT_EQ(found.size(), 2u);
  m.contacts_without_dedup({0, 0, h}, r, found);
  EXPECT_EQ(found.size(), 2u);
  // beyond the border: the edge, along the direction to it
  m.contacts({1.05, 0.5, 0.07}, r, found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].feature.kind, MeshFeatureKind::Edge);
  EXPECT_NEAR(found[0].overlap, r - std::hypot(0.05, 0.07), kTol);
  m.contacts({0.3, 0.6, r + 1e-3}, r, found);
  EXPECT_TRUE(found.empty());
}

TEST(MeshSurface, FlatGridIsThePlaneAtEveryVertexEdgeAndFacet)
{
  const MeshSurface m = mesh_of(flat_grid(10, 10.0));
  // vertex (5, 5) is shared by 6 facets
  int at_centre = 0;
  for (std::size_t f = 0; f < m.facet_count(); f++)
    for (int v : m.facet(f).vertex) at_centre += norm(m.vertex(v) - Vec3{5, 5, 0}) == 0.0;
  EXPECT_EQ(at_centre, 6);
  const double r = 0.3, h = 0.2;
  std::vector<Vec3> spots;
  for (int i = 0; i <= 10; i++)
    for (int j = 0; j <= 10; j++)
      for (double t : {0.0, 0.5, 1e-9, 1e-13})
        for (const Vec3 &d : {Vec3{1, 1, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{-1, 0.3, 0}})
          spots.push_back(Vec3{double(i), double(j), 0} + t * d);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int k = 0; k < 3000; k++) spots.push_back({u(rng), u(rng), 0});
  std::vector<MeshContact> found;
  int dedup_needed = 0;
  for (const Vec3 &s : spots) {
    if (s.x > 10.0 || s.y > 10.0 || s.x < 0.0 || s.y < 0.0) continue;
    m.contacts(s + Vec3{0, 0, h}, r, found);
    ASSERT_EQ(found.size(), 1u) << s.x << " " << s.y;
    EXPECT_NEAR(found[0].overlap, r - h, kTol);
    // (within round-off of a vertex or edge, 1e-12 of the mesh's size, the normal points to
    // it: tilted by up to 1e-11 / h)
    expect_vec(found[0].normal, {0, 0, 1}, 1e-10);
    m.contacts_without_dedup(s + Vec3{0, 0, h}, r, found);
    dedup_needed += found.size() > 1;
  }
  EXPECT_GT(dedup_needed, 100);
}

// A convex ridge: one contact, on the edge, its normal from the edge to the centre.
TEST(MeshSurface, ConvexRidgeGivesOneEdgeContact)
{
  const double slope = std::tan(30.0 * kPi / 180.0);
  std::vector<Tri> t;
  quad(t, {-1, 0, 0}, {-1, 1, -slope}, {1, 1, -slope}, {1, 0, 0});
  quad(t, {-1, 0, 0}, {1, 0, 0}, {1, -1, -slope}, {-1, -1, -slope});
  const MeshSurface m = mesh_of(t);
  const double r = 0.5;
  std::vector<MeshContact> found;
  for (const Vec3 &c : {Vec3{0.2, 0, 0.4}, Vec3{-0.3, 0.1, 0.4}, Vec3{0.1, -0.15, 0.38}}) {
    m.contacts(c, r, found);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].feature.kind, MeshFeatureKind::Edge);
    const Vec3 to_centre{0, c.y, c.z};
    EXPECT_NEAR(found[0].overlap, r - norm(to_centre), kTol);
    expect_vec(found[0].normal, (1.0 / norm(to_centre)) * to_centre);
  }
  // over one face, near the ridge: that face only (the other's nearest point, the ridge, is
  // inside this face's region)
  const Vec3 n{0, std::sin(kPi / 6), std::cos(kPi / 6)};
  const Vec3 c = Vec3{0.1, 0.3, -0.3 * slope} + 0.42 * n;
  m.contacts(c, r, found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].feature.kind, MeshFeatureKind::Face);
  EXPECT_NEAR(found[0].overlap, r - 0.42, kTol);
  expect_vec(found[0].normal, n);
}

// Outside a cube: exactly one contact anywhere, with the box's exact distance (corner, edge
// or face), and at a corner the vertex's direction.
TEST(MeshSurface, CubeFromOutsideIsTheBox)
{
  const MeshSurface m = mesh_of(cube());
  const double r = 0.4;
  std::vector<MeshContact> found;
  const Vec3 diag = (1.0 / std::sqrt(3.0)) * Vec3{1, 1, 1};
  m.contacts(Vec3{1, 1, 1} + 0.3 * diag, r, found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].feature.kind, MeshFeatureKind::Vertex);
  EXPECT_NEAR(found[0].overlap, 0.1, kTol);
  expect_vec(found[0].normal, diag);
  m.contacts({0.5, 1.2, 1.2}, r, found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].feature.kind, MeshFeatureKind::Edge);
  expect_vec(found[0].normal, (1.0 / std::sqrt(2.0)) * Vec3{0, 1, 1});
  m.contacts({0.5, 0.5, 1.3}, r, found);    // over a face's diagonal
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].overlap, 0.1, kTol);

  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-0.45, 1.45);
  int tested = 0;
  for (int k = 0; k < 20000; k++) {
    const Vec3 c{u(rng), u(rng), u(rng)};
    const Vec3 out{std::max(0.0, std::fabs(c.x - 0.5) - 0.5),
                   std::max(0.0, std::fabs(c.y - 0.5) - 0.5),
                   std::max(0.0, std::fabs(c.z - 0.5) - 0.5)};
    const double d = norm(out);
    if (d == 0.0 || d > r - 1e-6) continue;
    m.contacts(c, r, found);
    ASSERT_EQ(found.size(), 1u) << c.x << " " << c.y << " " << c.z;
    EXPECT_NEAR(found[0].overlap, r - d, kTol);
    tested++;
  }
  EXPECT_GT(tested, 2000);
}

// A concave 90-degree corner: one contact per face.
TEST(MeshSurface, ConcaveCornerGivesOneContactPerFace)
{
  std::vector<Tri> t;
  quad(t, {0, -1, 0}, {2, -1, 0}, {2, 1, 0}, {0, 1, 0});    // floor
  quad(t, {0, -1, 0}, {0, 1, 0}, {0, 1, 2}, {0, -1, 2});    // wall
  const MeshSurface m = mesh_of(t);
  std::vector<MeshContact> found;
  m.contacts({0.45, 0.2, 0.45}, 0.5, found);
  ASSERT_EQ(found.size(), 2u);
  for (const MeshContact &c : found) {
    EXPECT_EQ(c.feature.kind, MeshFeatureKind::Face);
    EXPECT_NEAR(c.overlap, 0.05, kTol);
  }
  expect_vec(found[0].normal + found[1].normal, {1, 0, 1});
}

// A closed 64-facet cylinder against cylinder-finite: one contact inside (where two facets
// meet at a concave crease of 5.6 degrees) and outside, the overlap within the faceting error
// R (1 - cos(pi/64)) and the normal within pi/64 of the analytic one.
TEST(MeshSurface, FacetedCylinderIsTheCylinderWithinFacetingError)
{
  const int n = 64;
  const double R = 1.0, L = 2.0, r = 0.1;
  const MeshSurface m = mesh_of(cylinder(n, R, L));
  WallGeometry analytic;
  analytic.type = WallType::CylinderFinite;
  analytic.radius = R;
  analytic.length = L;
  const double faceting = R * (1.0 - std::cos(kPi / n));
  std::mt19937_64 rng(64);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<MeshContact> found;
  double worst_overlap = 0.0, worst_angle = 0.0;
  for (int k = 0; k < 4000; k++) {
    const double phi = 2.0 * kPi * u(rng), z = -0.6 + 1.2 * u(rng);
    const double depth = 0.005 + 0.03 * u(rng);
    const double rho = (k % 2 == 0) ? R - r + depth : R + r - depth;    // inside, outside
    const Vec3 c{rho * std::cos(phi), rho * std::sin(phi), z};
    WallContact want;
    ASSERT_TRUE(wall_contact(analytic, c, r, want));
    m.contacts(c, r, found);
    ASSERT_EQ(found.size(), 1u) << "phi " << phi << " rho " << rho;
    worst_overlap = std::max(worst_overlap, std::fabs(found[0].overlap - want.overlap));
    const double cos = std::min(1.0, dot(found[0].normal, want.normal));
    worst_angle = std::max(worst_angle, std::acos(cos));
  }
  EXPECT_LE(worst_overlap, faceting + kTol);
  EXPECT_LE(worst_angle, kPi / n + 1e-9);
  std::printf("64-facet cylinder: worst overlap error %.3g (faceting error %.3g), worst normal "
              "angle %.3g rad (pi/64 = %.3g)\n", worst_overlap, faceting, worst_angle, kPi / n);
  // without merging the faces of a smooth patch, a sphere inside on a crease has two
  m.contacts_without_dedup({(R - r + 0.02) * std::cos(2 * kPi / n),
                            (R - r + 0.02) * std::sin(2 * kPi / n), 0.0}, r, found);
  EXPECT_EQ(found.size(), 2u);
  // the rim, a convex 90-degree edge between side and cap, from outside: one contact
  m.contacts({R + 0.05, 0.0, 0.5 * L + 0.05}, r, found);
  ASSERT_EQ(found.size(), 1u);
}

// An open cylinder cut into rings (as examples/sampler's horn): from inside, a sphere whose
// centre lies on the radial line through a vertex where a ring's edge meets a side's edge
// touches the two ring edges that end there (both pass the edge rule, 360/n degrees apart):
// one smooth surface, so one contact, there and at the rim, as anywhere else on the side.
TEST(MeshSurface, RingEdgesOfASmoothSideAreOneContact)
{
  const int n = 64, rings = 4;
  const double R = 1.0, L = 2.0, r = 0.1, depth = 0.01;
  std::vector<Tri> t;
  auto at = [&](int k, int ring) {
    const double phi = 2.0 * kPi * k / n;
    return Vec3{R * std::cos(phi), R * std::sin(phi), -0.5 * L + L * ring / rings};
  };
  for (int ring = 0; ring < rings; ring++)
    for (int k = 0; k < n; k++) quad(t, at(k, ring), at(k + 1, ring), at(k + 1, ring + 1), at(k, ring + 1));
  const MeshSurface m = mesh_of(t);
  std::vector<MeshContact> found;
  for (int ring = 0; ring <= rings; ring++) {
    const Vec3 v = at(3, ring);
    const double s = (R - r + depth) / R;
    const Vec3 c{s * v.x, s * v.y, v.z};
    m.contacts(c, r, found);
    ASSERT_EQ(found.size(), 1u) << "ring " << ring;
    // on the sides' planes, which lie R (1 - cos(pi/n)) inside the vertex
    EXPECT_NEAR(found[0].overlap, r - (r - depth) * std::cos(kPi / n), 1e-12) << "ring " << ring;
  }
}

TEST(MeshSurface, GridSearchFindsWhatBruteForceFinds)
{
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Tri> t;
  for (int k = 0; k < 400; k++) {
    const Vec3 a{u(rng), u(rng), u(rng)};
    const double s = 0.02 + 0.2 * u(rng);
    t.push_back({a, a + s * Vec3{u(rng), u(rng), u(rng) - 0.5},
                 a + s * Vec3{u(rng) - 0.5, u(rng), u(rng)}});
  }
  MeshSurface m = mesh_of(t);
  std::vector<int> grid, brute;
  for (double reach_built : {0.0, 0.05, 0.5}) {
    m.build_grid(reach_built);
    std::size_t total = 0;
    for (int k = 0; k < 2000; k++) {
      const Vec3 c{1.4 * u(rng) - 0.2, 1.4 * u(rng) - 0.2, 1.4 * u(rng) - 0.2};
      const double reach = 0.01 + 0.3 * u(rng);
      m.facets_near(c, reach, grid);
      m.facets_near_brute_force(c, reach, brute);
      ASSERT_EQ(grid, brute);
      total += grid.size();
    }
    EXPECT_GT(total, 2000u);
  }
  // a mesh on the grid's cell lines (facets end exactly on cell sides, where the grid keeps
  // each in one cell), spheres on those lines too
  MeshSurface flat = mesh_of(flat_grid(8, 0.32));
  flat.build_grid(0.04);
  for (int k = 0; k < 4000; k++) {
    const double step = 0.01;
    const Vec3 c{step * std::floor(40 * u(rng) - 4), step * std::floor(40 * u(rng) - 4),
                 step * std::floor(6 * u(rng) - 3)};
    const double reach = step * (1 + std::floor(6 * u(rng)));
    flat.facets_near(c, reach, grid);
    flat.facets_near_brute_force(c, reach, brute);
    ASSERT_EQ(grid, brute) << c.x << " " << c.y << " " << c.z << " " << reach;
  }
}

// A sphere sliding across a flat grid, through facets, edges and vertices: one contact, in one
// slot, whose spring and age go with it; a jump to a far feature starts afresh.
TEST(MeshSurface, HistoryFollowsASphereAcrossFacets)
{
  const MeshSurface m = mesh_of(flat_grid(10, 10.0));
  double slots[kMeshSlotsPerAtom * kMeshSlotDoubles] = {};
  std::vector<MeshContact> found;
  std::vector<int> slot_of;
  const double dt = 1e-3;
  int steps = 0, features_seen = 0;
  bool kinds_seen[4] = {false, false, false, false};
  MeshFeature last;
  struct Path {
    Vec3 start, dir;
    double step;
  };
  // across facets; along the diagonals (edges); along a grid line through vertices (exact
  // binary steps land on them)
  for (const Path &p : {Path{{0.5, 0.5, 0.2}, {1, 0.37, 0}, 0.01},
                        Path{{0.5, 0.5, 0.2}, {1, 1, 0}, 0.01},
                        Path{{0.5, 1.0, 0.2}, {1, 0, 0}, 0.125}}) {
    std::fill(std::begin(slots), std::end(slots), 0.0);
    steps = 0;
    for (double s = 0.0; s < 8.0; s += p.step) {
      const Vec3 c = p.start + (s / norm(p.dir)) * p.dir;
      m.contacts(c, 0.3, found);
      ASSERT_EQ(found.size(), 1u);
      ASSERT_TRUE(assign_mesh_slots(m, found, slots, kMeshSlotsPerAtom, slot_of));
      ASSERT_EQ(slot_of[0], 0);
      double *slot = slots + 2;
      SsdemHistory h = SsdemHistory::unpack(slot);
      EXPECT_NEAR(h.age, steps * dt, 1e-9);
      h.age += dt;
      h.normal = found[0].normal;
      h.spring = {1e-6, 0, 0};
      h.pack(slot);
      steps++;
      if (!(found[0].feature == last)) features_seen++;
      kinds_seen[static_cast<int>(found[0].feature.kind)] = true;
      last = found[0].feature;
    }
  }
  EXPECT_GT(features_seen, 40);    // it crossed many facets, edges and vertices
  EXPECT_TRUE(kinds_seen[1] && kinds_seen[2] && kinds_seen[3]);
  // a contact that jumps to a feature sharing no vertex with the last: a new history
  found[0].feature = {MeshFeatureKind::Face, 0};
  ASSERT_TRUE(assign_mesh_slots(m, found, slots, kMeshSlotsPerAtom, slot_of));
  EXPECT_EQ(SsdemHistory::unpack(slots + slot_of[0] * kMeshSlotDoubles + 2).age, 0.0);
  // no contact: the slots are free again
  ASSERT_TRUE(assign_mesh_slots(m, {}, slots, kMeshSlotsPerAtom, slot_of));
  for (double v : slots) EXPECT_EQ(v, 0.0);
  // more contacts than slots: refused, the slots unchanged
  std::vector<MeshContact> two(2, found[0]);
  two[1].feature = {MeshFeatureKind::Face, 150};
  EXPECT_FALSE(assign_mesh_slots(m, two, slots, 1, slot_of));
}

// Two contacts (a concave corner) keep their own slots as the sphere moves along the crease.
TEST(MeshSurface, TwoContactsKeepTheirSlots)
{
  std::vector<Tri> t;
  for (int k = 0; k < 4; k++) {
    quad(t, {0, double(k), 0}, {2, double(k), 0}, {2, k + 1.0, 0}, {0, k + 1.0, 0});
    quad(t, {0, double(k), 0}, {0, k + 1.0, 0}, {0, k + 1.0, 2}, {0, double(k), 2});
  }
  const MeshSurface m = mesh_of(t);
  double slots[kMeshSlotsPerAtom * kMeshSlotDoubles] = {};
  std::vector<MeshContact> found;
  std::vector<int> slot_of;
  int floor_slot = -1;
  for (double y = 0.3; y < 3.7; y += 0.05) {
    m.contacts({0.45, y, 0.45}, 0.5, found);
    ASSERT_EQ(found.size(), 2u);
    ASSERT_TRUE(assign_mesh_slots(m, found, slots, kMeshSlotsPerAtom, slot_of));
    if (floor_slot < 0) floor_slot = found[0].normal.z > 0.5 ? slot_of[0] : slot_of[1];
    for (int i = 0; i < 2; i++) {
      // the floor's contact stays in the slot it started in, and the wall's in the other
      const int want = found[i].normal.z > 0.5 ? floor_slot : 1 - floor_slot;
      ASSERT_EQ(slot_of[i], want) << y;
      double *slot = slots + slot_of[i] * kMeshSlotDoubles + 2;
      SsdemHistory h = SsdemHistory::unpack(slot);
      h.normal = found[i].normal;
      h.age += 1.0;
      h.pack(slot);
    }
  }
  EXPECT_EQ(SsdemHistory::unpack(slots + 2).age,
            SsdemHistory::unpack(slots + kMeshSlotDoubles + 2).age);
}
