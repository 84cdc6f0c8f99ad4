#include "hard_sphere.h"

#include <cmath>
#include <limits>

namespace pkddem {

double hsdem_predict(const Vec3 &dx, const Vec3 &dv, double contact_distance, double dt_max)
{
  constexpr double kNever = std::numeric_limits<double>::infinity();
  const double b = dot(dx, dv);
  if (!(b < 0.0)) return kNever;    // receding, or relative rest: no collision
  // c = r^2 - s^2 as (r - s)(r + s): r - s is exact near contact, where it matters
  const double r = norm(dx);
  const double c = (r - contact_distance) * (r + contact_distance);
  if (c <= 0.0) return 0.0;    // touching or overlapping, and approaching
  const double v2 = norm2(dv);
  const double disc = b * b - v2 * c;
  if (disc < 0.0) return kNever;    // the closest approach stays outside contact: a miss
  // the smaller root (-b - sqrt(disc)) / v2 rewritten so that b < 0 adds, not cancels
  const double t = c / (-b + std::sqrt(disc));
  return t <= dt_max ? t : kNever;
}

// With u the relative velocity of the contact points, hard_sphere.h's impulse changes the relative
// centre velocity by -[(1 + en) u_n + beta (1 - et) u_t] and, through the spins, the contact
// points' relative velocity by a further -(5/2) beta (1 - et) u_t (s_i x u x s_i = R_i^2 u_t and mu
// (1/m1 + 1/m2) = 1). So u'_n = -en u_n and u'_t = (1 - (7/2) beta (1 - et)) u_t = et u_t.
void hsdem_bounce(HardSphere &a, HardSphere &b, const HsdemRestitution &e)
{
  const Vec3 rv = b.x - a.x;
  const Vec3 n = (1.0 / norm(rv)) * rv;
  const Vec3 s1 = a.r * n, s2 = -b.r * n;    // from each centre to the contact point
  const Vec3 sigma = cross(b.w, s2) - cross(a.w, s1);
  const Vec3 u = (b.v - a.v) + sigma;
  const Vec3 un = dot(u, n) * n;
  const Vec3 ut = u - un;
  const double M = a.m + b.m;
  const double mu = a.m * b.m / M;
  const Vec3 k = (1.0 + e.en) * un + (kHsdemBeta * (1.0 - e.et)) * ut;
  a.v += (b.m / M) * k;
  b.v -= (a.m / M) * k;
  const double ct = kHsdemBeta * mu * (1.0 - e.et);
  // s1 x u = R1 (n x u) and -(s2 x u) = R2 (n x u); R_i / I_i = 1 / (0.4 m_i R_i)
  const Vec3 ux = cross(n, u);
  a.w += (ct / (kHsdemInertiaFactor * a.m * a.r)) * ux;
  b.w += (ct / (kHsdemInertiaFactor * b.m * b.r)) * ux;
}

// The pair's formulas with the wall as body 1, the sphere as body 2 (n from wall to sphere, as
// there), and m_1 -> inf: m_2/M -> 0, m_1/M -> 1, mu -> m_2.
void hsdem_bounce_wall(HardSphere &s, const Vec3 &n, const Vec3 &wall_v, const Vec3 &wall_w,
                       const HsdemRestitution &e)
{
  (void) wall_w;    // its effect is in wall_v (see the header)
  const Vec3 s2 = -s.r * n;
  const Vec3 u = (s.v + cross(s.w, s2)) - wall_v;
  const Vec3 un = dot(u, n) * n;
  const Vec3 ut = u - un;
  s.v -= (1.0 + e.en) * un + (kHsdemBeta * (1.0 - e.et)) * ut;
  // -beta mu / I2 (1 - et) (s2 x u) with s2 = -R n, mu = m
  s.w += (kHsdemBeta * (1.0 - e.et) / (kHsdemInertiaFactor * s.r)) * cross(n, u);
}

HardSphere hsdem_merge(const HardSphere &a, const HardSphere &b)
{
  HardSphere c;
  c.m = a.m + b.m;
  const double fa = a.m / c.m, fb = b.m / c.m;
  c.x = fa * a.x + fb * b.x;
  c.v = fa * a.v + fb * b.v;
  c.r = std::cbrt(a.r * a.r * a.r + b.r * b.r * b.r);
  // orbital angular momentum about the centre of mass is mu (x2 - x1) x (v2 - v1)
  const double mu = a.m * fb;
  const Vec3 L = mu * cross(b.x - a.x, b.v - a.v) + (kHsdemInertiaFactor * a.m * a.r * a.r) * a.w +
                 (kHsdemInertiaFactor * b.m * b.r * b.r) * b.w;
  c.w = (1.0 / (kHsdemInertiaFactor * c.m * c.r * c.r)) * L;
  return c;
}

bool hsdem_should_merge(const HardSphere &a, const HardSphere &b, double G, double f)
{
  const double M = a.m + b.m;
  const double v_esc = std::sqrt(2.0 * G * M / (a.r + b.r));
  if (!(norm(b.v - a.v) < f * v_esc)) return false;
  const HardSphere c = hsdem_merge(a, b);
  return norm(c.w) < std::sqrt(G * M / (c.r * c.r * c.r));
}

void hsdem_separate(HardSphere &a, HardSphere &b)
{
  const Vec3 d = b.x - a.x;
  const double r = norm(d);
  const double overlap = a.r + b.r - r;
  if (!(overlap > 0.0)) return;
  const Vec3 n = r > 0.0 ? (1.0 / r) * d : Vec3(1.0, 0.0, 0.0);
  const double M = a.m + b.m;
  a.x -= (overlap * b.m / M) * n;
  b.x += (overlap * a.m / M) * n;
}

}    // namespace pkddem
