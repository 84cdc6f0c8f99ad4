// pkddem: engine-free vector algebra for the physics kernels.
#ifndef PKDDEM_CORE_VEC3_H
#define PKDDEM_CORE_VEC3_H

#include <cmath>

namespace pkddem {

// A trivial type: `Vec3 v;` is uninitialised (no hidden zeroing in hot loops), `Vec3 v{};`
// and `Vec3()` are zero.
struct Vec3 {
  double x, y, z;

  Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  static Vec3 load(const double *p) { return {p[0], p[1], p[2]}; }
  void store(double *p) const { p[0] = x; p[1] = y; p[2] = z; }

  Vec3 &operator+=(const Vec3 &o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3 &operator-=(const Vec3 &o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  Vec3 &operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
};

inline Vec3 operator+(Vec3 a, const Vec3 &b) { return a += b; }
inline Vec3 operator-(Vec3 a, const Vec3 &b) { return a -= b; }
inline Vec3 operator-(const Vec3 &a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(double s, Vec3 a) { return a *= s; }
inline Vec3 operator*(Vec3 a, double s) { return a *= s; }

inline double dot(const Vec3 &a, const Vec3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3 &a, const Vec3 &b)
{
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm2(const Vec3 &a) { return dot(a, a); }
inline double norm(const Vec3 &a) { return std::sqrt(dot(a, a)); }
// v / |v| for a v of any length, given by a user (its squares may underflow or overflow, so it
// is divided by its largest component first); false, and unit untouched, for zero or inf/NaN
inline bool unit_of_any_length(const Vec3 &v, Vec3 &unit)
{
  const double big = std::fmax(std::fabs(v.x), std::fmax(std::fabs(v.y), std::fabs(v.z)));
  if (!(big > 0.0) || !std::isfinite(big) || std::isnan(v.x + v.y + v.z)) return false;
  const Vec3 scaled{v.x / big, v.y / big, v.z / big};
  const double len = norm(scaled);
  unit = {scaled.x / len, scaled.y / len, scaled.z / len};
  return true;
}
// (& not &&: no branches, for vectorisable kernels)
inline bool is_zero(const Vec3 &a) { return (a.x == 0.0) & (a.y == 0.0) & (a.z == 0.0); }

// c ? a : b, for branch-free (vectorisable) kernels: both arguments are evaluated.
inline double select(bool c, double a, double b) { return c ? a : b; }
inline Vec3 select(bool c, const Vec3 &a, const Vec3 &b)
{
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}

// Rotation of v by `angle` (radians, right-handed) about the unit vector unit_axis (Rodrigues):
// exact, with trigonometry.
inline Vec3 rotate_about(const Vec3 &v, const Vec3 &unit_axis, double angle)
{
  const double c = std::cos(angle), s = std::sin(angle);
  return c * v + s * cross(unit_axis, v) + ((1.0 - c) * dot(unit_axis, v)) * unit_axis;
}

// The rotation that takes unit vector `from` to unit vector `to` about their common normal,
// applied to v: v - ((from + to).v / (1 + cos)) (from + to) + 2 (from.v) to.
// Exact, without trigonometry; undefined only for from == -to.
inline Vec3 rotate_between(const Vec3 &v, const Vec3 &from, const Vec3 &to)
{
  const Vec3 sum = from + to;
  const double c = dot(from, to);
  return v - (dot(sum, v) / (1.0 + c)) * sum + (2.0 * dot(from, v)) * to;
}

// Rotation of v by the rotation vector phi (angle |phi| about phi / |phi|), in Cayley form
// v + 2/(1 + b^2) (b x v + b (b.v) - b^2 v) with b = phi/2: exactly orthogonal, and within
// |phi|^3 / 12 of the exact angle, with no trigonometry.
inline Vec3 rotate_by(const Vec3 &v, const Vec3 &phi)
{
  const Vec3 b = 0.5 * phi;
  const double b2 = norm2(b);
  return v + (2.0 / (1.0 + b2)) * (cross(b, v) + dot(b, v) * b - b2 * v);
}

// rotate_between(rotate_by(v, phi), from, to), with one division for both (the two
// denominators' product) instead of two: the spring rotation of the contact law.
inline Vec3 rotate_by_then_between(const Vec3 &v, const Vec3 &phi, const Vec3 &from,
                                   const Vec3 &to)
{
  const Vec3 b = 0.5 * phi;
  const double b2 = norm2(b);
  const Vec3 sum = from + to;
  const double c = dot(from, to);
  const double inv = 1.0 / ((1.0 + b2) * (1.0 + c));
  const Vec3 turned = v + (2.0 * (1.0 + c) * inv) * (cross(b, v) + dot(b, v) * b - b2 * v);
  return turned - (dot(sum, turned) * (1.0 + b2) * inv) * sum + (2.0 * dot(from, turned)) * to;
}

}    // namespace pkddem

#endif
