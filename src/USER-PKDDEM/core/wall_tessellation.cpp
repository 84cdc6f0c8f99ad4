#include "wall_tessellation.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace pkddem {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Two unit vectors normal to unit n and to each other, (u, v, n) right-handed, turned by
// `azimuth` about n.
void basis(const Vec3 &n, double azimuth, Vec3 &u, Vec3 &v)
{
  const Vec3 least = (std::fabs(n.x) <= std::fabs(n.y) && std::fabs(n.x) <= std::fabs(n.z))
      ? Vec3{1, 0, 0}
      : (std::fabs(n.y) <= std::fabs(n.z) ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  const Vec3 p = cross(n, least);
  const Vec3 u0 = (1.0 / norm(p)) * p;
  const Vec3 v0 = cross(n, u0);
  const double c = std::cos(azimuth), s = std::sin(azimuth);
  u = c * u0 + s * v0;
  v = c * v0 - s * u0;
}

int add_point(Tessellation &out, const Vec3 &p)
{
  out.points.push_back(p);
  return static_cast<int>(out.points.size()) - 1;
}

void add_triangle(Tessellation &out, int a, int b, int c, int tag)
{
  out.triangles.push_back({a, b, c});
  out.wall.push_back(tag);
}

// A band between two rings of `n` points each (first indices a and b): 2n triangles.
void band(Tessellation &out, int a, int b, int n, int tag)
{
  for (int k = 0; k < n; k++) {
    const int k1 = (k + 1) % n;
    add_triangle(out, a + k, a + k1, b + k1, tag);
    add_triangle(out, a + k, b + k1, b + k, tag);
  }
}

// A ring of n points about `centre`, radius r, in the plane of u and v; returns its first index.
int ring(Tessellation &out, const Vec3 &centre, double r, const Vec3 &u, const Vec3 &v, int n)
{
  const int first = static_cast<int>(out.points.size());
  for (int k = 0; k < n; k++) {
    const double phi = 2.0 * kPi * k / n;
    add_point(out, centre + (r * std::cos(phi)) * u + (r * std::sin(phi)) * v);
  }
  return first;
}

// A fan of triangles from point `apex` to a ring of n points from `first`.
void fan(Tessellation &out, int apex, int first, int n, int tag)
{
  for (int k = 0; k < n; k++) add_triangle(out, apex, first + k, first + (k + 1) % n, tag);
}

void box_corners(const Vec3 &lo, const Vec3 &hi, Vec3 corner[8])
{
  for (int k = 0; k < 8; k++)
    corner[k] = {(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z};
}

void plane(const WallGeometry &g, const Vec3 &lo, const Vec3 &hi, int tag, Tessellation &out)
{
  const Vec3 n = g.orient;
  Vec3 corner[8];
  box_corners(lo, hi, corner);
  double d[8];
  for (int k = 0; k < 8; k++) d[k] = dot(corner[k] - g.origin, n);
  // where the plane cuts the box's 12 edges (corners k and k | bit, k without the bit)
  std::vector<Vec3> cut;
  for (int k = 0; k < 8; k++)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (k & bit) continue;
      const int j = k | bit;
      if (d[k] == 0.0) cut.push_back(corner[k]);
      if (d[j] == 0.0) cut.push_back(corner[j]);
      if ((d[k] < 0.0 && d[j] > 0.0) || (d[k] > 0.0 && d[j] < 0.0)) {
        const double s = d[k] / (d[k] - d[j]);
        cut.push_back(corner[k] + s * (corner[j] - corner[k]));
      }
    }
  const double diagonal = norm(hi - lo);
  const double merge = 1e-12 * (diagonal > 0.0 ? diagonal : 1.0);
  std::vector<Vec3> polygon;
  for (const Vec3 &p : cut)
    if (std::none_of(polygon.begin(), polygon.end(),
                     [&](const Vec3 &q) { return norm(p - q) <= merge; }))
      polygon.push_back(p);
  Vec3 u, v;
  basis(n, 0.0, u, v);
  if (polygon.size() < 3) {
    // the plane misses the box: a square of the box's diagonal (or of 1 for no box) about the
    // box centre's projection
    const Vec3 mid = 0.5 * (lo + hi);
    const Vec3 centre = mid - dot(mid - g.origin, n) * n;
    const double half = 0.5 * (diagonal > 0.0 ? diagonal : 1.0);
    polygon = {centre - half * u - half * v, centre + half * u - half * v,
               centre + half * u + half * v, centre - half * u + half * v};
  }
  // convex: its points in order of angle about their mean, a fan from the mean
  Vec3 mean{};
  for (const Vec3 &p : polygon) mean += p;
  mean = (1.0 / static_cast<double>(polygon.size())) * mean;
  mean -= dot(mean - g.origin, n) * n;    // (on the plane to round-off, as the cuts are)
  std::sort(polygon.begin(), polygon.end(), [&](const Vec3 &a, const Vec3 &b) {
    return std::atan2(dot(a - mean, v), dot(a - mean, u)) <
        std::atan2(dot(b - mean, v), dot(b - mean, u));
  });
  const int apex = add_point(out, mean);
  const int first = static_cast<int>(out.points.size());
  for (const Vec3 &p : polygon) add_point(out, p);
  fan(out, apex, first, static_cast<int>(polygon.size()), tag);
}

void disk(const WallGeometry &g, double azimuth, int segments, int tag, Tessellation &out)
{
  Vec3 u, v;
  basis(g.orient, azimuth, u, v);
  const int rim = ring(out, g.origin, g.radius, u, v, segments);
  if (g.hole_radius > 0.0) {
    band(out, ring(out, g.origin, g.hole_radius, u, v, segments), rim, segments, tag);
  } else {
    fan(out, add_point(out, g.origin), rim, segments, tag);
  }
}

void cylinder(const Vec3 &centre, const Vec3 &axis, double r_lo, double r_hi, double length,
              double azimuth, int segments, int tag, Tessellation &out)
{
  Vec3 u, v;
  basis(axis, azimuth, u, v);
  const int low = ring(out, centre - (0.5 * length) * axis, r_lo, u, v, segments);
  const int high = ring(out, centre + (0.5 * length) * axis, r_hi, u, v, segments);
  band(out, low, high, segments, tag);
}

// The shell's polar angle runs from the opening's rim (half the open angle from +orient) to
// the far pole; a closed shell starts at the near pole.
void shell(const WallGeometry &g, double azimuth, int segments, int tag, Tessellation &out)
{
  Vec3 u, v;
  basis(g.orient, azimuth, u, v);
  const double theta0 = 0.5 * g.open_angle;
  const int bands = std::max(2, static_cast<int>(std::ceil(0.5 * segments * (kPi - theta0) / kPi)));
  const bool closed = theta0 == 0.0;
  const Vec3 &n = g.orient;
  int previous = -1;    // first index of the last ring (or the near pole)
  for (int k = 0; k <= bands; k++) {
    if (k == bands) {
      fan(out, add_point(out, g.origin - g.radius * n), previous, segments, tag);
      break;
    }
    if (k == 0 && closed) {
      previous = add_point(out, g.origin + g.radius * n);
      continue;
    }
    const double theta = theta0 + (kPi - theta0) * k / bands;
    const int now = ring(out, g.origin + (g.radius * std::cos(theta)) * n,
                         g.radius * std::sin(theta), u, v, segments);
    if (k == 1 && closed) fan(out, previous, now, segments, tag);
    else if (k > 0) band(out, previous, now, segments, tag);
    previous = now;
  }
}

}    // namespace

double Tessellation::area() const
{
  double sum = 0.0;
  for (const auto &t : triangles)
    sum += 0.5 * norm(cross(points[t[1]] - points[t[0]], points[t[2]] - points[t[0]]));
  return sum;
}

void tessellate_geometry(const WallGeometry &g, double azimuth, const Vec3 &box_lo,
                         const Vec3 &box_hi, int tag, Tessellation &out, int segments)
{
  segments = std::max(segments, 3);
  switch (g.type) {
    case WallType::Plane: plane(g, box_lo, box_hi, tag, out); return;
    case WallType::Disk: disk(g, azimuth, segments, tag, out); return;
    case WallType::Rectangle: {
      const int a = add_point(out, g.origin);
      add_point(out, g.origin + g.vertex1);
      add_point(out, g.origin + g.vertex1 + g.vertex2);
      add_point(out, g.origin + g.vertex2);
      add_triangle(out, a, a + 1, a + 2, tag);
      add_triangle(out, a, a + 2, a + 3, tag);
      return;
    }
    case WallType::Triangle: {
      const int a = add_point(out, g.origin);
      add_point(out, g.origin + g.vertex1);
      add_point(out, g.origin + g.vertex2);
      add_triangle(out, a, a + 1, a + 2, tag);
      return;
    }
    case WallType::CylinderFinite:
      cylinder(g.origin, g.orient, g.radius * (1.0 + g.taper), g.radius * (1.0 - g.taper),
               g.length, azimuth, segments, tag, out);
      return;
    case WallType::CylinderInfinite: {
      // the axial range the box's corners span
      Vec3 corner[8];
      box_corners(box_lo, box_hi, corner);
      double lo = dot(corner[0] - g.origin, g.orient), hi = lo;
      for (const Vec3 &c : corner) {
        lo = std::min(lo, dot(c - g.origin, g.orient));
        hi = std::max(hi, dot(c - g.origin, g.orient));
      }
      if (!(hi > lo)) {
        lo = -g.radius;
        hi = g.radius;
      }
      cylinder(g.origin + (0.5 * (lo + hi)) * g.orient, g.orient, g.radius, g.radius, hi - lo,
               azimuth, segments, tag, out);
      return;
    }
    case WallType::Shell: shell(g, azimuth, segments, tag, out); return;
  }
}

void tessellate_wall(const WallSpec &wall, double t, const Vec3 &box_lo, const Vec3 &box_hi,
                     int tag, Tessellation &out, int segments)
{
  // (wall_at turns a rectangle's and triangle's edges; the others keep their shape, their
  // material turns)
  tessellate_geometry(wall_at(wall, t), wall.motion.ang_speed * t, box_lo, box_hi, tag, out,
                      segments);
}

void tessellate_mesh(const MeshSurface &mesh, const WallPose &pose, int tag, Tessellation &out)
{
  const int first = static_cast<int>(out.points.size());
  for (std::size_t v = 0; v < mesh.vertex_count(); v++)
    add_point(out, pose.from_body(mesh.vertex(static_cast<int>(v))));
  for (std::size_t f = 0; f < mesh.facet_count(); f++) {
    const auto &vertex = mesh.facet(static_cast<int>(f)).vertex;
    add_triangle(out, first + vertex[0], first + vertex[1], first + vertex[2], tag);
  }
}

std::string vtk_file_name(const std::string &pattern, long long step)
{
  std::string out;
  for (char c : pattern) {
    if (c == '*') out += std::to_string(step);
    else out += c;
  }
  return out;
}

std::string write_vtk_polydata(const std::string &path, const std::string &title,
                               const Tessellation &t)
{
  FILE *fp = std::fopen(path.c_str(), "w");
  if (!fp) return "cannot open " + path + " for writing: " + std::strerror(errno);
  std::string header = title;
  std::replace(header.begin(), header.end(), '\n', ' ');
  if (header.size() > 255) header.resize(255);    // (the format's limit)
  std::fprintf(fp, "# vtk DataFile Version 3.0\n%s\nASCII\nDATASET POLYDATA\n", header.c_str());
  std::fprintf(fp, "POINTS %zu double\n", t.points.size());
  for (const Vec3 &p : t.points) std::fprintf(fp, "%.17g %.17g %.17g\n", p.x, p.y, p.z);
  std::fprintf(fp, "POLYGONS %zu %zu\n", t.triangles.size(), 4 * t.triangles.size());
  for (const auto &tri : t.triangles) std::fprintf(fp, "3 %d %d %d\n", tri[0], tri[1], tri[2]);
  std::fprintf(fp, "CELL_DATA %zu\nSCALARS wall int 1\nLOOKUP_TABLE default\n",
               t.triangles.size());
  for (int w : t.wall) std::fprintf(fp, "%d\n", w);
  const bool failed = std::ferror(fp) != 0;
  if (std::fclose(fp) != 0 || failed) return "cannot write " + path + ": " + std::strerror(errno);
  return "";
}

}    // namespace pkddem
