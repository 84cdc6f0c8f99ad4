#include "wall_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pkddem {

namespace {

constexpr double kPi = 3.14159265358979323846;

// A unit vector normal to unit n, always the same one for the same n: the direction chosen
// for a centre on a cylinder's axis or at a shell's centre, where every direction is nearest.
Vec3 fixed_perpendicular(const Vec3 &n)
{
  const Vec3 least = (std::fabs(n.x) <= std::fabs(n.y) && std::fabs(n.x) <= std::fabs(n.z))
      ? Vec3{1, 0, 0}
      : (std::fabs(n.y) <= std::fabs(n.z) ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  const Vec3 p = cross(n, least);
  return (1.0 / norm(p)) * p;
}

// Fills `out` from the nearest point; `on_surface_normal` is used when the centre is exactly
// on the wall (no direction from the point to it).
bool finish(const Vec3 &point, const Vec3 &centre, double radius, const Vec3 &on_surface_normal,
            WallFeature feature, WallContact &out)
{
  const Vec3 gap = centre - point;
  const double dist_sq = norm2(gap);
  if (dist_sq >= radius * radius) return false;
  const double dist = std::sqrt(dist_sq);
  out.point = point;
  out.distance = dist;
  out.normal = dist > 0.0 ? (1.0 / dist) * gap : on_surface_normal;
  out.overlap = radius - dist;
  out.feature = feature;
  return true;
}

// A contact on a flat face with unit normal n, the centre at signed distance d from it: the
// normal is +-n exactly, also for a centre on the face (|d| = 0), where the direction from the
// rebuilt nearest point to the centre would be round-off.
bool finish_face(const Vec3 &centre, double radius, const Vec3 &n, double d, WallContact &out)
{
  const double dist = std::fabs(d);
  if (dist >= radius) return false;
  out.point = centre - d * n;
  out.normal = d >= 0.0 ? n : -n;
  out.distance = dist;
  out.overlap = radius - dist;
  out.feature = WallFeature::Face;
  return true;
}

// Nearest point of segment [a, b] (in a plane of (axial, radial) coordinates) to p; returns the
// segment parameter in [0, 1].
double nearest_on_segment(double pa, double pr, double aa, double ar, double ba, double br)
{
  const double da = ba - aa, dr = br - ar;
  const double len_sq = da * da + dr * dr;
  const double t = ((pa - aa) * da + (pr - ar) * dr) / len_sq;
  return std::clamp(t, 0.0, 1.0);
}

bool plane_contact(const WallGeometry &w, const Vec3 &c, double radius, WallContact &out)
{
  return finish_face(c, radius, w.orient, dot(c - w.origin, w.orient), out);
}

bool disk_contact(const WallGeometry &w, const Vec3 &c, double radius, WallContact &out)
{
  const double d = dot(c - w.origin, w.orient);
  const Vec3 in_plane = c - d * w.orient;
  const Vec3 radial = in_plane - w.origin;
  const double rho = norm(radial);
  if (rho <= w.radius && rho >= w.hole_radius) return finish_face(c, radius, w.orient, d, out);
  const Vec3 dir = rho > 0.0 ? (1.0 / rho) * radial : fixed_perpendicular(w.orient);
  const double rim = rho > w.radius ? w.radius : w.hole_radius;
  return finish(w.origin + rim * dir, c, radius, w.orient, WallFeature::Rim, out);
}

bool rectangle_contact(const WallGeometry &w, const Vec3 &c, double radius, WallContact &out)
{
  const Vec3 rel = c - w.origin;
  const double s = dot(rel, w.vertex1) / norm2(w.vertex1);
  const double t = dot(rel, w.vertex2) / norm2(w.vertex2);
  const double sc = std::clamp(s, 0.0, 1.0), tc = std::clamp(t, 0.0, 1.0);
  const int clamped = (sc != s) + (tc != t);
  const WallFeature feature =
      clamped == 0 ? WallFeature::Face : (clamped == 1 ? WallFeature::Edge : WallFeature::Corner);
  const Vec3 n0 = cross(w.vertex1, w.vertex2);
  const Vec3 n = (1.0 / norm(n0)) * n0;
  if (feature == WallFeature::Face) return finish_face(c, radius, n, dot(rel, n), out);
  return finish(w.origin + sc * w.vertex1 + tc * w.vertex2, c, radius, n, feature, out);
}

// Nearest point of triangle (a, a + e1, a + e2) by Voronoi regions of its corners and edges.
bool triangle_contact(const WallGeometry &w, const Vec3 &c, double radius, WallContact &out)
{
  const Vec3 a = w.origin, b = w.origin + w.vertex1, cc = w.origin + w.vertex2;
  const Vec3 n0 = cross(w.vertex1, w.vertex2);
  const Vec3 n = (1.0 / norm(n0)) * n0;
  const Vec3 ab = b - a, ac = cc - a, ap = c - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return finish(a, c, radius, n, WallFeature::Corner, out);
  const Vec3 bp = c - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return finish(b, c, radius, n, WallFeature::Corner, out);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return finish(a + (d1 / (d1 - d3)) * ab, c, radius, n, WallFeature::Edge, out);
  const Vec3 cp = c - cc;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return finish(cc, c, radius, n, WallFeature::Corner, out);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return finish(a + (d2 / (d2 - d6)) * ac, c, radius, n, WallFeature::Edge, out);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return finish(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (cc - b), c, radius, n,
                  WallFeature::Edge, out);
  return finish_face(c, radius, n, dot(ap, n), out);
}

// Cylinders in the half-plane of (axial, radial) coordinates through the centre: the wall is a
// segment there (a line for the infinite cylinder), and the nearest point in 3D is the nearest
// point of that segment.
bool cylinder_contact(const WallGeometry &w, const Vec3 &c, double radius, bool finite,
                      WallContact &out)
{
  const Vec3 rel = c - w.origin;
  const double axial = dot(rel, w.orient);
  const Vec3 radial_vec = rel - axial * w.orient;
  const double rho = norm(radial_vec);
  const Vec3 dir = rho > 0.0 ? (1.0 / rho) * radial_vec : fixed_perpendicular(w.orient);
  if (!finite)
    return finish(w.origin + axial * w.orient + w.radius * dir, c, radius, dir,
                  WallFeature::Face, out);

  const double half = 0.5 * w.length;
  const double r_lo = w.radius * (1.0 + w.taper), r_hi = w.radius * (1.0 - w.taper);
  const double t = nearest_on_segment(axial, rho, -half, r_lo, half, r_hi);
  const double pa = -half + t * w.length, pr = r_lo + t * (r_hi - r_lo);
  // outward normal of the slanted wall in the (axial, radial) half-plane
  const double slope_a = w.length, slope_r = r_hi - r_lo;
  const double slope_len = std::sqrt(slope_a * slope_a + slope_r * slope_r);
  const Vec3 outward = (slope_a / slope_len) * dir - (slope_r / slope_len) * w.orient;
  const WallFeature feature = (t > 0.0 && t < 1.0) ? WallFeature::Face : WallFeature::Rim;
  return finish(w.origin + pa * w.orient + pr * dir, c, radius, outward, feature, out);
}

bool shell_contact(const WallGeometry &w, const Vec3 &c, double radius, WallContact &out)
{
  const Vec3 rel = c - w.origin;
  const double rho = norm(rel);
  // at the very centre every point is nearest: take the pole opposite the opening
  const Vec3 dir = rho > 0.0 ? (1.0 / rho) * rel : -w.orient;
  const double cos_theta = dot(dir, w.orient);
  const double half_open = 0.5 * w.open_angle;
  if (cos_theta < std::cos(half_open))
    return finish(w.origin + w.radius * dir, c, radius, dir, WallFeature::Face, out);
  // in the opening: the nearest point is on the rim, in the meridian plane of the centre
  const Vec3 off_axis = dir - cos_theta * w.orient;
  const double off_len = norm(off_axis);
  const Vec3 e = off_len > 0.0 ? (1.0 / off_len) * off_axis : fixed_perpendicular(w.orient);
  const Vec3 rim_dir = std::cos(half_open) * w.orient + std::sin(half_open) * e;
  return finish(w.origin + w.radius * rim_dir, c, radius, rim_dir, WallFeature::Rim, out);
}

}    // namespace

// a value as the messages show it
static std::string shown(double v)
{
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

std::string check_wall(const WallGeometry &w)
{
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  switch (w.type) {
    case WallType::Rectangle:
    case WallType::Triangle: {
      const double l1 = norm(w.vertex1), l2 = norm(w.vertex2);
      if (!positive(l1) || !positive(l2)) return "vertex1 and vertex2 must be nonzero vectors";
      if (!positive(norm(cross(w.vertex1, w.vertex2)) / (l1 * l2)))
        return "vertex1 and vertex2 must not be parallel";
      if (w.type == WallType::Rectangle && std::fabs(dot(w.vertex1, w.vertex2)) > 1e-9 * l1 * l2)
        return "a rectangle's vertex1 and vertex2 must be perpendicular";
      return "";
    }
    default:
      break;
  }
  if (!positive(norm(w.orient))) return "orient must be a nonzero vector";
  if (w.type == WallType::Plane) return "";
  if (!positive(w.radius)) return "radius must be > 0, not " + shown(w.radius);
  if (w.type == WallType::Disk && !(w.hole_radius >= 0.0 && w.hole_radius < w.radius))
    return "hole-radius must lie in [0, radius), not " + shown(w.hole_radius) + " (radius " +
        shown(w.radius) + ")";
  if (w.type == WallType::CylinderFinite) {
    if (!positive(w.length)) return "length must be > 0, not " + shown(w.length);
    if (!(std::fabs(w.taper) < 1.0)) return "taper must lie in (-1, 1), not " + shown(w.taper);
  }
  if (w.type == WallType::Shell && !(w.open_angle >= 0.0 && w.open_angle < 2.0 * kPi))
    return "open-angle must lie in [0, 360) degrees, not " + shown(w.open_angle * 180.0 / kPi);
  return "";
}

void normalize_wall(WallGeometry &w)
{
  // orient may have any length (0 0 1e-200 and 0 0 1e200 included); a zero one stays zero,
  // which check_wall refuses
  unit_of_any_length(w.orient, w.orient);
}

bool wall_contact(const WallGeometry &wall, const Vec3 &centre, double radius, WallContact &out)
{
  switch (wall.type) {
    case WallType::Plane: return plane_contact(wall, centre, radius, out);
    case WallType::Disk: return disk_contact(wall, centre, radius, out);
    case WallType::Rectangle: return rectangle_contact(wall, centre, radius, out);
    case WallType::Triangle: return triangle_contact(wall, centre, radius, out);
    case WallType::CylinderInfinite: return cylinder_contact(wall, centre, radius, false, out);
    case WallType::CylinderFinite: return cylinder_contact(wall, centre, radius, true, out);
    case WallType::Shell: return shell_contact(wall, centre, radius, out);
  }
  return false;
}

double wall_distance(const WallGeometry &wall, const Vec3 &point)
{
  WallContact c;
  wall_contact(wall, point, std::numeric_limits<double>::infinity(), c);
  return c.distance;
}

}    // namespace pkddem
