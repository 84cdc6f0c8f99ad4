// pkddem unit tests: one gravity evaluation, compiled once with the core and once more for
// each build of the kernels as one version alone, in a namespace of its own
// (pkddem_add_gravity_version in cmake/PkddemCore.cmake), so test_gravity_kernel_versions.cpp
// runs the versions side by side. Its types are plain, outside those namespaces.
#ifndef PKDDEM_TESTS_GRAVITY_VERSION_PROBE_H
#define PKDDEM_TESTS_GRAVITY_VERSION_PROBE_H

#include <vector>

namespace pkddem_test {

struct GravityProbeCase {
  std::vector<double> x, m, eps;    // 3 coordinates, a mass and a softening per particle
  double theta = 0.5;
  int order = 4;
  int softening = 0;    // GravitySoftening: 0 none, 1 plummer, 2 spline
  bool periodic = false;
  double box_lo[3] = {0.0, 0.0, 0.0}, box_len[3] = {0.0, 0.0, 0.0};
};

struct GravityProbeResult {
  std::vector<double> acc, pot;
};

}    // namespace pkddem_test

// The same function in each namespace: the core's (pkddem, its kernels picked by the
// resolver), and each kernel version alone.
namespace pkddem {
void gravity_probe(const pkddem_test::GravityProbeCase &c, pkddem_test::GravityProbeResult &out);
}
namespace pkddem_kernels_baseline {
void gravity_probe(const pkddem_test::GravityProbeCase &c, pkddem_test::GravityProbeResult &out);
}
namespace pkddem_kernels_x86_64_v3 {
void gravity_probe(const pkddem_test::GravityProbeCase &c, pkddem_test::GravityProbeResult &out);
}
namespace pkddem_kernels_x86_64_v4 {
void gravity_probe(const pkddem_test::GravityProbeCase &c, pkddem_test::GravityProbeResult &out);
}

#endif
