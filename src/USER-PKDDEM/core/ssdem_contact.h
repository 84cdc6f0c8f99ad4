// pkddem: the soft-sphere contact law of Schwartz, Richardson & Michel (2012), "S12", on a pair
// of spheres or a sphere and a wall: the frame of the contact, then the terms of
// ssdem_terms.h. Engine-free: plain structs in, forces and torques out. See docs/pair_ssdem.md.
#ifndef PKDDEM_CORE_SSDEM_CONTACT_H
#define PKDDEM_CORE_SSDEM_CONTACT_H

#include "ssdem_terms.h"

namespace pkddem {

// The law of S12 on a frame, with the terms of variant Law: forces and torques, and the
// history advanced. P: the type pair's parameters (SsdemParams, or the same read from a flat
// table).
template <class Law, class P>
PKDDEM_HOT_INLINE void ssdem_law(const P &c, const SsdemFrame &f, SsdemHistory &history,
                                 double dt, bool update_history, SsdemContact &out)
{
  constexpr SsdemNeeds kNeeds = SsdemLawTerms::needs<Law>();
  const Vec3 &nhat = f.normal;
  SsdemLawState s;
  s.un_pred = dot(f.u_pred, nhat);
  s.ut_pred = f.u_pred - s.un_pred * nhat;
  s.un_drift = dot(f.u_drift, nhat);
  // Written without branches (selects only), so that a loop over many contacts vectorises
  // (ssdem_batch.h): both sides of each choice are computed, the unused one discarded.
  s.sqrt_mu = 0.0;
  if constexpr (kNeeds.predicted) {
    s.sqrt_mu = history.sqrt_reduced_mass;
    s.sqrt_mu = select(s.sqrt_mu == 0.0, std::sqrt(f.reduced_mass), s.sqrt_mu);
  }
  s.ft = Vec3();
  s.torque_p = Vec3();
  s.torque_n = Vec3();

  SsdemLawTerms::force<Law>(c, f, history, dt, update_history, s);
  if (update_history) {
    history.normal = nhat;
    history.age += dt;
    history.sqrt_reduced_mass = s.sqrt_mu;
  }
  SsdemLawTerms::torque<Law>(c, f, history, s);

  out.tangential_force = s.ft;
  out.force = s.ft - s.fn * nhat;
  out.torque_p = s.torque_p;
  out.torque_n = s.torque_n;
  out.normal_force = s.fn;
  out.overlap = f.overlap;
  out.energy = s.energy;
}

// The frame of overlapping spheres p and n (rsq = |x_n - x_p|^2, known to be below the square
// of the sum of their radii), filled as far as the terms of Law need.
template <class Law>
PKDDEM_HOT_INLINE SsdemFrame sphere_frame(const SsdemSphere &p, const SsdemSphere &n,
                                          const Vec3 &rho, double rsq,
                                          const SsdemHistory &history)
{
  constexpr SsdemNeeds kNeeds = SsdemLawTerms::needs<Law>();
  SsdemFrame f;
  const double radsum = p.radius + n.radius;
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  f.normal = rinv * rho;
  f.overlap = radsum - r;
  // lever arms to the centre of the intersection circle (S12)
  f.lever_p = 0.5 * (p.radius * p.radius - n.radius * n.radius + rsq) * rinv;
  f.lever_n = r - f.lever_p;

  // velocity of n's surface relative to p's at the contact point:
  // v_n - v_p + l_n (n x w_n) + l_p (n x w_p)
  auto surface_velocity = [&](const Vec3 &vp, const Vec3 &wp, const Vec3 &vn, const Vec3 &wn) {
    return (vn - vp) + cross(f.normal, f.lever_n * wn + f.lever_p * wp);
  };
  if constexpr (kNeeds.predicted) {
    f.u_pred = surface_velocity(p.v_pred, p.omega_pred, n.v_pred, n.omega_pred);
    f.reduced_mass = reduced_mass(p.mass, n.mass);
  } else {
    f.u_pred = Vec3();
  }
  f.u_drift = kNeeds.drift ? surface_velocity(p.v, p.omega, n.v, n.omega) : Vec3();
  if constexpr (kNeeds.twist_rate) f.twist_rate = 0.5 * dot(p.omega + n.omega, history.normal);
  if constexpr (kNeeds.roll) {
    f.roll_spin = f.lever_p * p.omega_pred - f.lever_n * n.omega_pred;
    f.roll_arm = p.radius * n.radius / radsum;
  }
  if constexpr (kNeeds.twist) {
    f.twist_spin = dot(n.omega_pred - p.omega_pred, f.normal);
    f.contact_radius_sq = p.radius * p.radius - f.lever_p * f.lever_p;
  }
  return f;
}

// Evaluates the contact of spheres p and n (the order is the caller's: p must be the same
// particle of the pair every step, since `history` is kept in p's frame). Returns false, leaving
// `out` untouched, when the spheres do not overlap. update_history = false evaluates without
// advancing the spring or the age (LAMMPS's setup and single()).
template <class Law>
PKDDEM_HOT_INLINE bool ssdem_contact(const SsdemParams &c, const SsdemSphere &p,
                                     const SsdemSphere &n, SsdemHistory &history, double dt,
                                     bool update_history, SsdemContact &out)
{
  const Vec3 rho = n.x - p.x;
  const double rsq = norm2(rho);
  const double radsum = p.radius + n.radius;
  if (rsq >= radsum * radsum) return false;
  const SsdemFrame f = sphere_frame<Law>(p, n, rho, rsq, history);
  ssdem_law<Law>(c, f, history, dt, update_history, out);
  return true;
}

// A sphere p against a wall (infinite mass, infinite radius) whose nearest point, normal and
// overlap are `touch` (core/wall_geometry.h: wall_contact), and whose material at that point
// moves with `wall_velocity` and spins with `wall_spin` (both zero for a fixed wall). Forces
// and torques are on p (on the wall: -force, torque_n). The lever arm to the contact point is
// the distance from p's centre to it; rolling friction's arm is p's radius (the reduced radius
// of a sphere and a flat surface).
template <class Law>
PKDDEM_HOT_INLINE void ssdem_wall_contact(const SsdemParams &c, const SsdemSphere &p,
                                          const Vec3 &normal_to_sphere, double overlap,
                                          const Vec3 &wall_velocity, const Vec3 &wall_spin,
                                          SsdemHistory &history, double dt, bool update_history,
                                          SsdemContact &out)
{
  constexpr SsdemNeeds kNeeds = SsdemLawTerms::needs<Law>();
  SsdemFrame f;
  f.normal = -normal_to_sphere;    // from p towards the wall
  f.overlap = overlap;
  f.lever_p = p.radius - overlap;
  f.lever_n = 0.0;
  auto surface_velocity = [&](const Vec3 &vp, const Vec3 &wp) {
    return (wall_velocity - vp) + f.lever_p * cross(f.normal, wp);
  };
  if constexpr (kNeeds.predicted) {
    f.u_pred = surface_velocity(p.v_pred, p.omega_pred);
    f.reduced_mass = p.mass;
  } else {
    f.u_pred = Vec3();
  }
  f.u_drift = kNeeds.drift ? surface_velocity(p.v, p.omega) : Vec3();
  if constexpr (kNeeds.twist_rate) f.twist_rate = 0.5 * dot(p.omega + wall_spin, history.normal);
  if constexpr (kNeeds.roll) {
    f.roll_spin = f.lever_p * (p.omega_pred - wall_spin);
    f.roll_arm = p.radius;
  }
  if constexpr (kNeeds.twist) {
    f.twist_spin = dot(wall_spin - p.omega_pred, f.normal);
    f.contact_radius_sq = p.radius * p.radius - f.lever_p * f.lever_p;
  }
  ssdem_law<Law>(c, f, history, dt, update_history, out);
}

// The same law with the terms chosen at run time (tests, single(), rarely-called paths).
bool ssdem_contact_dynamic(const SsdemTerms &terms, const SsdemParams &c, const SsdemSphere &p,
                           const SsdemSphere &n, SsdemHistory &history, double dt,
                           bool update_history, SsdemContact &out);
void ssdem_wall_contact_dynamic(const SsdemTerms &terms, const SsdemParams &c,
                                const SsdemSphere &p, const Vec3 &normal_to_sphere,
                                double overlap, const Vec3 &wall_velocity, const Vec3 &wall_spin,
                                SsdemHistory &history, double dt, bool update_history,
                                SsdemContact &out);

}    // namespace pkddem

#endif
