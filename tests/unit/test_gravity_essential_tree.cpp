// The locally essential trees' wire format (core/gravity_essential_tree.h): what one rank packs
// is what the other unpacks, and a piece whose counts do not add up is refused.
#include "core/gravity_essential_tree.h"
#include "core/gravity_tree.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

using namespace pkddem;

namespace {

struct Cloud {
  std::vector<double> x, m, eps;
  int size() const { return static_cast<int>(m.size()); }
};

// n particles in [lo, lo + 1)^3 with masses and softenings of their own
Cloud cloud(int n, double lo, unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Cloud c;
  for (int i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) c.x.push_back(lo + u(rng));
    c.m.push_back(0.5 + u(rng));
    c.eps.push_back(0.001 + 0.01 * u(rng));
  }
  return c;
}

GravityOptions periodic_spline()
{
  GravityOptions opt;
  opt.theta = 0.6;
  opt.softening = GravitySoftening::spline;
  opt.periodic = true;
  opt.box_lo = {0.0, 0.0, 0.0};
  opt.box_len = {2.0, 2.0, 2.0};
  return opt;
}

// an export of one half of a periodic box for the other: several roots (one per image),
// nodes of each kind (childless cells, cells with children, cells with particles)
GravityExport half_for_other_half(const GravityOptions &opt)
{
  const Cloud b = cloud(600, 1.0, 11);
  GravityTree tree(opt);
  tree.build(b.size(), b.x.data(), b.m.data(), b.eps.data());
  GravityExport piece;
  tree.export_for({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, piece, 0.011);
  return piece;
}

bool same_bytes(const GravityExport &a, const GravityExport &b)
{
  return a.roots == b.roots && a.nodes.size() == b.nodes.size() &&
      a.particles.size() == b.particles.size() &&
      std::memcmp(a.nodes.data(), b.nodes.data(),
                  sizeof(GravityNodeRecord) * a.nodes.size()) == 0 &&
      std::memcmp(a.particles.data(), b.particles.data(),
                  sizeof(GravityParticleRecord) * a.particles.size()) == 0;
}

}    // namespace

TEST(GravityEssentialTree, PackThenUnpackIsTheSameExport)
{
  const GravityExport piece = half_for_other_half(periodic_spline());
  ASSERT_EQ(piece.roots.size(), 27u);
  bool childless = false, parent = false, with_particles = false;
  for (const GravityNodeRecord &n : piece.nodes) {
    childless |= n.child < 0 && n.first < 0;
    parent |= n.child >= 0;
    with_particles |= n.first >= 0;
  }
  EXPECT_TRUE(childless && parent && with_particles);

  // two pieces back to back, as one rank's send buffer holds them
  std::vector<double> buffer{42.0};
  gravity_export_pack(piece, buffer);
  const std::size_t first_end = buffer.size();
  GravityExport empty;
  gravity_export_pack(empty, buffer);
  EXPECT_EQ(first_end - 1, 3 + piece.roots.size() + 43 * piece.nodes.size() +
                               5 * piece.particles.size());
  EXPECT_EQ(buffer.size() - first_end, 3u);

  GravityExport back;
  ASSERT_TRUE(gravity_export_unpack(buffer.data() + 1, first_end - 1, back));
  EXPECT_TRUE(same_bytes(piece, back));
  GravityExport back_empty;
  ASSERT_TRUE(gravity_export_unpack(buffer.data() + first_end, 3, back_empty));
  EXPECT_TRUE(back_empty.roots.empty() && back_empty.nodes.empty() &&
              back_empty.particles.empty());
}

TEST(GravityEssentialTree, UnpackedExportGivesTheSameForces)
{
  const GravityOptions opt = periodic_spline();
  const GravityExport piece = half_for_other_half(opt);
  std::vector<double> buffer;
  gravity_export_pack(piece, buffer);
  GravityExport back;
  ASSERT_TRUE(gravity_export_unpack(buffer.data(), buffer.size(), back));

  const Cloud a = cloud(500, 0.0, 12);
  GravityTree tree(opt);
  tree.build(a.size(), a.x.data(), a.m.data(), a.eps.data());
  const GravityCellRecord moments = tree.total_moments({1.0, 1.0, 1.0});
  std::vector<double> acc1(3 * a.size(), 0.0), acc2 = acc1, pot1(a.size(), 0.0), pot2 = pot1;
  tree.evaluate({&piece}, &moments, acc1.data(), pot1.data(), nullptr);
  tree.evaluate({&back}, &moments, acc2.data(), pot2.data(), nullptr);
  EXPECT_EQ(acc1, acc2);
  EXPECT_EQ(pot1, pot2);
}

TEST(GravityEssentialTree, UnpackRefusesCountsThatDoNotAddUp)
{
  const GravityExport piece = half_for_other_half(periodic_spline());
  std::vector<double> buffer;
  gravity_export_pack(piece, buffer);
  GravityExport out;
  EXPECT_FALSE(gravity_export_unpack(buffer.data(), buffer.size() - 1, out));    // truncated
  EXPECT_TRUE(out.nodes.empty());
  buffer.push_back(0.0);
  EXPECT_FALSE(gravity_export_unpack(buffer.data(), buffer.size(), out));        // one too many
  buffer.pop_back();
  std::vector<double> bad = buffer;
  bad[1] = -1.0;    // a negative node count
  EXPECT_FALSE(gravity_export_unpack(bad.data(), bad.size(), out));
  bad = buffer;
  bad[0] += 0.5;    // not a whole count
  EXPECT_FALSE(gravity_export_unpack(bad.data(), bad.size(), out));
  EXPECT_FALSE(gravity_export_unpack(buffer.data(), 2, out));
  EXPECT_TRUE(gravity_export_unpack(buffer.data(), buffer.size(), out));
}

TEST(GravityEssentialTree, TargetBoxRoundTrip)
{
  const double x[] = {0.5, -1.0, 2.0, -0.25, 3.0, 1.0, 0.75, 0.0, -2.0};
  const double eps[] = {0.1, 0.3, 0.2};
  const GravityTargetBox box = gravity_target_box(3, x, eps, 0.05);
  EXPECT_TRUE(box.has_targets);
  EXPECT_EQ(box.lo.x, -0.25);
  EXPECT_EQ(box.lo.y, -1.0);
  EXPECT_EQ(box.lo.z, -2.0);
  EXPECT_EQ(box.hi.x, 0.75);
  EXPECT_EQ(box.hi.y, 3.0);
  EXPECT_EQ(box.hi.z, 2.0);
  EXPECT_EQ(box.eps_max, 0.3);
  EXPECT_EQ(gravity_target_box(3, x, nullptr, 0.05).eps_max, 0.05);

  double wire[kGravityTargetBoxDoubles];
  gravity_target_box_pack(box, wire);
  const GravityTargetBox back = gravity_target_box_unpack(wire);
  EXPECT_EQ(back.has_targets, box.has_targets);
  EXPECT_EQ(back.eps_max, box.eps_max);
  EXPECT_EQ(back.lo.x, box.lo.x);
  EXPECT_EQ(back.lo.y, box.lo.y);
  EXPECT_EQ(back.lo.z, box.lo.z);
  EXPECT_EQ(back.hi.x, box.hi.x);
  EXPECT_EQ(back.hi.y, box.hi.y);
  EXPECT_EQ(back.hi.z, box.hi.z);

  const GravityTargetBox none = gravity_target_box(0, nullptr, nullptr, 0.05);
  gravity_target_box_pack(none, wire);
  EXPECT_FALSE(gravity_target_box_unpack(wire).has_targets);
  EXPECT_EQ(gravity_target_box_unpack(wire).eps_max, 0.05);
}
