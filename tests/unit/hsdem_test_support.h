// pkddem unit tests: building hard spheres for the HSDEM kernels.
#ifndef PKDDEM_TESTS_HSDEM_TEST_SUPPORT_H
#define PKDDEM_TESTS_HSDEM_TEST_SUPPORT_H

#include "core/hard_sphere.h"

namespace pkddem::testing {

inline HardSphere sphere(Vec3 x, double r, double m, Vec3 v = {}, Vec3 w = {})
{
  HardSphere s;
  s.x = x;
  s.v = v;
  s.w = w;
  s.r = r;
  s.m = m;
  return s;
}

}    // namespace pkddem::testing

#endif
