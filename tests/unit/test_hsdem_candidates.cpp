#include "core/hsdem_candidates.h"
#include "hsdem_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace pkddem;
using pkddem::testing::sphere;

namespace {

using Pairs = std::vector<std::pair<int, int>>;

// Every pair the grid must find, by looking at all of them (the same distance test).
Pairs brute_force(const std::vector<HardSphere> &b, int n_query, double margin)
{
  Pairs p;
  const int n = static_cast<int>(b.size());
  for (int i = 0; i < std::min(n_query, n); i++)
    for (int j = 0; j < n; j++) {
      if (j == i || (j < n_query && j < i)) continue;
      const double reach = b[i].r + b[j].r + margin;
      if (norm2(b[j].x - b[i].x) < reach * reach) p.emplace_back(i, j);
    }
  return p;
}

Pairs grid_pairs(const std::vector<HardSphere> &b, int n_query, double margin)
{
  Pairs p;
  hsdem_candidate_pairs(b, n_query, margin, p);
  return p;
}

Pairs sorted(Pairs p)
{
  std::sort(p.begin(), p.end());
  return p;
}

// n spheres of radii in [r_lo, r_hi] uniform in a box of side `side`
std::vector<HardSphere> random_spheres(int n, double side, double r_lo, double r_hi,
                                       unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> at(0.0, side), radius(r_lo, r_hi);
  std::vector<HardSphere> b;
  for (int k = 0; k < n; k++) {
    const Vec3 x{at(rng), at(rng), at(rng)};
    b.push_back(sphere(x, radius(rng), 1.0));
  }
  return b;
}

}    // namespace

TEST(HsdemCandidates, RandomSetsMatchBruteForce)
{
  long found = 0;
  for (unsigned seed = 1; seed <= 20; seed++) {
    const int n = 50 + 40 * static_cast<int>(seed);
    // dense and sparse sets, equal and mixed radii
    const double side = seed % 2 ? 2.0 : 8.0;
    const double r_lo = seed % 3 ? 0.05 : 0.1, r_hi = 0.1;
    const auto b = random_spheres(n, side, r_lo, r_hi, seed);
    for (int n_query : {n, n / 2, 1}) {
      const Pairs grid = grid_pairs(b, n_query, 0.05);
      ASSERT_EQ(sorted(grid), sorted(brute_force(b, n_query, 0.05)))
          << "seed " << seed << ", " << n_query << " of " << n << " queried";
      found += static_cast<long>(grid.size());
    }
  }
  EXPECT_GT(found, 1000);    // the sets were not too sparse to test anything
}

TEST(HsdemCandidates, EachPairOnceAndOnlyWithAQueriedBody)
{
  const auto b = random_spheres(400, 2.0, 0.05, 0.1, 99);
  const int n_query = 150;
  const Pairs grid = grid_pairs(b, n_query, 0.05);
  ASSERT_FALSE(grid.empty());
  for (const auto &p : grid) {
    EXPECT_LT(p.first, n_query);
    EXPECT_NE(p.first, p.second);
    if (p.second < n_query) {
      EXPECT_LT(p.first, p.second);
    }
  }
  Pairs unordered;
  for (auto p : grid)
    unordered.emplace_back(std::min(p.first, p.second), std::max(p.first, p.second));
  const Pairs once = sorted(unordered);
  EXPECT_EQ(std::adjacent_find(once.begin(), once.end()), once.end());
}

TEST(HsdemCandidates, SpheresOnCellBorders)
{
  // A cubic lattice whose spacing is the cell width (2 r + margin), so the lattice points lie
  // on the cell borders, and a second lattice shifted to just inside each neighbouring cell,
  // so pairs straddle every border at just under the reach.
  const double r = 0.25, margin = 0.5, cell = 2 * r + margin;
  std::vector<HardSphere> b;
  for (int i = 0; i <= 6; i++)
    for (int j = 0; j <= 6; j++)
      for (int k = 0; k <= 6; k++) b.push_back(sphere({cell * i, cell * j, cell * k}, r, 1.0));
  const int lattice = static_cast<int>(b.size());
  // (within the lattice's extent, which sets the cells)
  const double just_inside = cell * (1.0 - 1e-12), diagonal = just_inside / std::sqrt(2.0);
  for (int k = 0; k < lattice; k += 3) {
    const Vec3 x = b[k].x;
    if (x.x < 6 * cell) b.push_back(sphere({x.x + just_inside, x.y, x.z}, r, 1.0));
    if (x.y < 6 * cell && x.z < 6 * cell)
      b.push_back(sphere({x.x, x.y + diagonal, x.z + diagonal}, r, 1.0));
  }
  const int n = static_cast<int>(b.size());
  const Pairs grid = grid_pairs(b, n, margin);
  EXPECT_EQ(sorted(grid), sorted(brute_force(b, n, margin)));
  // the lattice's own neighbours are exactly at the reach: not candidates (strictly closer)
  const Pairs lattice_only =
      grid_pairs(std::vector<HardSphere>(b.begin(), b.begin() + lattice), lattice, margin);
  EXPECT_TRUE(lattice_only.empty()) << lattice_only.size() << " pairs at exactly the reach";
  const Pairs closer = grid_pairs(std::vector<HardSphere>(b.begin(), b.begin() + lattice),
                                  lattice, margin * (1.0 + 1e-9));
  EXPECT_EQ(closer.size(), 3u * 6 * 7 * 7);    // every lattice bond, once
}

TEST(HsdemCandidates, OneCellAndDegenerateExtents)
{
  // all within one cell
  auto b = random_spheres(30, 0.1, 0.1, 0.1, 5);
  EXPECT_EQ(grid_pairs(b, 30, 0.01).size(), 30u * 29 / 2);
  // all at one point (no extent at all), and on a line (extent along x only)
  std::vector<HardSphere> same(5, sphere({1, 2, 3}, 0.1, 1.0));
  EXPECT_EQ(grid_pairs(same, 5, 0.0).size(), 10u);
  std::vector<HardSphere> line;
  for (int k = 0; k < 100; k++) line.push_back(sphere({0.15 * k, 0, 0}, 0.1, 1.0));
  EXPECT_EQ(sorted(grid_pairs(line, 100, 0.01)), sorted(brute_force(line, 100, 0.01)));
  EXPECT_EQ(grid_pairs(line, 100, 0.01).size(), 99u);
  // points (r = 0) and no margin: the grid has cells of no width, and nothing is in reach
  std::vector<HardSphere> points = {sphere({0, 0, 0}, 0.0, 1.0), sphere({1, 0, 0}, 0.0, 1.0)};
  EXPECT_TRUE(grid_pairs(points, 2, 0.0).empty());
}

TEST(HsdemCandidates, SparseSetsCapTheGrid)
{
  // far more than 1024 cells across: the cells widen and the pairs are still all found
  std::vector<HardSphere> b = {sphere({0, 0, 0}, 0.1, 1.0), sphere({0.25, 0, 0}, 0.1, 1.0),
                               sphere({5000, 0, 0}, 0.1, 1.0), sphere({5000, 0.2, 0.1}, 0.1, 1.0),
                               sphere({2500, 3000, -7000}, 0.1, 1.0)};
  EXPECT_EQ(sorted(grid_pairs(b, 5, 0.1)), (Pairs{{0, 1}, {2, 3}}));
}

TEST(HsdemCandidates, EmptyInputGivesNoPairs)
{
  Pairs p = {{0, 1}};    // cleared
  hsdem_candidate_pairs({}, 0, 0.1, p);
  EXPECT_TRUE(p.empty());
  const auto b = random_spheres(20, 0.5, 0.1, 0.1, 3);
  EXPECT_TRUE(grid_pairs(b, 0, 0.1).empty());    // no queried bodies
  EXPECT_TRUE(grid_pairs({b[0]}, 1, 0.1).empty());
}

// HsdemGrid::visit_box (HsdemDrift's search of a grown body) against every point: it visits
// each binned point whose coordinates all lie within reach of the query's, once, and never a
// skipped one; queries inside the points' extent, beyond it, and reaches from under a cell to
// past the whole extent.
TEST(HsdemCandidates, GridBoxQueryVisitsEveryPointInTheBox)
{
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> at(0.0, 3.0), beyond(-1.0, 4.0), reach_of(0.0, 1.0);
  std::vector<Vec3> points;
  std::vector<char> skip;
  for (int k = 0; k < 2000; k++) {
    points.push_back({at(rng), at(rng), at(rng)});
    skip.push_back(k % 5 == 0);
  }
  HsdemGrid grid;
  grid.build(points, 0.25, &skip);
  long in_boxes = 0;
  for (int q = 0; q < 300; q++) {
    const Vec3 x{beyond(rng), beyond(rng), beyond(rng)};
    const double reach = q % 50 == 0 ? 5.0 : 0.6 * reach_of(rng);
    std::vector<int> visits(points.size(), 0);
    grid.visit_box(x, reach, [&](int p) { ++visits[p]; });
    for (std::size_t p = 0; p < points.size(); p++) {
      const Vec3 d = points[p] - x;
      const bool in_box =
          std::fabs(d.x) <= reach && std::fabs(d.y) <= reach && std::fabs(d.z) <= reach;
      if (skip[p]) {
        ASSERT_EQ(visits[p], 0) << "skipped point " << p;
      } else {
        ASSERT_LE(visits[p], 1) << "point " << p << " visited twice";
        if (in_box) {
          ASSERT_EQ(visits[p], 1) << "query " << q << " missed point " << p;
          ++in_boxes;
        }
      }
    }
  }
  EXPECT_GT(in_boxes, 10000);
  // nothing binned: nothing visited
  const std::vector<char> all_skipped(points.size(), 1);
  HsdemGrid none;
  none.build(points, 0.25, &all_skipped);
  int visited = 0;
  none.visit_box({1, 1, 1}, 10.0, [&](int) { ++visited; });
  EXPECT_EQ(visited, 0);
}
