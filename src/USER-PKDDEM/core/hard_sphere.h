// pkddem: hard-sphere DEM (HSDEM) collision prediction and resolution, after Richardson et al. 2000
// (Icarus 143:45) and 2011 (Icarus 212:427): idealised, point-contact, zero-duration collisions
// between spheres of moment of inertia I = 2/5 m R^2. Engine-free; fix hsdem drives them through
// HsdemDrift (hsdem_drift.h).
//
// Restitution, as those papers define it (u is the relative velocity of the contact points, u_n and
// u_t its normal and tangential parts):
//   v'_1 = v_1 + m_2/M [(1 + eps_n) u_n + beta (1 - eps_t) u_t],  beta = 2/7,
// so after the collision u'_n = -eps_n u_n and u'_t = eps_t u_t (worked out in hard_sphere.cpp).
//   eps_n = 1: elastic; eps_n = 0: the normal approach is stopped.
//   eps_t = 1: perfectly smooth (no tangential impulse: spins and u_t untouched);
//   eps_t = 0: the contact points stop sliding (rolling without slip after the impact);
//   eps_t = -1: perfectly rough (u_t reversed; kinetic energy conserved when eps_n = 1).
// eps_t lies in [-1, 1].
#ifndef PKDDEM_CORE_HARD_SPHERE_H
#define PKDDEM_CORE_HARD_SPHERE_H

#include "vec3.h"

namespace pkddem {

struct HardSphere {
  Vec3 x, v, w;    // position, velocity, spin (angular velocity)
  double m, r;     // mass, radius
};

struct HsdemRestitution {
  double en = 1.0, et = 1.0;
};

// beta for uniform spheres: 1 / (1 + m R^2 / I) with I = 2/5 m R^2.
constexpr double kHsdemBeta = 2.0 / 7.0;
constexpr double kHsdemInertiaFactor = 0.4;    // I = 0.4 m R^2

// Smallest t in [0, dt_max] at which |dx + dv t| = contact_distance for an APPROACHING pair
// (dx.dv < 0), else +inf. dx = x2 - x1, dv = v2 - v1. The root is taken in the form
// c / (-b + sqrt(b^2 - v^2 c)), which has no cancellation for an approaching pair; a pair that
// already touches or overlaps (|dx| <= contact_distance) and approaches gives t = 0.
double hsdem_predict(const Vec3 &dx, const Vec3 &dv, double contact_distance, double dt_max);

// Resolves a collision of a and b at contact with the formulas above (normal n from a to b):
// updates v and w of both. Applied as given, whether or not the pair approaches: the caller
// decides that a collision happens. Conserves linear momentum and total angular momentum
// (orbital + spin, about any point) to round-off for every et; kinetic energy when en = 1 and
// et = 1 or et = -1.
void hsdem_bounce(HardSphere &a, HardSphere &b, const HsdemRestitution &e);

// Sphere against a wall of infinite mass and inertia at contact (the formulas above with the
// wall as body 1 and m_1 -> inf): n the unit normal from the wall to the sphere's centre at the
// contact point, wall_v the velocity of the wall's material at the contact point (translation,
// oscillation and rotation together, as wall_velocity_at gives it). wall_w, the wall's spin, does
// not enter: a body of infinite inertia acts on the sphere only through its contact point's
// velocity, which wall_v already holds. Kept so that callers say what the wall does.
void hsdem_bounce_wall(HardSphere &s, const Vec3 &n, const Vec3 &wall_v, const Vec3 &wall_w,
                       const HsdemRestitution &e);

// Perfect merge: mass, linear momentum and total angular momentum (orbital about the new centre
// of mass plus both spins) are conserved; the merged body sits at the centre of mass with the
// spin that carries that angular momentum for I = 2/5 M R^2. Its radius conserves volume,
// R^3 = r1^3 + r2^3 (pkdgrav's constant-density merge): the merged density M / (V1 + V2) is the
// volume-weighted mean of the two, equal to either when they are of one material.
HardSphere hsdem_merge(const HardSphere &a, const HardSphere &b);

// Richardson et al. 2000 merge-or-bounce rule: merge when the impact speed |v2 - v1| is below
// f v_esc, v_esc = sqrt(2 G M / (r1 + r2)), AND the merged body's spin (hsdem_merge) is below
// sqrt(G M / R^3) for its radius R (it would not fly apart); otherwise bounce.
bool hsdem_should_merge(const HardSphere &a, const HardSphere &b, double G, double f);

// Overlap repair ('adjust'): moves a and b apart along the line of centres to exactly touching,
// each by the other's mass fraction of the overlap so that the centre of mass stays put. A pair
// at one point (no line of centres) is pushed apart along +x from a to b. Nothing is done for a
// pair that does not overlap.
void hsdem_separate(HardSphere &a, HardSphere &b);

// Kinetic energy (translational + rotational, I = 2/5 m r^2), for checks and diagnostics.
inline double hsdem_kinetic_energy(const HardSphere &s)
{
  return 0.5 * s.m * (norm2(s.v) + kHsdemInertiaFactor * s.r * s.r * norm2(s.w));
}

}    // namespace pkddem

#endif
