// pkddem unit tests: gravity_version_probe.h's evaluation. Compiled into the unit tests as it
// is, and once per kernel version with pkddem renamed (tests/CMakeLists.txt).
#include "gravity_version_probe.h"

#include "core/gravity_tree.h"

namespace pkddem {

void gravity_probe(const pkddem_test::GravityProbeCase &c, pkddem_test::GravityProbeResult &out)
{
  GravityOptions opt;
  opt.theta = c.theta;
  opt.order = c.order;
  opt.softening = static_cast<GravitySoftening>(c.softening);
  opt.periodic = c.periodic;
  opt.box_lo = Vec3::load(c.box_lo);
  opt.box_len = Vec3::load(c.box_len);
  const int n = static_cast<int>(c.m.size());
  GravityTree tree(opt);
  tree.build(n, c.x.data(), c.m.data(), c.eps.data());
  out.acc.assign(3 * static_cast<std::size_t>(n), 0.0);
  out.pot.assign(n, 0.0);
  tree.evaluate({}, nullptr, out.acc.data(), out.pot.data(), nullptr);
}

}    // namespace pkddem
