#include "core/hsdem_drift.h"
#include "core/hsdem_candidates.h"
#include "hsdem_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

using namespace pkddem;
using pkddem::testing::sphere;

namespace {

std::vector<std::pair<int, int>> all_pairs(int n)
{
  std::vector<std::pair<int, int>> p;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) p.emplace_back(i, j);
  return p;
}

std::vector<int64_t> tags_of(int n, int64_t first = 1)
{
  std::vector<int64_t> t(n);
  for (int i = 0; i < n; ++i) t[i] = first + i;
  return t;
}

WallSpec plane(Vec3 origin, Vec3 orient)
{
  WallSpec w;
  w.geometry.type = WallType::Plane;
  w.geometry.origin = origin;
  w.geometry.orient = orient;
  normalize_wall(w.geometry);
  return w;
}

// the six faces of [0, L]^3
std::vector<WallSpec> box(double L)
{
  return {plane({0, 0, 0}, {1, 0, 0}), plane({L, 0, 0}, {-1, 0, 0}),
          plane({0, 0, 0}, {0, 1, 0}), plane({0, L, 0}, {0, -1, 0}),
          plane({0, 0, 0}, {0, 0, 1}), plane({0, 0, L}, {0, 0, -1})};
}

double energy(const std::vector<HardSphere> &b, const std::vector<char> *dead = nullptr)
{
  double e = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i)
    if (!dead || !(*dead)[i]) e += hsdem_kinetic_energy(b[i]);
  return e;
}

// 6^3 sites of a box of side 1, 200 taken, random velocities and spins (seeded)
std::vector<HardSphere> gas(int n, double r, unsigned seed)
{
  // uniform in [-1, 1) from the top 53 bits: the same numbers with any standard library
  std::mt19937_64 rng(seed);
  auto u = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1p-52 - 1.0; };
  std::vector<HardSphere> b;
  for (int k = 0; k < 216 && static_cast<int>(b.size()) < n; ++k) {
    const Vec3 x{(k % 6 + 0.5) / 6.0, (k / 6 % 6 + 0.5) / 6.0, (k / 36 + 0.5) / 6.0};
    const double m = 1.0 + 0.5 * (k % 3);    // unequal masses
    b.push_back(sphere(x, r, m, {u(), u(), u()}, {10 * u(), 10 * u(), 10 * u()}));
  }
  return b;
}

bool same_bits(const std::vector<HardSphere> &a, const std::vector<HardSphere> &b)
{
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double pa[9] = {a[i].x.x, a[i].x.y, a[i].x.z, a[i].v.x, a[i].v.y, a[i].v.z,
                          a[i].w.x, a[i].w.y, a[i].w.z};
    const double pb[9] = {b[i].x.x, b[i].x.y, b[i].x.z, b[i].v.x, b[i].v.y, b[i].v.z,
                          b[i].w.x, b[i].w.y, b[i].w.z};
    if (std::memcmp(pa, pb, sizeof pa) != 0) return false;
  }
  return true;
}

double worst_overlap(const std::vector<HardSphere> &b, const std::vector<WallSpec> &walls)
{
  double worst = -1e300;
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (std::size_t j = i + 1; j < b.size(); ++j)
      worst = std::max(worst, b[i].r + b[j].r - norm(b[j].x - b[i].x));
    for (const WallSpec &w : walls) worst = std::max(worst, b[i].r - wall_distance(w.geometry, b[i].x));
  }
  return worst;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}    // namespace

TEST(HsdemDrift, NewtonsCradle)
{
  // five equal spheres touching in a row (exact binary positions), the first moving in
  std::vector<HardSphere> b;
  for (int k = 0; k < 5; ++k) b.push_back(sphere({2.0 * k, 0, 0}, 1.0, 1.0));
  b[0].v = {1.0, 0, 0};
  HsdemDrift d;
  ASSERT_TRUE(d.begin(0.5, b, tags_of(5), {}, all_pairs(5), nullptr, 0.0));
  ASSERT_TRUE(d.run_all());
  const auto &f = d.finish();
  EXPECT_EQ(d.counts().collisions, 4);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(norm(f[k].v), 0.0, 1e-12) << k;
  EXPECT_NEAR(f[4].v.x, 1.0, 1e-12);
  EXPECT_NEAR(f[4].x.x, 8.5, 1e-12);
  EXPECT_NEAR(f[0].x.x, 0.0, 1e-12);
}

TEST(HsdemDrift, HeadOnPairCollidesAtThePredictedTime)
{
  // gap 1 closing at 2: contact at t = 0.5, then elastic equal masses swap velocities
  std::vector<HardSphere> b = {sphere({0, 0, 0}, 1.0, 1.0, {1, 0, 0}),
                               sphere({3, 0, 0}, 1.0, 1.0, {-1, 0, 0})};
  HsdemDrift d;
  ASSERT_TRUE(d.begin(1.0, b, tags_of(2), {}, all_pairs(2), nullptr, 0.0));
  HsdemEvent ev;
  ASSERT_TRUE(d.next_event(false, ev));
  EXPECT_DOUBLE_EQ(ev.t, 0.5);
  EXPECT_FALSE(d.next_event(true, ev));    // nothing shared: no boundary events
  EXPECT_FALSE(d.process_interior_before(std::numeric_limits<double>::infinity()));
  const auto &f = d.finish();
  EXPECT_DOUBLE_EQ(f[0].x.x, 0.0);    // 0.5 in, 0.5 back
  EXPECT_DOUBLE_EQ(f[1].x.x, 3.0);
  EXPECT_DOUBLE_EQ(f[0].v.x, -1.0);
}

TEST(HsdemDrift, WallBounceOffStaticAndMovingPlanes)
{
  const std::vector<WallSpec> floor = {plane({0, 0, 0}, {0, 0, 1})};
  HsdemDrift::Options o;
  o.e = {0.5, 1.0};
  // falling at 2 from 1 above contact: hits at t = 0.5, leaves at 1, 0.5 up at t = 1
  {
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(1.0, {sphere({0, 0, 2}, 1.0, 1.0, {1, 0, -2})}, {}, {}, {}, &floor, 0.0));
    ASSERT_TRUE(d.run_all());
    const auto &f = d.finish();
    EXPECT_EQ(d.counts().wall_collisions, 1);
    EXPECT_NEAR(f[0].v.z, 1.0, 1e-15);
    EXPECT_NEAR(f[0].x.z, 1.5, 1e-15);
    EXPECT_NEAR(f[0].x.x, 1.0, 1e-15);
  }
  // receding from the wall: never
  {
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(10.0, {sphere({0, 0, 1}, 1.0, 1.0, {0, 0, 0.1})}, {}, {}, {}, &floor, 0.0));
    HsdemEvent ev;
    EXPECT_FALSE(d.next_event(false, ev));
    ASSERT_TRUE(d.run_all());
    EXPECT_EQ(d.counts().wall_collisions, 0);
  }
  // a floor rising at 1, from z = -1 at absolute time 0 (t_wall0 = 1 puts it at 0 now),
  // catches a sphere at rest 1 above contact at t = 1: leaves at (1 + en) 1 = 1.5
  {
    std::vector<WallSpec> lift = {plane({0, 0, -1}, {0, 0, 1})};
    lift[0].motion.velocity = {0, 0, 1};
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(2.0, {sphere({0, 0, 2}, 1.0, 1.0)}, {}, {}, {}, &lift, 1.0));
    HsdemEvent ev;
    ASSERT_TRUE(d.next_event(false, ev));
    EXPECT_NEAR(ev.t, 1.0, 1e-15);
    ASSERT_TRUE(d.run_all());
    const auto &f = d.finish();
    EXPECT_NEAR(f[0].v.z, 1.5, 1e-15);
    EXPECT_NEAR(f[0].x.z, 3.5, 1e-14);
  }
}

TEST(HsdemDrift, WallBounceOffAnOscillatingPlane)
{
  // z_wall = A sin(2 pi f t): a sphere at rest with its bottom at A/2 is hit at 2 pi f t = pi/6
  // by the wall moving at A 2 pi f cos(pi/6); found by wall_first_contact to wall_tolerance
  const double A = 0.1, f = 1.0, R = 0.5;
  std::vector<WallSpec> w = {plane({0, 0, 0}, {0, 0, 1})};
  w[0].motion.osc_ampl = A;
  w[0].motion.osc_freq = f;
  HsdemDrift::Options o;
  o.e = {1.0, 1.0};
  HsdemDrift d(o);
  ASSERT_TRUE(d.begin(0.2, {sphere({0, 0, R + 0.5 * A}, R, 1.0)}, {}, {}, {}, &w, 0.0));
  HsdemEvent ev;
  ASSERT_TRUE(d.next_event(false, ev));
  const double t_hit = 1.0 / 12.0, w_speed = A * 2.0 * M_PI * f * std::cos(M_PI / 6.0);
  // contact is found within wall_tolerance R = 5e-11 of the gap, met at about w_speed
  EXPECT_NEAR(ev.t, t_hit, 1e-9);
  ASSERT_TRUE(d.run_all());
  EXPECT_EQ(d.counts().wall_collisions, 1);    // the wall decelerates: no second hit
  EXPECT_NEAR(d.body(0).v.z, 2.0 * w_speed, 1e-8);
}

TEST(HsdemDrift, MergeKeepsTheLowerTagAndConserves)
{
  std::vector<HardSphere> b = {sphere({3, 0, 0}, 1.0, 2.0, {-1, 0.1, 0}, {0, 0, 1}),
                               sphere({0, 0.5, 0}, 1.0, 1.0, {1, 0, 0})};
  HsdemDrift::Options o;
  o.outcome = kHsdemMerge;
  HsdemDrift d(o);
  // tags: body 1 has the lower tag, so it survives at index 1
  ASSERT_TRUE(d.begin(2.0, b, {20, 10}, {}, all_pairs(2), nullptr, 0.0));
  ASSERT_TRUE(d.run_all());
  const auto &f = d.finish();
  EXPECT_EQ(d.counts().merges, 1);
  EXPECT_FALSE(d.dead()[1]);
  EXPECT_TRUE(d.dead()[0]);
  EXPECT_EQ(f[1].m, 3.0);
  const Vec3 P0 = b[0].m * b[0].v + b[1].m * b[1].v;
  EXPECT_NEAR(norm(f[1].m * f[1].v - P0), 0.0, 1e-14);
}

// a (tag 1) and b (tag 2) merge at t = 0.2 at the origin; c comes in along x and meets the
// merged body (R = 2^(1/3) r) at t = 0.5, though it is a candidate of neither a nor b: only the
// pair (a, b) is given, as a margin of 0.1 around r_i + r_j would give them (every body moves
// less than margin/2 in the drift)
std::vector<HardSphere> survivor_case()
{
  return {sphere({0, -0.51, 0}, 0.5, 1.0, {0, 0.05, 0}),
          sphere({0, 0.51, 0}, 0.5, 1.0, {0, -0.05, 0}),
          sphere({0.5 + std::cbrt(2.0) * 0.5 + 0.5 * 0.04, 0, 0}, 0.5, 1.0, {-0.04, 0, 0})};
}

TEST(HsdemDrift, MergedBodyIsSearchedAgainstBodiesWithinItsNewReach)
{
  const std::vector<HardSphere> b = survivor_case();
  // c is farther than r + r + 0.1 from a and from b at t = 0 and at the merge
  ASSERT_GT(norm(b[2].x - b[0].x), 1.1);
  ASSERT_GT(norm(b[2].x + 0.2 * b[2].v - (b[0].x + 0.2 * b[0].v)), 1.1);
  HsdemDrift::Options o;
  o.outcome = kHsdemMerge;
  o.record = true;
  for (double margin : {-1.0, 0.1}) {
    o.candidate_margin = margin;
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(1.0, b, tags_of(3), {}, {{0, 1}}, nullptr, 0.0));
    ASSERT_TRUE(d.run_all());
    if (margin < 0.0) {    // inheritance only: c passes into the merged body
      EXPECT_EQ(d.counts().merges, 1);
      continue;
    }
    ASSERT_EQ(d.counts().merges, 2);
    ASSERT_EQ(d.records().size(), 2u);
    EXPECT_NEAR(d.records()[0].t, 0.2, 1e-15);
    EXPECT_NEAR(d.records()[1].t, 0.5, 1e-14);
    EXPECT_EQ(d.records()[1].tag_j, 3);
  }
}

TEST(HsdemDrift, BodyGrownOnAnotherRankIsSearchedAgain)
{
  // as received from the rank that executed the merge: a takes the merged state at t = 0.2, b
  // is killed; c (local here) is then found and met at t = 0.5
  const std::vector<HardSphere> b = survivor_case();
  HsdemDrift::Options o;
  o.outcome = kHsdemMerge;
  o.candidate_margin = 0.1;
  HsdemDrift d(o);
  ASSERT_TRUE(d.begin(1.0, b, tags_of(3), {1, 1, 0}, {{0, 1}}, nullptr, 0.0));
  HardSphere a = b[0], c = b[1];
  a.x += 0.2 * a.v;
  c.x += 0.2 * c.v;
  const HardSphere merged = hsdem_merge(a, c);
  d.set_body(0, merged, 0.2);
  d.kill_body(1);
  HsdemEvent ev;
  ASSERT_TRUE(d.next_event(true, ev));
  EXPECT_NEAR(ev.t, 0.5, 1e-14);
  EXPECT_EQ(std::min(ev.i, ev.j), 0);
  EXPECT_EQ(std::max(ev.i, ev.j), 2);
}

// The growth search against every body: after set_body makes k larger at time t, k's
// candidates are the ones it had and every live body p with |x_p(t) - x_k| < R_k + r_p + margin
// (x_p(t) computed as the drift computes it), and each such p has k among its own. Growths at
// several times (the grid is built at the first, later ones find bodies that moved since),
// larger each time (the search's reach grows with the largest radius), bodies killed before
// and after the grid is built, and grown bodies placed beyond the other bodies' extent.
TEST(HsdemDrift, GrowthSearchFindsWhatABruteForceSearchFinds)
{
  const double margin = 0.05, dt = 1.0, side = 1.5;
  std::mt19937_64 rng(17);
  auto u = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1p-53; };    // [0, 1)
  std::vector<HardSphere> b;
  for (int k = 0; k < 1000; ++k) {
    // at most 0.9 margin / 2 in the drift, as the margin requires
    const Vec3 v{u() - 0.5, u() - 0.5, u() - 0.5};
    b.push_back(sphere({side * u(), side * u(), side * u()}, 0.03 + 0.02 * u(), 1.0,
                       (0.9 * 0.5 * margin / dt / std::sqrt(0.75)) * v));
  }
  const int n = static_cast<int>(b.size());
  std::vector<std::pair<int, int>> pairs;
  hsdem_candidate_pairs(b, n, margin, pairs);
  HsdemDrift::Options o;
  o.candidate_margin = margin;
  o.overlap = kHsdemOverlapIgnore;    // (placed at random, some overlap)
  HsdemDrift d(o);
  ASSERT_TRUE(d.begin(dt, b, tags_of(n), {}, pairs, nullptr, 0.0));
  for (int k = 0; k < n; k += 7) d.kill_body(k);    // dead before the grid is built

  struct Growth {
    int k;
    double t, r;
    Vec3 x;
  };
  const std::vector<Growth> growths = {
      {1, 0.1, 0.1, {0.75, 0.75, 0.75}},        {2, 0.3, 0.2, {0.1, 1.4, 0.5}},
      {3, 0.35, 0.25, {-0.2, 0.75, 0.75}},      // beyond the extent, reaching into it
      {4, 0.5, 0.3, {side + 0.25, side + 0.1, 1.0}},
      {5, 0.7, 0.45, {1.0, 0.4, 0.8}},          {6, 0.8, 0.2, {5.0, 5.0, 5.0}}};    // none near
  long found = 0;
  for (const Growth &g : growths) {
    const std::vector<int> before = d.candidates(g.k);
    HardSphere s = d.body(g.k);
    s.x = g.x;
    s.r = g.r;
    d.set_body(g.k, s, g.t);
    std::vector<int> expected = before;
    for (int p = 0; p < n; ++p) {
      if (p == g.k || d.dead()[p]) continue;
      const HardSphere &q = d.body(p);
      const Vec3 at = q.x + (g.t - d.body_time(p)) * q.v;
      const double reach = g.r + q.r + margin;
      if (norm2(at - g.x) < reach * reach) expected.push_back(p);
    }
    std::sort(expected.begin(), expected.end());
    expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
    std::vector<int> got = d.candidates(g.k);
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected) << "body " << g.k << " grown to " << g.r << " at t = " << g.t;
    EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end()) << "listed twice";
    for (int p : got) {
      const auto &theirs = d.candidates(p);
      EXPECT_NE(std::find(theirs.begin(), theirs.end(), g.k), theirs.end()) << p;
    }
    found += static_cast<long>(expected.size() - before.size());
    if (g.k == 3) {
      for (int k = 8; k < n; k += 11) d.kill_body(k);    // dead after the grid was built
    }
  }
  std::printf("the grown bodies found %ld bodies beyond their candidate pairs\n", found);
  EXPECT_GT(found, 150);

  // A body that grew after the grid was built sits at its new place (a merge moves it to the
  // centre of mass), not where it was binned: body 10 grows at the corner opposite to where
  // it was, and body 12 grows beside it there, beyond any cell near body 10's old place.
  const Vec3 old_place = d.body(10).x;
  auto far_side = [&](double x) { return x < 0.5 * side ? side - 0.05 : 0.05; };
  HardSphere moved = d.body(10), beside = d.body(12);
  moved.x = {far_side(old_place.x), far_side(old_place.y), far_side(old_place.z)};
  moved.r = beside.r = 0.2;
  beside.x = moved.x + Vec3{moved.x.x > 0.5 * side ? 0.35 : -0.35, 0.0, 0.0};
  d.set_body(10, moved, 0.92);
  d.set_body(12, beside, 0.95);
  const auto &of_12 = d.candidates(12);
  EXPECT_NE(std::find(of_12.begin(), of_12.end(), 10), of_12.end())
      << "body 12 did not find body 10, which grew and moved after it was binned";    // the grown bodies reached many bodies beyond their old pairs
}

TEST(HsdemDrift, MergeEscapeBouncesFastPairs)
{
  std::vector<HardSphere> b = {sphere({0, 0, 0}, 1.0, 1.0, {1, 0, 0}),
                               sphere({3, 0, 0}, 1.0, 1.0, {-1, 0, 0})};
  HsdemDrift::Options o;
  o.outcome = kHsdemMergeEscape;
  o.G = 1.0;    // v_esc = sqrt(2): impact at 2 escapes
  HsdemDrift d(o);
  ASSERT_TRUE(d.begin(1.0, b, tags_of(2), {}, all_pairs(2), nullptr, 0.0));
  ASSERT_TRUE(d.run_all());
  EXPECT_EQ(d.counts().merges, 0);
  EXPECT_EQ(d.counts().collisions, 1);
  o.G = 4.0;    // v_esc = 2 sqrt(2): merges
  HsdemDrift d2(o);
  ASSERT_TRUE(d2.begin(1.0, b, tags_of(2), {}, all_pairs(2), nullptr, 0.0));
  ASSERT_TRUE(d2.run_all());
  EXPECT_EQ(d2.counts().merges, 1);
}

TEST(HsdemDrift, OverlapsAtTheStartOfTheDrift)
{
  // overlapping by 0.5 and approaching
  const std::vector<HardSphere> b = {sphere({0, 0, 0}, 1.0, 1.0, {1, 0, 0}),
                                     sphere({1.5, 0, 0}, 1.0, 3.0, {-1, 0, 0})};
  HsdemDrift::Options o;
  {    // error: reported with both tags and the depth, nothing processed
    HsdemDrift d(o);
    EXPECT_FALSE(d.begin(1.0, b, {7, 42}, {}, all_pairs(2), nullptr, 0.0));
    ASSERT_EQ(d.overlaps().size(), 1u);
    EXPECT_EQ(d.overlaps()[0].tag_i, 7);
    EXPECT_EQ(d.overlaps()[0].tag_j, 42);
    EXPECT_DOUBLE_EQ(d.overlaps()[0].depth, 0.5);
    EXPECT_TRUE(d.failed());
    EXPECT_NE(d.error().find("7 and 42"), std::string::npos) << d.error();
    EXPECT_FALSE(d.run_all());
  }
  {    // ignore: they pass through each other
    o.overlap = kHsdemOverlapIgnore;
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(1.0, b, {7, 42}, {}, all_pairs(2), nullptr, 0.0));
    ASSERT_TRUE(d.run_all());
    EXPECT_EQ(d.counts().collisions, 0);
    EXPECT_EQ(d.counts().overlaps, 1);
  }
  {    // repel: resolved at once as if touching
    o.overlap = kHsdemOverlapRepel;
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(1.0, b, {7, 42}, {}, all_pairs(2), nullptr, 0.0));
    HsdemEvent ev;
    ASSERT_TRUE(d.next_event(false, ev));
    EXPECT_EQ(ev.t, 0.0);
    ASSERT_TRUE(d.run_all());
    EXPECT_EQ(d.counts().collisions, 1);
    EXPECT_LT(d.body(0).v.x, 0.0);
  }
  {    // adjust: moved apart to touching (centre of mass kept), then a collision at t = 0
    o.overlap = kHsdemOverlapAdjust;
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(1.0, b, {7, 42}, {}, all_pairs(2), nullptr, 0.0));
    EXPECT_NEAR(norm(d.body(1).x - d.body(0).x), 2.0, 1e-15);
    EXPECT_NEAR(d.body(0).x.x + 3.0 * d.body(1).x.x, 4.5, 1e-15);
    ASSERT_TRUE(d.run_all());
    EXPECT_EQ(d.counts().collisions, 1);
  }
  {    // a body in a wall, adjusted out along the normal
    const std::vector<WallSpec> floor = {plane({0, 0, 0}, {0, 0, 1})};
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(1.0, {sphere({0, 0, 0.25}, 1.0, 1.0)}, {}, {}, {}, &floor, 0.0));
    EXPECT_EQ(d.overlaps().at(0).wall, 0);
    EXPECT_NEAR(d.overlaps()[0].depth, 0.75, 1e-15);
    EXPECT_NEAR(d.body(0).x.z, 1.0, 1e-15);
  }
}

TEST(HsdemDrift, InelasticCollapseTerminatesWithoutGainingEnergy)
{
  // a sphere squeezed between two others closing on it; en = 0.1 and en = 0.01 (below the
  // 1-D three-body collapse threshold 7 - 4 sqrt(3) ~ 0.072: infinitely many collisions in
  // finite time without the guard)
  for (double en : {0.1, 0.01}) {
    std::vector<HardSphere> b = {sphere({-2.5, 0, 0}, 1.0, 1.0, {1, 0, 0}),
                                 sphere({0, 0, 0}, 1.0, 1.0),
                                 sphere({2.2, 0, 0}, 1.0, 1.0, {-1, 0, 0})};
    HsdemDrift::Options o;
    o.e = {en, 1.0};
    o.max_pair_collisions_per_drift = en > 0.05 ? 2 : 64;    // 6 collisions at 0.1
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(5.0, b, tags_of(3), {}, all_pairs(3), nullptr, 0.0));
    ASSERT_TRUE(d.run_all()) << d.error();
    const auto &f = d.finish();
    EXPECT_GT(d.counts().collapse_events, 0) << "en " << en;
    EXPECT_LE(energy(f), energy(b) * (1.0 + 1e-14)) << "en " << en;    // round-off margin
    EXPECT_LT(worst_overlap(f, {}), 1e-12) << "en " << en;
  }
}

TEST(HsdemDrift, EventCapStopsARunawayWithAnError)
{
  std::vector<HardSphere> b = {sphere({-2.5, 0, 0}, 1.0, 1.0, {1, 0, 0}),
                               sphere({0, 0, 0}, 1.0, 1.0),
                               sphere({2.2, 0, 0}, 1.0, 1.0, {-1, 0, 0})};
  HsdemDrift::Options o;
  o.e = {0.01, 1.0};
  o.max_pair_collisions_per_drift = 1000000;    // guard off
  o.max_events_per_drift = 500;
  HsdemDrift d(o);
  ASSERT_TRUE(d.begin(5.0, b, tags_of(3), {}, all_pairs(3), nullptr, 0.0));
  EXPECT_FALSE(d.run_all());
  EXPECT_TRUE(d.failed());
  EXPECT_NE(d.error().find("500 events"), std::string::npos) << d.error();
  // the remedy, and no "hsdem:" of its own (the adapter names the fix)
  EXPECT_NE(d.error().find("smaller timestep"), std::string::npos) << d.error();
  EXPECT_NE(d.error().find("collapse N (now 1000000"), std::string::npos) << d.error();
  EXPECT_EQ(d.error().find("hsdem"), std::string::npos) << d.error();
  HsdemEvent ev;
  EXPECT_FALSE(d.next_event(false, ev));
}

TEST(HsdemDrift, ElasticGasInABoxConservesEnergy)
{
  const int n = 200;
  const double r = 0.05;
  const std::vector<WallSpec> walls = box(1.0);
  std::vector<HardSphere> b = gas(n, r, 12345);
  HsdemDrift::Options o;
  o.e = {1.0, -1.0};    // elastic and perfectly rough: spins exchange energy too
  const double E0 = energy(b);
  long collisions = 0, wall_collisions = 0;
  for (int step = 0; step < 4; ++step) {    // four drifts, as a run of steps would
    HsdemDrift d(o);
    ASSERT_TRUE(d.begin(0.5, b, tags_of(n), {}, all_pairs(n), &walls, 0.5 * step)) << d.error();
    ASSERT_TRUE(d.run_all()) << d.error();
    b = d.finish();
    collisions += d.counts().collisions;
    wall_collisions += d.counts().wall_collisions;
    EXPECT_EQ(d.counts().collapse_events, 0);
  }
  EXPECT_GT(collisions, 1000);
  EXPECT_GT(wall_collisions, 100);
  // each collision rounds at ~1e-16 relative; thousands of them random-walk far below 1e-12
  EXPECT_NEAR(energy(b), E0, 1e-12 * E0);
  EXPECT_LT(worst_overlap(b, walls), 1e-12);    // touching to round-off at most
}

TEST(HsdemDrift, GroupingIntoInteriorAndBoundaryGivesIdenticalBits)
{
  const int n = 200;
  const std::vector<WallSpec> walls = box(1.0);
  const std::vector<HardSphere> b = gas(n, 0.05, 777);
  HsdemDrift::Options o;
  o.e = {0.7, 0.3};
  const auto pairs = all_pairs(n);
  // (a) one class, all events in time order
  HsdemDrift a(o);
  ASSERT_TRUE(a.begin(0.5, b, tags_of(n, 100), {}, pairs, &walls, 0.0));
  ASSERT_TRUE(a.run_all());
  const std::vector<HardSphere> fa = a.finish();
  EXPECT_GT(a.counts().collisions, 200);
  // (b) the slab x < 0.25 shared, driven as an adapter would
  std::vector<char> shared(n);
  for (int i = 0; i < n; ++i) shared[i] = b[i].x.x < 0.25;
  for (bool by_event : {true, false}) {
    HsdemDrift g(o);
    ASSERT_TRUE(g.begin(0.5, b, tags_of(n, 100), shared, pairs, &walls, 0.0));
    long boundary_events = 0, restarts = 0;
    for (;;) {
      HsdemEvent ev;
      const bool has_boundary = g.next_event(true, ev);
      const bool stopped = !has_boundary ? g.process_interior_before(kInf)
                           : by_event    ? g.process_interior_before(ev)
                                         : g.process_interior_before(ev.t);
      if (stopped) {    // an interior event made an earlier boundary event: look again
        ++restarts;
        continue;
      }
      if (!has_boundary) break;
      g.execute(ev);
      ++boundary_events;
    }
    EXPECT_FALSE(g.failed());
    EXPECT_GT(boundary_events, 100);
    EXPECT_GT(restarts, 0);
    const std::vector<HardSphere> fb = g.finish();
    EXPECT_EQ(g.counts().collisions, a.counts().collisions);
    EXPECT_EQ(g.counts().wall_collisions, a.counts().wall_collisions);
    EXPECT_TRUE(same_bits(fa, fb)) << (by_event ? "event limit" : "time limit");
  }
}

TEST(HsdemDrift, SetBodyRepredictsFromTheReceivedState)
{
  // two approaching bodies; body 1's state is overwritten (as from another rank) at t = 0.25
  std::vector<HardSphere> b = {sphere({0, 0, 0}, 1.0, 1.0, {1, 0, 0}),
                               sphere({10, 0, 0}, 1.0, 1.0, {0, 0, 0})};
  HsdemDrift d;
  ASSERT_TRUE(d.begin(10.0, b, tags_of(2), {0, 1}, all_pairs(2), nullptr, 0.0));
  HsdemEvent ev;
  ASSERT_TRUE(d.next_event(true, ev));
  EXPECT_DOUBLE_EQ(ev.t, 8.0);
  d.set_body(1, sphere({4.25, 0, 0}, 1.0, 1.0, {-1, 0, 0}), 0.25);
  ASSERT_TRUE(d.next_event(true, ev));
  // body 0 at 0.25 is at 0.25: gap 2 closing at 2
  EXPECT_DOUBLE_EQ(ev.t, 1.25);
  EXPECT_EQ(d.body_time(1), 0.25);
  d.kill_body(1);    // merged away elsewhere: no events left
  EXPECT_FALSE(d.next_event(true, ev));
  EXPECT_TRUE(d.dead()[1]);
}

// Rank A executes a boundary event and sends what changed (packed, as on the wire); rank B's
// copies of the bodies, a box length away (periodic images), take it: B's bodies end as A's,
// moved by the box length.
TEST(HsdemDrift, ChangesSentToAnotherRanksCopiesGiveTheSameState)
{
  const Vec3 box{7.0, 0.0, 0.0};
  for (int outcome : {kHsdemBounce, kHsdemMerge}) {
    std::vector<HardSphere> b = {sphere({3, 0, 0}, 1.0, 2.0, {-1, 0.1, 0}, {0, 0, 1}),
                                 sphere({0, 0.5, 0}, 1.0, 1.0, {1, 0, 0})};
    std::vector<HardSphere> images = b;
    for (auto &s : images) s.x += box;
    HsdemDrift::Options o;
    o.outcome = outcome;
    HsdemDrift a(o), copies(o);
    ASSERT_TRUE(a.begin(2.0, b, {20, 10}, {1, 1}, all_pairs(2), nullptr, 0.0));
    ASSERT_TRUE(copies.begin(2.0, images, {20, 10}, {1, 1}, all_pairs(2), nullptr, 0.0));
    HsdemEvent ev;
    ASSERT_TRUE(a.next_event(true, ev));
    std::vector<int> changed;
    const auto changes = a.execute_and_describe(ev, changed);
    ASSERT_EQ(changed, (std::vector<int>{1, 0}));    // the lower tag first: the survivor
    std::vector<double> wire(changes.size() * HsdemBodyChange::kSize);
    for (std::size_t k = 0; k < changes.size(); k++)
      changes[k].pack(&wire[k * HsdemBodyChange::kSize]);
    for (std::size_t k = 0; k < changes.size(); k++) {
      const auto c = HsdemBodyChange::unpack(&wire[k * HsdemBodyChange::kSize]);
      EXPECT_EQ(c.tag, a.tag(changed[k]));
      const int here = c.tag == 20 ? 0 : 1, partner = 1 - here;
      EXPECT_EQ(c.partner_tag, copies.tag(partner));
      if (c.dead) {
        copies.kill_body(here);
      } else {
        copies.set_body(here, copies.changed_state(here, c), c.t, partner);
      }
    }
    EXPECT_EQ(copies.dead(), a.dead()) << "outcome " << outcome;
    const auto &mine = a.finish();
    const auto &theirs = copies.finish();
    for (int k = 0; k < 2; k++) {
      if (a.dead()[k]) continue;
      auto same = [](const Vec3 &p, const Vec3 &q) { return p.x == q.x && p.y == q.y && p.z == q.z; };
      EXPECT_TRUE(same(theirs[k].v, mine[k].v)) << "outcome " << outcome;
      EXPECT_TRUE(same(theirs[k].w, mine[k].w)) << "outcome " << outcome;
      EXPECT_EQ(theirs[k].m, mine[k].m);
      EXPECT_EQ(theirs[k].r, mine[k].r);
      // the jump lands the image where A's body is, to the round-off of the box length
      EXPECT_LT(norm(theirs[k].x - box - mine[k].x), 1e-14) << "outcome " << outcome;
    }
  }
}

TEST(HsdemDrift, InteriorEventThatMakesAnEarlierBoundaryEventStops)
{
  // A (interior) hits B (interior) at t = 1; B then heads for C (shared) and would meet it at
  // t = 2, before the pending boundary event of the shared pair D, E at t = 3
  std::vector<HardSphere> b = {sphere({-3, 0, 0}, 1.0, 1.0, {1, 0, 0}),    // A
                               sphere({0, 0, 0}, 1.0, 1.0),                  // B
                               sphere({3, 0, 0}, 1.0, 1.0),                  // C
                               sphere({0, 10, 0}, 1.0, 1.0, {0, 1, 0}),      // D
                               sphere({0, 18, 0}, 1.0, 1.0, {0, -1, 0})};    // E
  HsdemDrift d;
  ASSERT_TRUE(d.begin(10.0, b, tags_of(5), {0, 0, 1, 1, 1}, all_pairs(5), nullptr, 0.0));
  HsdemEvent de;
  ASSERT_TRUE(d.next_event(true, de));
  EXPECT_DOUBLE_EQ(de.t, 3.0);
  EXPECT_TRUE(d.process_interior_before(de));
  HsdemEvent bc;
  ASSERT_TRUE(d.next_event(true, bc));
  EXPECT_DOUBLE_EQ(bc.t, 2.0);
  EXPECT_EQ(std::min(bc.i, bc.j), 1);
  EXPECT_EQ(std::max(bc.i, bc.j), 2);
  EXPECT_FALSE(d.process_interior_before(bc));    // nothing interior left before it
  EXPECT_EQ(d.execute(bc).size(), 2u);
  EXPECT_EQ(d.counts().collisions, 2);
}
