// pkddem: the state the soft-sphere contact law (ssdem_contact.h) works on: the two bodies,
// a contact's memory, its frame and its result. Engine-free.
#ifndef PKDDEM_CORE_SSDEM_TYPES_H
#define PKDDEM_CORE_SSDEM_TYPES_H

#include "vec3.h"

#include <cmath>
#include <limits>

namespace pkddem {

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

}    // namespace pkddem

#endif
