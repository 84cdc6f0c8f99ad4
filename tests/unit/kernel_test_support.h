// pkddem unit tests: building the kernels' inputs.
#ifndef PKDDEM_TESTS_KERNEL_TEST_SUPPORT_H
#define PKDDEM_TESTS_KERNEL_TEST_SUPPORT_H

#include "core/ssdem_contact.h"

namespace pkddem::testing {

// A sphere whose velocities are taken as those at the force's time (no prediction).
inline SsdemSphere sphere(Vec3 x, double radius, double mass, Vec3 v = {}, Vec3 omega = {})
{
  SsdemSphere s;
  s.x = x;
  s.v = s.v_pred = v;
  s.omega = s.omega_pred = omega;
  s.radius = radius;
  s.mass = mass;
  return s;
}

// kt < 0: the default 2/7 kn
inline SsdemParams params(double kn, double en = 1.0, double et = 1.0, double mus = 0.0,
                          double mur = 0.0, double mut = 0.0, double kt = -1.0)
{
  SsdemMaterial m;
  m.kn = kn;
  m.kt = kt < 0 ? 2.0 / 7.0 * kn : kt;
  m.en = en;
  m.et = et;
  m.mus = mus;
  m.mur = mur;
  m.mut = mut;
  return SsdemParams(m);
}

inline SsdemTerms all_terms()
{
  SsdemTerms t;
  t.damping = t.friction = t.rolling = t.twisting = true;
  return t;
}

}    // namespace pkddem::testing

#endif
