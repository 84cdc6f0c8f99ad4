// pkddem: the soft-sphere contact law of Schwartz, Richardson & Michel (2012), "S12".
// Engine-free: plain structs in, forces and torques out. See docs/pair_ssdem.md.
#ifndef PKDDEM_CORE_SSDEM_CONTACT_H
#define PKDDEM_CORE_SSDEM_CONTACT_H

#include "vec3.h"

#include <cmath>
#include <limits>

namespace pkddem {

// What a user specifies for a pair of materials.
struct SsdemMaterial {
  double kn = 0.0;     // normal spring constant (force/distance)
  double kt = 0.0;     // tangential spring constant (force/distance)
  double en = 1.0;     // normal coefficient of restitution, in (0,1]
  double et = 1.0;     // tangential coefficient of restitution, in (0,1]
  double mus = 0.0;    // static friction coefficient
  double mur = 0.0;    // rolling friction coefficient
  double mut = 0.0;    // twisting friction coefficient
  // the normal force is kept from turning attractive, F_N = max(0, F_N), as LAMMPS's pair
  // granular limit_damping: off, the dashpot pulls the surfaces together just before they part
  // when en < 1 (S12's law, and pkdgrav's)
  bool limit_damping = false;
};

// Damping ratio zeta of a linear spring-dashpot whose restitution is e: C = 2 zeta sqrt(k mu).
inline double damping_ratio(double e)
{
  const double ln_e = std::log(e);
  return -ln_e / std::sqrt(M_PI * M_PI + ln_e * ln_e);
}

// Duration of a contact of the damped linear oscillator (S12 eq. 39 with xi = zeta).
inline double contact_time(double kn, double en, double reduced_mass)
{
  const double zeta = damping_ratio(en);
  return M_PI * std::sqrt(reduced_mass / kn) / std::sqrt(1.0 - zeta * zeta);
}

// The reduced mass of a pair (symmetric in its arguments, bit for bit).
inline double reduced_mass(double m1, double m2) { return m1 * m2 / (m1 + m2); }

// Per type pair, everything that does not depend on the two particles, precomputed once:
// dashpot C = factor * sqrt(mu), contact time tau = tau_factor * sqrt(mu).
struct SsdemParams {
  double kn = 0.0, kt = 0.0;
  double cn_factor = 0.0, ct_factor = 0.0, tau_factor = 0.0;
  double kt_inv = 0.0;    // 1/kt, or 0 for kt = 0 (no spring to keep)
  double mus = 0.0, mur = 0.0, mut = 0.0;
  // the least normal force: 0 with limit_damping, else -inf (a clamp that never acts, read
  // only by the kernel variants with LimitDamping, where some type pair has it)
  double fn_min = -std::numeric_limits<double>::infinity();

  SsdemParams() = default;
  explicit SsdemParams(const SsdemMaterial &m) :
      kn(m.kn), kt(m.kt), cn_factor(2.0 * damping_ratio(m.en) * std::sqrt(m.kn)),
      ct_factor(2.0 * damping_ratio(m.et) * std::sqrt(m.kt)),
      tau_factor(contact_time(m.kn, m.en, 1.0)), kt_inv(m.kt > 0.0 ? 1.0 / m.kt : 0.0),
      mus(m.mus), mur(m.mur), mut(m.mut),
      fn_min(m.limit_damping ? 0.0 : -std::numeric_limits<double>::infinity())
  {
  }
};

// Which terms a kernel variant computes. A variant leaves a term out entirely (no work, no
// branch) when no type pair of the scene needs it.
struct SsdemTerms {
  bool damping = false;      // en < 1 or et < 1
  bool friction = false;     // mus > 0: tangential spring, dashpot and Coulomb limit
  bool rolling = false;      // mur > 0
  bool twisting = false;     // mut > 0
  bool limit_damping = false;    // limit_damping and en < 1: the normal force clamped at 0
  bool history() const { return friction || rolling || twisting; }
  // (limit_damping counts only with damping: without a dashpot the force is never attractive)
  int index() const
  {
    return damping | friction << 1 | rolling << 2 | twisting << 3 | (damping & limit_damping) << 4;
  }
  static SsdemTerms from_index(int index)    // the inverse of index()
  {
    SsdemTerms t;
    t.damping = index & 1;
    t.friction = index & 2;
    t.rolling = index & 4;
    t.twisting = index & 8;
    t.limit_damping = (index & 16) && t.damping;
    return t;
  }
  static constexpr int kVariants = 32;    // index() < kVariants
};

// v, omega: the leapfrog's half-step velocities, which advance the tangential spring.
// v_pred, omega_pred: velocities predicted at the force's time (S12), which the dashpots and
// the rolling and twisting directions use; equal to v, omega where no prediction is made.
struct SsdemSphere {
  Vec3 x, v, omega, v_pred, omega_pred;
  double radius = 0.0, mass = 0.0;
};

// Per-contact memory. normal == 0 means "no contact yet": the state of a fresh slot.
struct SsdemHistory {
  Vec3 spring{};    // tangential spring S, in the tangent plane of `normal`
  Vec3 normal{};    // unit normal at the last update
  double age = 0.0;    // time in contact
  double sqrt_reduced_mass = 0.0;    // of the pair, kept from the contact's first step
  // 1 if the last update slid (its force sat on the Coulomb limit along S): an evaluation that
  // does not advance the history (a run's setup, single()) then repeats that force
  double slipping = 0.0;
  static constexpr int size = 9;    // number of doubles, for packing

  void pack(double *buf) const
  {
    spring.store(buf);
    normal.store(buf + 3);
    buf[6] = age;
    buf[7] = sqrt_reduced_mass;
    buf[8] = slipping;
  }
  // the values at buf[at], ... (indexed, not through a pointer to them: the form a vectorised
  // loop over contacts, ssdem_batch.cpp, turns into gathers)
  static SsdemHistory unpack(const double *buf, int at = 0)
  {
    SsdemHistory h;
    h.spring = {buf[at], buf[at + 1], buf[at + 2]};
    h.normal = {buf[at + 3], buf[at + 4], buf[at + 5]};
    h.age = buf[at + 6];
    h.sqrt_reduced_mass = buf[at + 7];
    h.slipping = buf[at + 8];
    return h;
  }
  bool in_contact() const { return !is_zero(normal); }
};

// Written whole by an evaluation that returns true, and uninitialised before: a contact loop
// makes one per pair.
struct SsdemContact {
  Vec3 force;              // total force on p (on n: -force)
  Vec3 torque_p{}, torque_n{};
  Vec3 tangential_force;   // its tangential part, on p
  double normal_force;     // repulsive positive
  double overlap;
  double energy;           // elastic energy stored in the springs
};

// Always inlined into its contact loop: called out of line, its results would go through
// memory and back (a store-forwarding stall per contact).
#if defined(__GNUC__)
#define PKDDEM_HOT_INLINE inline __attribute__((always_inline))
#else
#define PKDDEM_HOT_INLINE inline
#endif

// A contact as the force law sees it, whatever the two bodies are (two spheres, or a sphere and
// a wall). "p" is the sphere whose frame keeps the history; the other body is "n". Filled only
// as far as the variant's terms need (see the two builders below).
struct SsdemFrame {
  Vec3 normal;               // unit, from p towards n
  double overlap;
  double lever_p, lever_n;   // from each centre to the contact point (S12's l_p, l_n)
  double reduced_mass;       // m_p m_n / (m_p + m_n), used where the history has none yet
  Vec3 u_drift;              // n's surface velocity relative to p's, half-step velocities
  Vec3 u_pred;               // the same with the velocities predicted at the force's time
  double twist_rate;         // the pair's mean spin about the normal (the spring's twist)
  Vec3 roll_spin;            // l_p w_p - l_n w_n, predicted: S12's rolling direction
  double roll_arm;           // lever arm of rolling friction (the reduced radius)
  double twist_spin;         // (w_n - w_p).normal, predicted: the twisting direction
  double contact_radius_sq;  // of the circle of contact
};

// The law of S12 on a frame: forces and torques, and the history advanced. LimitDamping (with
// Damping only): the normal force is clamped at each type pair's fn_min.
template <bool Damping, bool Friction, bool Rolling, bool Twisting, bool LimitDamping = false>
PKDDEM_HOT_INLINE void ssdem_law(const SsdemParams &c, const SsdemFrame &f, SsdemHistory &history,
                                 double dt, bool update_history, SsdemContact &out)
{
  constexpr bool kRates = Damping || Rolling || Twisting;
  const Vec3 &nhat = f.normal;
  const double overlap = f.overlap;
  const double un_pred = dot(f.u_pred, nhat);
  const Vec3 ut_pred = f.u_pred - un_pred * nhat;
  const double un_drift = dot(f.u_drift, nhat);

  // Written without branches (selects only), so that a loop over many contacts vectorises
  // (ssdem_batch.h): both sides of each choice are computed, the unused one discarded.
  double sqrt_mu = 0.0;
  if constexpr (kRates) {
    sqrt_mu = history.sqrt_reduced_mass;
    sqrt_mu = select(sqrt_mu == 0.0, std::sqrt(f.reduced_mass), sqrt_mu);
  }

  // The dashpot force jumps where a contact begins and ends: its impulse over the step must
  // count only the time in contact, or the restitution is off by O(zeta h / tau) (2% at
  // h = tau/50 for en = 0.5) depending on where in a step the surfaces meet. The kick of this
  // force covers [t - h/2, t + h/2]; at the first step of a contact it covers instead the time
  // since the surfaces met (x / |u_n| over the last drift, whose velocity is v), at the last
  // one the time until they part (over the next drift, whose velocity is extrapolated).
  // (the unused side of each select may divide by zero: its inf or NaN is discarded)
  double dashpot_weight = 1.0;
  if constexpr (Damping) {
    const double approach = -un_drift * dt;                      // over the last drift
    const double recession = (2.0 * un_pred - un_drift) * dt;    // over the next one
    const double since_met = select(approach > overlap, overlap / approach, 0.5);
    const double until_parted = select(recession > overlap, overlap / recession, 0.5);
    dashpot_weight = since_met + until_parted;
  }

  double fn = c.kn * overlap;
  if constexpr (Damping) fn -= dashpot_weight * c.cn_factor * sqrt_mu * un_pred;
  // Without the clamp the dashpot turns the force attractive near the contact's end (for the
  // last 2 asin(zeta)/pi of it, down to C_n u_n at parting: docs/accuracy.md), and friction,
  // rolling and twisting then act with |F_N|, as in pkdgrav; with it, with F_N = max(0, F_N).
  if constexpr (Damping && LimitDamping) fn = select(fn < c.fn_min, c.fn_min, fn);
  const double fn_abs = std::fabs(fn);

  Vec3 ft{};
  double energy = 0.5 * c.kn * overlap * overlap;
  if constexpr (Friction) {
    Vec3 spring = history.spring;
    if (update_history) {
      // S12's two stages: turn S with the pair's mean spin about the normal, then with the
      // normal itself from its last direction to the new one (a new contact has neither)
      const Vec3 turned = rotate_by_then_between(spring, (dt * f.twist_rate) * history.normal,
                                                 history.normal, nhat);
      spring = select(is_zero(history.normal), spring, turned);
      spring += dt * (f.u_drift - un_drift * nhat);
    }
    ft = c.kt * spring;
    if constexpr (Damping) ft += (dashpot_weight * c.ct_factor * sqrt_mu) * ut_pred;
    const double ft_max = c.mus * fn_abs;
    const double ft_sq = norm2(ft);
    const double s_sq = norm2(spring);
    // (a force evaluated without advancing the history repeats the last one's slip)
    const bool slip = (ft_sq > ft_max * ft_max) |
        (!update_history & (history.slipping != 0.0) & (s_sq != 0.0));
    if (update_history) history.slipping = select(slip, 1.0, 0.0);
    // slip: the force sits on the Coulomb limit along S (along u_t for an empty spring)
    const bool along_spring = s_sq > 0.0;
    const Vec3 axis = select(along_spring, spring, ft);
    const double to_limit = ft_max / std::sqrt(select(along_spring, s_sq, ft_sq));
    ft = select(slip, to_limit * axis, ft);
    spring = select(slip, (to_limit * c.kt_inv) * axis, spring);
    if (update_history) history.spring = spring;
    energy += 0.5 * c.kt * norm2(spring);
  }

  Vec3 torque_p{}, torque_n{};
  if constexpr (Friction) {
    const Vec3 arm = cross(nhat, ft);
    torque_p = f.lever_p * arm;
    torque_n = f.lever_n * arm;
  }

  if (update_history) {
    history.normal = nhat;
    history.age += dt;
    history.sqrt_reduced_mass = sqrt_mu;
  }

  if constexpr (Rolling || Twisting) {
    // bouncing contacts, younger than one contact time, feel no rolling or twisting friction
    const bool settled = history.age >= c.tau_factor * sqrt_mu;
    if constexpr (Rolling) {
      // S12: v_rot = l_p (w_p x n) - l_n (w_n x n) = w' x n with w' = l_p w_p - l_n w_n, and
      // the torque's direction (v_rot x n) / |v_rot| is -w'_perp / |w'_perp|, w'_perp the
      // part of w' normal to n: no cross product needed. One lever arm (the reduced radius)
      // for both spheres, so the couple conserves spin.
      const Vec3 w_perp = f.roll_spin - dot(f.roll_spin, nhat) * nhat;
      const double w_perp_len = std::sqrt(norm2(w_perp));
      const double scale = -c.mur * fn_abs * f.roll_arm / w_perp_len;
      const Vec3 m = select(settled & (w_perp_len > 0.0), scale * w_perp, Vec3());
      torque_p += m;
      torque_n -= m;
    }
    if constexpr (Twisting) {
      const double rc = std::sqrt(select(f.contact_radius_sq > 0.0, f.contact_radius_sq, 0.0));
      const double magnitude = std::copysign(c.mut * fn_abs * rc, f.twist_spin);
      const Vec3 m = select(settled & (f.twist_spin != 0.0), magnitude * nhat, Vec3());
      torque_p += m;
      torque_n -= m;
    }
  }

  out.tangential_force = ft;
  out.force = ft - fn * nhat;
  out.torque_p = torque_p;
  out.torque_n = torque_n;
  out.normal_force = fn;
  out.overlap = overlap;
  out.energy = energy;
}

// The frame of overlapping spheres p and n (rsq = |x_n - x_p|^2, known to be below the square
// of the sum of their radii), filled as far as the variant's terms need.
template <bool Damping, bool Friction, bool Rolling, bool Twisting>
PKDDEM_HOT_INLINE SsdemFrame sphere_frame(const SsdemSphere &p, const SsdemSphere &n,
                                          const Vec3 &rho, double rsq,
                                          const SsdemHistory &history)
{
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
  if constexpr (Damping || Rolling || Twisting) {
    f.u_pred = surface_velocity(p.v_pred, p.omega_pred, n.v_pred, n.omega_pred);
    f.reduced_mass = reduced_mass(p.mass, n.mass);
  } else {
    f.u_pred = Vec3();
  }
  f.u_drift = (Damping || Friction) ? surface_velocity(p.v, p.omega, n.v, n.omega) : Vec3();
  if constexpr (Friction) f.twist_rate = 0.5 * dot(p.omega + n.omega, history.normal);
  if constexpr (Rolling) {
    f.roll_spin = f.lever_p * p.omega_pred - f.lever_n * n.omega_pred;
    f.roll_arm = p.radius * n.radius / radsum;
  }
  if constexpr (Twisting) {
    f.twist_spin = dot(n.omega_pred - p.omega_pred, f.normal);
    f.contact_radius_sq = p.radius * p.radius - f.lever_p * f.lever_p;
  }
  return f;
}

// Evaluates the contact of spheres p and n (the order is the caller's: p must be the same
// particle of the pair every step, since `history` is kept in p's frame). Returns false, leaving
// `out` untouched, when the spheres do not overlap. update_history = false evaluates without
// advancing the spring or the age (LAMMPS's setup and single()).
template <bool Damping, bool Friction, bool Rolling, bool Twisting, bool LimitDamping = false>
PKDDEM_HOT_INLINE bool ssdem_contact(const SsdemParams &c, const SsdemSphere &p,
                                     const SsdemSphere &n, SsdemHistory &history, double dt,
                                     bool update_history, SsdemContact &out)
{
  const Vec3 rho = n.x - p.x;
  const double rsq = norm2(rho);
  const double radsum = p.radius + n.radius;
  if (rsq >= radsum * radsum) return false;
  const SsdemFrame f = sphere_frame<Damping, Friction, Rolling, Twisting>(p, n, rho, rsq, history);
  ssdem_law<Damping, Friction, Rolling, Twisting, LimitDamping>(c, f, history, dt,
                                                               update_history, out);
  return true;
}

// A sphere p against a wall (infinite mass, infinite radius) whose nearest point, normal and
// overlap are `touch` (core/wall_geometry.h: wall_contact), and whose material at that point
// moves with `wall_velocity` and spins with `wall_spin` (both zero for a fixed wall). Forces
// and torques are on p (on the wall: -force, torque_n). The lever arm to the contact point is
// the distance from p's centre to it; rolling friction's arm is p's radius (the reduced radius
// of a sphere and a flat surface).
template <bool Damping, bool Friction, bool Rolling, bool Twisting, bool LimitDamping = false>
PKDDEM_HOT_INLINE void ssdem_wall_contact(const SsdemParams &c, const SsdemSphere &p,
                                          const Vec3 &normal_to_sphere, double overlap,
                                          const Vec3 &wall_velocity, const Vec3 &wall_spin,
                                          SsdemHistory &history, double dt, bool update_history,
                                          SsdemContact &out)
{
  SsdemFrame f;
  f.normal = -normal_to_sphere;    // from p towards the wall
  f.overlap = overlap;
  f.lever_p = p.radius - overlap;
  f.lever_n = 0.0;
  auto surface_velocity = [&](const Vec3 &vp, const Vec3 &wp) {
    return (wall_velocity - vp) + f.lever_p * cross(f.normal, wp);
  };
  if constexpr (Damping || Rolling || Twisting) {
    f.u_pred = surface_velocity(p.v_pred, p.omega_pred);
    f.reduced_mass = p.mass;
  } else {
    f.u_pred = Vec3();
  }
  f.u_drift = (Damping || Friction) ? surface_velocity(p.v, p.omega) : Vec3();
  if constexpr (Friction) f.twist_rate = 0.5 * dot(p.omega + wall_spin, history.normal);
  if constexpr (Rolling) {
    f.roll_spin = f.lever_p * (p.omega_pred - wall_spin);
    f.roll_arm = p.radius;
  }
  if constexpr (Twisting) {
    f.twist_spin = dot(wall_spin - p.omega_pred, f.normal);
    f.contact_radius_sq = p.radius * p.radius - f.lever_p * f.lever_p;
  }
  ssdem_law<Damping, Friction, Rolling, Twisting, LimitDamping>(c, f, history, dt,
                                                               update_history, out);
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
