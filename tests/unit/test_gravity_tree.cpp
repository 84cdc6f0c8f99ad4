#include "core/gravity_reference.h"
#include "core/gravity_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace pkddem;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Set {
  std::vector<double> x, m, eps;
  int size() const { return static_cast<int>(m.size()); }
  void add(const Vec3 &p, double mass, double soft = 0.0)
  {
    x.insert(x.end(), {p.x, p.y, p.z});
    m.push_back(mass);
    eps.push_back(soft);
  }
};

// Plummer sphere, scale radius 1, total mass 1, truncated at 20 scale radii.
Set plummer(int n, unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Set s;
  for (int i = 0; i < n; i++) {
    double r;
    do {
      r = 1.0 / std::sqrt(std::pow(u(rng), -2.0 / 3.0) - 1.0);
    } while (!(r < 20.0));
    const double cz = 2.0 * u(rng) - 1.0, phi = 2.0 * kPi * u(rng), sz = std::sqrt(1.0 - cz * cz);
    s.add({r * sz * std::cos(phi), r * sz * std::sin(phi), r * cz}, 1.0 / n);
  }
  return s;
}

struct Field {
  std::vector<double> acc, pot;
  explicit Field(int n) : acc(3 * n, 0.0), pot(n, 0.0) {}
  Vec3 a(int i) const { return Vec3::load(&acc[3 * i]); }
};

Field tree_field(const GravityOptions &opt, const Set &s, GravityStats *stats = nullptr)
{
  GravityTree tree(opt);
  tree.build(s.size(), s.x.data(), s.m.data(), s.eps.data());
  Field f(s.size());
  tree.evaluate({}, nullptr, f.acc.data(), f.pot.data(), stats);
  return f;
}

Field direct_field(const GravityOptions &opt, const Set &s)
{
  Field f(s.size());
  gravity_direct_sum(opt, s.size(), s.x.data(), s.m.data(), s.eps.data(), f.acc.data(),
                     f.pot.data());
  return f;
}

// rms over particles of |a - a_ref| / |a_ref|
double rms_error(const Field &f, const Field &ref)
{
  double sum = 0.0;
  const int n = static_cast<int>(ref.pot.size());
  for (int i = 0; i < n; i++) sum += norm2(f.a(i) - ref.a(i)) / norm2(ref.a(i));
  return std::sqrt(sum / n);
}

double max_error(const Field &f, const Field &ref, double *pot_err = nullptr)
{
  double worst = 0.0, worst_pot = 0.0;
  for (size_t i = 0; i < ref.pot.size(); i++) {
    worst = std::max(worst, norm(f.a(i) - ref.a(i)) / norm(ref.a(i)));
    worst_pot = std::max(worst_pot, std::fabs(f.pot[i] - ref.pot[i]) / std::fabs(ref.pot[i]));
  }
  if (pot_err) *pot_err = worst_pot;
  return worst;
}

}    // namespace

TEST(GravityTree, ThetaZeroIsDirectSum)
{
  // A clumpy set with per-particle softening of 0.05..0.125 (many pairs inside 2 eps).
  const int n = 500;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Set s;
  for (int i = 0; i < n; i++) {
    const double scale = i % 3 ? 1.0 : 0.1;
    s.add({scale * u(rng), scale * u(rng), scale * u(rng)}, 1.0 + 0.5 * u(rng),
          0.05 * (1.75 + 0.75 * u(rng)));
  }
  for (auto soft : {GravitySoftening::none, GravitySoftening::plummer, GravitySoftening::spline}) {
    GravityOptions opt;
    opt.theta = 0.0;
    opt.softening = soft;
    GravityStats stats;
    const Field f = tree_field(opt, s, &stats);
    const Field ref = direct_field(opt, s);
    double pot_err;
    const double acc_err = max_error(f, ref, &pot_err);
    std::printf("softening %d: max rel acc error %.2e, pot %.2e\n", static_cast<int>(soft),
                acc_err, pot_err);
    // the same pairs summed in another order (vector lanes): round-off of ~500 terms
    EXPECT_LT(acc_err, 1e-12);
    EXPECT_LT(pot_err, 1e-12);
    EXPECT_EQ(stats.pc, 0.0);
    EXPECT_EQ(stats.pp, double(n) * n);    // self pairs included in the count, masked
  }
  // one global eps instead of per-particle values
  GravityOptions opt;
  opt.theta = 0.0;
  opt.softening = GravitySoftening::spline;
  opt.eps = 0.07;
  GravityTree tree(opt);
  tree.build(n, s.x.data(), s.m.data(), nullptr);
  Field f(n), ref(n);
  tree.evaluate({}, nullptr, f.acc.data(), f.pot.data(), nullptr);
  gravity_direct_sum(opt, n, s.x.data(), s.m.data(), nullptr, ref.acc.data(), ref.pot.data());
  EXPECT_LT(max_error(f, ref), 1e-12);
}

TEST(GravityTree, PlummerSphereTheta05Hexadecapole)
{
  const Set s = plummer(10000, 42);
  GravityOptions opt;
  opt.theta = 0.5;
  opt.order = 4;
  GravityStats stats;
  const Field f = tree_field(opt, s, &stats);
  const Field ref = direct_field(opt, s);
  const double rms = rms_error(f, ref);
  std::printf("Plummer N=1e4 theta 0.5 order 4: rms rel force error %.3e, %.0f pp + %.0f pc per "
              "particle (%.0f of them through local expansions)\n", rms, stats.pp / s.size(),
              stats.pc / s.size(), stats.far / s.size());
  EXPECT_GT(stats.far, 0.0);    // the bound holds with the far cells' local expansions
  // the bound; measured 4.1e-5 (pkdgrav-class accuracy at theta 0.5, hexadecapole)
  EXPECT_LT(rms, 1e-4);
  // the potential too, relative to its typical size
  double perr = 0.0, pref = 0.0;
  for (int i = 0; i < s.size(); i++) {
    perr += (f.pot[i] - ref.pot[i]) * (f.pot[i] - ref.pot[i]);
    pref += ref.pot[i] * ref.pot[i];
  }
  EXPECT_LT(std::sqrt(perr / pref), 1e-4);
}

TEST(GravityTree, ErrorFallsWithThetaAndOrder)
{
  const Set s = plummer(4000, 7);
  GravityOptions opt;
  const Field ref = direct_field(opt, s);
  double last = 1e300;
  for (double theta : {0.9, 0.7, 0.5, 0.3}) {
    opt.theta = theta;
    opt.order = 4;
    const double e = rms_error(tree_field(opt, s), ref);
    std::printf("order 4, theta %.1f: rms %.3e\n", theta, e);
    EXPECT_LT(e, last) << theta;
    last = e;
  }
  last = 1e300;
  for (int order = 0; order <= 4; order++) {
    opt.theta = 0.7;
    opt.order = order;
    const double e = rms_error(tree_field(opt, s), ref);
    std::printf("theta 0.7, order %d: rms %.3e\n", order, e);
    // about the centre of mass the dipole vanishes: orders 0 and 1 are the same expansion
    if (order == 1) {
      EXPECT_LE(e, last);
    } else {
      EXPECT_LT(e, last) << order;
    }
    last = e;
  }
}

TEST(GravityTree, ShellTheoremAndUniformSphere)
{
  GravityOptions opt;
  opt.theta = 0.5;
  // A thin shell of radius 1, mass 1, from a Fibonacci lattice of 20000 points (near-uniform,
  // so discreteness noise is far below a random set's), plus massless probes inside and out.
  Set s;
  const int n = 20000;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; i++) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, rho = std::sqrt(1.0 - z * z);
    s.add({rho * std::cos(golden * i), rho * std::sin(golden * i), z}, 1.0 / n);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::pair<int, double>> probes;
  for (double r : {0.0, 0.3, 0.6, 0.8, 1.5, 2.0, 4.0})
    for (int k = 0; k < 5; k++) {
      Vec3 d{u(rng), u(rng), u(rng)};
      d = (1.0 / norm(d)) * d;
      probes.push_back({s.size(), r});
      s.add(r * d, 0.0);
    }
  const Field f = tree_field(opt, s);
  double worst_in = 0.0, worst_out = 0.0;
  for (const auto &[i, r] : probes) {
    const Vec3 a = f.a(i);
    if (r < 1.0) {
      worst_in = std::max(worst_in, norm(a));
    } else {
      const Vec3 x = Vec3::load(&s.x[3 * i]);
      worst_out = std::max(worst_out, norm(a + (1.0 / (r * r * r)) * x) * r * r);
    }
  }
  std::printf("shell: max |g| inside %.2e GM/R^2, max rel error outside %.2e\n", worst_in,
              worst_out);
  // Fibonacci shell of 20000 points seen from >= 0.2 R inside the surface: discreteness
  // leaves ~1e-5, the tree ~1e-4; outside the shell is a point mass to the tree's accuracy.
  EXPECT_LT(worst_in, 1e-3);
  EXPECT_LT(worst_out, 1e-3);

  // Uniform ball of radius 1 from a cubic lattice of spacing h = 1/20 (33 401 sites), probed at
  // lattice-cell centres, where the nearby sites' pull cancels by symmetry: g = -G M r / R^3
  // up to the surface's staircase (the ball's radius taken from its volume); measured 1.1e-3.
  Set ball;
  const double h = 0.05;
  for (int i = -20; i <= 20; i++)
    for (int j = -20; j <= 20; j++)
      for (int k = -20; k <= 20; k++)
        if (i * i + j * j + k * k <= 400) ball.add({i * h, j * h, k * h}, 1.0);
  const double mass = ball.size();
  for (auto &mk : ball.m) mk = 1.0 / mass;
  const double radius = std::cbrt(3.0 * mass * h * h * h / (4.0 * kPi));    // same volume
  std::vector<int> inner;
  for (const Vec3 p : {Vec3{0.125, 0.125, 0.125}, Vec3{0.325, 0.025, -0.175},
                       Vec3{-0.475, 0.225, 0.075}, Vec3{0.025, -0.625, 0.325}}) {
    inner.push_back(ball.size());
    ball.add(p, 0.0);
  }
  const Field g = tree_field(opt, ball);
  double worst = 0.0;
  for (int i : inner) {
    const Vec3 x = Vec3::load(&ball.x[3 * i]);
    const Vec3 want = (-1.0 / (radius * radius * radius)) * x;
    worst = std::max(worst, norm(g.a(i) - want) / norm(want));
  }
  std::printf("uniform ball: max rel deviation from g ~ r: %.2e\n", worst);
  EXPECT_LT(worst, 5e-3);
}

TEST(GravityTree, LocallyEssentialTreeMatchesOneTree)
{
  const Set all = plummer(4000, 11);
  // split by the plane x = 0.1
  Set part[2];
  std::vector<int> where[2];
  for (int i = 0; i < all.size(); i++) {
    const int side = all.x[3 * i] < 0.1 ? 0 : 1;
    part[side].add(Vec3::load(&all.x[3 * i]), all.m[i]);
    where[side].push_back(i);
  }
  for (double theta : {0.0, 0.6}) {
    GravityOptions opt;
    opt.theta = theta;
    GravityTree a(opt), b(opt);
    a.build(part[0].size(), part[0].x.data(), part[0].m.data(), nullptr);
    b.build(part[1].size(), part[1].x.data(), part[1].m.data(), nullptr);
    auto bounds = [](const Set &s, Vec3 &lo, Vec3 &hi) {
      lo = hi = Vec3::load(&s.x[0]);
      for (int i = 0; i < s.size(); i++) {
        lo = {std::min(lo.x, s.x[3 * i]), std::min(lo.y, s.x[3 * i + 1]), std::min(lo.z, s.x[3 * i + 2])};
        hi = {std::max(hi.x, s.x[3 * i]), std::max(hi.y, s.x[3 * i + 1]), std::max(hi.z, s.x[3 * i + 2])};
      }
    };
    Vec3 lo[2], hi[2];
    bounds(part[0], lo[0], hi[0]);
    bounds(part[1], lo[1], hi[1]);
    GravityExport from_b, from_a;
    b.export_for(lo[0], hi[0], from_b);
    a.export_for(lo[1], hi[1], from_a);
    Field fa(part[0].size()), fb(part[1].size());
    a.evaluate({&from_b}, nullptr, fa.acc.data(), fa.pot.data(), nullptr);
    b.evaluate({&from_a}, nullptr, fb.acc.data(), fb.pot.data(), nullptr);
    Field merged(all.size());
    for (int side = 0; side < 2; side++) {
      const Field &f = side ? fb : fa;
      for (size_t k = 0; k < where[side].size(); k++) {
        const int i = where[side][k];
        for (int d = 0; d < 3; d++) merged.acc[3 * i + d] = f.acc[3 * k + d];
        merged.pot[i] = f.pot[k];
      }
    }
    const Field one = tree_field(opt, all);
    const Field exact = direct_field(opt, all);
    const double e_let = rms_error(merged, exact), e_one = rms_error(one, exact);
    std::printf("theta %.1f: exported %zu+%zu nodes, %zu+%zu particles; rms error LET %.3e, one "
                "tree %.3e\n", theta, from_a.nodes.size(), from_b.nodes.size(),
                from_a.particles.size(), from_b.particles.size(), e_let, e_one);
    if (theta == 0.0) {
      // every source travels as a particle: the exact sum again, to round-off
      EXPECT_EQ(from_a.particles.size(), part[0].m.size());
      EXPECT_EQ(from_b.particles.size(), part[1].m.size());
      EXPECT_LT(max_error(merged, exact), 1e-12);
    } else {
      // two trees accept no worse cells than one tree does: within the one tree's error
      EXPECT_LT(e_let, 1.5 * e_one);
      EXPECT_LT(rms_error(merged, one), 2.0 * e_one);
    }
  }
}

// Two Plummer clumps 12 scale radii apart, one per "rank": each acts on the other's groups
// mostly through local expansions of imported cells. The forces match one tree's within its
// error and the direct sum's within the tree's error.
TEST(GravityTree, DistantClumpsActThroughLocalExpansions)
{
  const Set a = plummer(3000, 5), b = plummer(3000, 6);
  Set all;
  const Vec3 offset{12.0, 0.0, 0.0};
  for (int i = 0; i < a.size(); i++) all.add(Vec3::load(&a.x[3 * i]), a.m[i]);
  Set moved;
  for (int i = 0; i < b.size(); i++) {
    moved.add(Vec3::load(&b.x[3 * i]) + offset, b.m[i]);
    all.add(Vec3::load(&b.x[3 * i]) + offset, b.m[i]);
  }
  GravityOptions opt;
  opt.theta = 0.5;
  GravityTree ta(opt), tb(opt);
  ta.build(a.size(), a.x.data(), a.m.data(), nullptr);
  tb.build(moved.size(), moved.x.data(), moved.m.data(), nullptr);
  auto bounds = [](const Set &s, Vec3 &lo, Vec3 &hi) {
    lo = hi = Vec3::load(&s.x[0]);
    for (int i = 0; i < s.size(); i++) {
      const Vec3 p = Vec3::load(&s.x[3 * i]);
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
  };
  Vec3 lo_a, hi_a, lo_b, hi_b;
  bounds(a, lo_a, hi_a);
  bounds(moved, lo_b, hi_b);
  GravityExport from_b;
  tb.export_for(lo_a, hi_a, from_b);
  Field alone(a.size()), with_b(a.size());
  GravityStats stats_alone, stats_with_b;
  ta.evaluate({}, nullptr, alone.acc.data(), alone.pot.data(), &stats_alone);
  ta.evaluate({&from_b}, nullptr, with_b.acc.data(), with_b.pot.data(), &stats_with_b);
  const Field exact = direct_field(opt, all), one = tree_field(opt, all);
  Field exact_a(a.size()), one_a(a.size());
  for (int i = 0; i < a.size(); i++) {
    for (int d = 0; d < 3; d++) {
      exact_a.acc[3 * i + d] = exact.acc[3 * i + d];
      one_a.acc[3 * i + d] = one.acc[3 * i + d];
    }
    exact_a.pot[i] = exact.pot[i];
    one_a.pot[i] = one.pot[i];
  }
  // what clump b adds, against its exact value: a field whose size is ~1/144 of a's own
  const Field exact_alone = direct_field(opt, a);
  double da = 0.0, ra = 0.0;
  for (int i = 0; i < a.size(); i++) {
    const Vec3 from_b_exact = exact_a.a(i) - exact_alone.a(i);
    da += norm2((with_b.a(i) - alone.a(i)) - from_b_exact);
    ra += norm2(from_b_exact);
  }
  const double err_b = std::sqrt(da / ra);
  const double e_let = rms_error(with_b, exact_a), e_one = rms_error(one_a, exact_a);
  const double far_imported = (stats_with_b.far - stats_alone.far) / a.size();
  std::printf("far cells per atom: %.0f of a's own, %.0f imported of %.0f imported cells; rms "
              "error of b's field %.2e; total rms error LET %.2e, one tree %.2e\n",
              stats_alone.far / a.size(), far_imported,
              (stats_with_b.pc - stats_alone.pc) / a.size(), err_b, e_let, e_one);
  EXPECT_GT(far_imported, 0.5 * (stats_with_b.pc - stats_alone.pc) / a.size());
  // measured 1.7e-4 (the expansions' bound is 2 (theta / 3)^4 = 1.5e-3 for the nearest far
  // cells); with the imported cells' moments cut to the dipole it is 9.3e-4
  EXPECT_LT(err_b, 5e-4);
  EXPECT_LT(e_let, 1.5 * e_one);
}

// Two halves of a uniform ball (open) or of a uniform periodic box, split by a plane, so that
// their boxes touch: each imports the other's locally essential tree for its whole box and
// walks it per group. The interaction counts must stay close to one tree's (a flat export of
// everything the interface opens gave ~10x the particle-particle terms), and the forces equal
// one tree's within the tree error (to round-off at theta 0).
TEST(GravityTree, LocallyEssentialTreeOfTouchingHalves)
{
  for (bool periodic : {false, true}) {
    GravityOptions base;
    base.periodic = periodic;
    base.box_lo = {-1.0, -1.0, -1.0};
    base.box_len = {2.0, 2.0, 2.0};
    const int n = periodic ? 1500 : 6000;
    std::mt19937_64 rng(periodic ? 77 : 31);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Set all, part[2];
    std::vector<int> where[2];
    while (all.size() < n) {
      const Vec3 p{u(rng), u(rng), u(rng)};
      if (!periodic && norm2(p) > 1.0) continue;
      all.add(p, 1.0 / n);
      const int side = p.x < 0.0 ? 0 : 1;
      part[side].add(p, 1.0 / n);
      where[side].push_back(all.size() - 1);
    }
    // the summed moments of the halves about the box centre (the Ewald term's input)
    GravityCellRecord total{};
    const Vec3 centre = base.box_lo + 0.5 * base.box_len;
    centre.store(total.center);
    Field exact(n);    // one tree at theta 0: the direct (periodic: tree images + Ewald) sum
    for (double theta : {0.0, 0.5, 0.9}) {
      GravityOptions opt = base;
      opt.theta = theta;
      GravityTree tree[2] = {GravityTree(opt), GravityTree(opt)};
      Vec3 lo[2], hi[2];
      for (int s = 0; s < 2; s++) {
        tree[s].build(part[s].size(), part[s].x.data(), part[s].m.data(), nullptr);
        lo[s] = hi[s] = Vec3::load(&part[s].x[0]);
        for (int i = 0; i < part[s].size(); i++) {
          const Vec3 p = Vec3::load(&part[s].x[3 * i]);
          lo[s] = {std::min(lo[s].x, p.x), std::min(lo[s].y, p.y), std::min(lo[s].z, p.z)};
          hi[s] = {std::max(hi[s].x, p.x), std::max(hi[s].y, p.y), std::max(hi[s].z, p.z)};
        }
      }
      if (theta == 0.0 && periodic) {
        for (int k = 0; k < 35; k++) total.moments[k] = 0.0;
        for (int s = 0; s < 2; s++) {
          const GravityCellRecord m = tree[s].total_moments(centre);
          for (int k = 0; k < 35; k++) total.moments[k] += m.moments[k];
        }
      }
      Field merged(n);
      GravityStats let_stats;
      size_t exported_particles = 0, exported_nodes = 0;
      for (int s = 0; s < 2; s++) {
        GravityExport from_other;
        tree[1 - s].export_for(lo[s], hi[s], from_other);
        exported_particles += from_other.particles.size();
        exported_nodes += from_other.nodes.size();
        EXPECT_EQ(from_other.roots.size(), periodic ? 27u : 1u);
        Field f(part[s].size());
        tree[s].evaluate({&from_other}, periodic ? &total : nullptr, f.acc.data(), f.pot.data(),
                         &let_stats);
        for (size_t k = 0; k < where[s].size(); k++) {
          const int i = where[s][k];
          for (int d = 0; d < 3; d++) merged.acc[3 * i + d] = f.acc[3 * k + d];
          merged.pot[i] = f.pot[k];
        }
      }
      GravityStats one_stats;
      GravityTree whole(opt);
      whole.build(n, all.x.data(), all.m.data(), nullptr);
      Field one(n);
      whole.evaluate({}, nullptr, one.acc.data(), one.pot.data(), &one_stats);
      if (theta == 0.0) exact = one;
      // differences relative to the rms force and potential (periodic ones are near zero for
      // some atoms, so per-atom relative errors say little)
      auto diff = [n](const Field &f, const Field &ref, double &pot) {
        double da = 0.0, ra = 0.0, dp = 0.0, rp = 0.0;
        for (int i = 0; i < n; i++) {
          da += norm2(f.a(i) - ref.a(i));
          ra += norm2(ref.a(i));
          dp += (f.pot[i] - ref.pot[i]) * (f.pot[i] - ref.pot[i]);
          rp += ref.pot[i] * ref.pot[i];
        }
        pot = std::sqrt(dp / rp);
        return std::sqrt(da / ra);
      };
      double pot_one_let, pot_let, pot_one;
      const double acc_one_let = diff(merged, one, pot_one_let);
      const double acc_let = diff(merged, exact, pot_let), acc_one = diff(one, exact, pot_one);
      std::printf("%s theta %.1f: pp/atom LET %.0f one tree %.0f, pc/atom LET %.0f one %.0f "
                  "(far LET %.0f one %.0f); exported %zu nodes %zu particles; rms error acc "
                  "LET %.2e one %.2e, LET - one %.2e (pot %.2e)\n", periodic ? "periodic" : "open",
                  theta, let_stats.pp / n, one_stats.pp / n, let_stats.pc / n, one_stats.pc / n,
                  let_stats.far / n, one_stats.far / n, exported_nodes, exported_particles,
                  acc_let, acc_one, acc_one_let, pot_one_let);
      if (theta == 0.0) {
        // every pair once, as particles: one tree's sum to round-off
        EXPECT_EQ(let_stats.pp, one_stats.pp);
        EXPECT_EQ(let_stats.pc, 0.0);
        EXPECT_LT(acc_one_let, 1e-12);
        // periodic: the potential is a small difference of the images' sum and the Ewald term
        // (measured 1.6e-11, round-off of terms ~1e4 times larger)
        EXPECT_LT(pot_one_let, periodic ? 1e-9 : 1e-12);
        if (!periodic) {
          double pot_err;
          EXPECT_LT(max_error(merged, one, &pot_err), 1e-12);
          EXPECT_LT(pot_err, 1e-12);
        }
      } else {
        // close to one tree's interaction counts (a flat export gave ~10x the pp terms)
        EXPECT_LT(let_stats.pp, 1.5 * one_stats.pp);
        // imported cells act through local expansions too
        if (!periodic && theta > 0.6) {
          EXPECT_GT(let_stats.far, 0.0);
        }
        EXPECT_LT(let_stats.pc, 1.5 * one_stats.pc);
        // within the tree error: the two trees' walks make the same opening tests as one's
        EXPECT_LT(acc_let, 1.5 * acc_one);
        EXPECT_LT(acc_one_let, 2.0 * acc_one);
        EXPECT_LT(pot_let, 1.5 * pot_one);
      }
    }
  }
}

TEST(GravityTree, SplineSofteningKernel)
{
  // Two particles of mass 1 with eps = 0.1: a test particle (mass 0) at distance r sees the
  // kernel of the other.
  GravityOptions opt;
  opt.softening = GravitySoftening::spline;
  opt.eps = 0.1;
  opt.theta = 0.0;
  auto probe = [&](double r, double &pot, double &acc_r) {
    const double x[6] = {0, 0, 0, r, 0, 0}, m[2] = {1.0, 0.0};
    GravityTree tree(opt);
    tree.build(2, x, m, nullptr);
    double acc[6] = {0}, p[2] = {0};
    tree.evaluate({}, nullptr, acc, p, nullptr);
    pot = p[1];
    acc_r = acc[3];
  };
  double pot, acc;
  // exactly Newtonian from r = 2 eps on: round-off only
  for (double r : {0.2, 0.2000001, 0.3, 1.0, 7.0}) {
    probe(r, pot, acc);
    EXPECT_NEAR(pot, -1.0 / r, 1e-14 / r) << r;
    EXPECT_NEAR(acc, -1.0 / (r * r), 1e-14 / (r * r)) << r;
  }
  // finite at r = 0: the kernel's central value -(7/5) G m / eps, and no force
  probe(0.0, pot, acc);
  EXPECT_NEAR(pot, -14.0, 1e-12);
  EXPECT_EQ(acc, 0.0);
  // continuous at the kernel's joins u = 1 and u = 2 (values a relative 1e-9 apart differ by
  // the slope times 1e-9 only)
  for (double join : {0.1, 0.2}) {
    double p_lo, a_lo, p_hi, a_hi;
    probe(join * (1.0 - 1e-9), p_lo, a_lo);
    probe(join * (1.0 + 1e-9), p_hi, a_hi);
    EXPECT_NEAR(p_lo, p_hi, 1e-7 * std::fabs(p_hi)) << join;
    EXPECT_NEAR(a_lo, a_hi, 1e-7 * std::fabs(a_hi)) << join;
  }
  // softer than Newtonian inside, and monotone: |a| rises from 0 to its peak then joins 1/r^2
  probe(0.05, pot, acc);
  EXPECT_GT(acc, -1.0 / (0.05 * 0.05));
  EXPECT_LT(acc, 0.0);
  // at theta > 0 the same kernel in single precision (float rounding: a relative 1e-6)
  for (double r : {0.0, 0.05, 0.15, 0.3}) {
    double pot0, acc0;
    opt.theta = 0.0;
    probe(r, pot0, acc0);
    opt.theta = 0.5;
    probe(r, pot, acc);
    EXPECT_NEAR(pot, pot0, 1e-6 * std::fabs(pot0)) << r;
    EXPECT_NEAR(acc, acc0, 1e-6 * std::max(std::fabs(acc0), 1.0)) << r;    // (0 at r = 0)
  }
}

// A cell is accepted only when every pair it stands for is beyond 2 eps_ij (gravity_opening.h):
// then its Newtonian multipoles are exact for the spline. A Plummer sphere softened at a tenth
// of its scale radius, where many accepted-looking cells lie within the softening of the
// targets: the tree's forces stay within the multipole error of the direct sum's.
TEST(GravityTree, CellsWithinTheSofteningAreOpened)
{
  Set s = plummer(2000, 21);
  for (int i = 0; i < s.size(); i++) s.eps[i] = 0.05 + 0.1 * (i % 3) / 2.0;
  GravityOptions opt;
  opt.theta = 0.8;
  opt.softening = GravitySoftening::spline;
  const Field ref = direct_field(opt, s);
  const Field f = tree_field(opt, s);
  // measured: rms 2.1e-4, max 1.5e-3; without the softening's guard 5.3e-4 and 7.5e-3
  EXPECT_LT(rms_error(f, ref), 3.5e-4);
  EXPECT_LT(max_error(f, ref), 3.5e-3);
}

// Softening with eps = 0 (allowed: `eps 0`, or `eps radius` with zero radii) is Newtonian:
// every kernel, at theta 0 and above, gives the unsoftened forces and no NaN from the r = 0
// self pair.
TEST(GravityTree, ZeroSofteningIsNewtonian)
{
  const Set s = plummer(500, 9);
  for (double theta : {0.0, 0.6}) {
    GravityOptions newton;
    newton.theta = theta;
    const Field ref = tree_field(newton, s);
    for (GravitySoftening soft : {GravitySoftening::plummer, GravitySoftening::spline}) {
      GravityOptions opt = newton;
      opt.softening = soft;
      opt.eps = 0.0;
      const Field f = tree_field(opt, s);
      for (int i = 0; i < s.size(); i++) {
        ASSERT_TRUE(std::isfinite(f.pot[i]) && std::isfinite(norm2(f.a(i))))
            << "theta " << theta << " softening " << int(soft) << " atom " << i;
      }
      // the same kernels' arithmetic up to the softening terms: round-off (float above theta 0)
      EXPECT_LT(rms_error(f, ref), theta > 0.0 ? 1e-6 : 1e-12) << theta << " " << int(soft);
    }
  }
}

TEST(GravityTree, ExportTooLargeForMpiSaysWhatToDo)
{
  EXPECT_EQ(pkddem::gravity_export_size_problem(10, 1, 2, 3, 10), "");
  const std::string m = pkddem::gravity_export_size_problem(3221225472u, 5, 1000, 2000,
                                                            2147483647u);
  EXPECT_NE(m.find("3221225472 doubles (24.0 GiB) by rank 5"), std::string::npos) << m;
  EXPECT_NE(m.find("1000 cells and 2000 particles"), std::string::npos) << m;
  EXPECT_NE(m.find("beyond the 2147483647"), std::string::npos) << m;
  EXPECT_NE(m.find("more MPI ranks"), std::string::npos) << m;
  EXPECT_NE(m.find("raise theta"), std::string::npos) << m;
}
