#include "core/gravity_ewald.h"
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

// Madelung energy of a simple cubic lattice of equal masses in a neutralising background
// (half the Wigner jellium constant 2.837297 for sc), per particle, in units of G m^2 / a.
constexpr double kScConstant = 1.4186487;

struct Lattice {
  std::vector<double> x, m;
  int size() const { return static_cast<int>(m.size()); }
};

// cells^3 cubic cells of side a in [lo, lo + cells a)^3, each with the basis points (fractions
// of a), shifted by `offset` (fractions of a).
Lattice lattice(int cells, double a, const Vec3 &lo, const std::vector<Vec3> &basis,
                const Vec3 &offset)
{
  Lattice l;
  for (int i = 0; i < cells; i++)
    for (int j = 0; j < cells; j++)
      for (int k = 0; k < cells; k++)
        for (const Vec3 &b : basis) {
          const Vec3 p = lo + a * (Vec3{double(i), double(j), double(k)} + b + offset);
          l.x.insert(l.x.end(), {p.x, p.y, p.z});
          l.m.push_back(1.0);
        }
  return l;
}

GravityOptions periodic_options(double theta, double box)
{
  GravityOptions opt;
  opt.theta = theta;
  opt.periodic = true;
  opt.box_lo = {-0.3, 0.1, 0.2};    // anywhere: nothing may depend on where the box starts
  opt.box_len = {box, box, box};
  return opt;
}

struct Result {
  std::vector<double> acc, pot;
};

Result tree_periodic(const GravityOptions &opt, const Lattice &l)
{
  GravityTree tree(opt);
  tree.build(l.size(), l.x.data(), l.m.data(), nullptr);
  const GravityCellRecord total = tree.total_moments(opt.box_lo + 0.5 * opt.box_len);
  Result r{std::vector<double>(3 * l.size(), 0.0), std::vector<double>(l.size(), 0.0)};
  tree.evaluate({}, &total, r.acc.data(), r.pot.data(), nullptr);
  return r;
}

double max_acc(const Result &r)
{
  double worst = 0.0;
  for (size_t i = 0; i < r.pot.size(); i++)
    worst = std::max(worst, norm(Vec3::load(&r.acc[3 * i])));
  return worst;
}

double energy_per_particle(const Result &r, const Lattice &l)
{
  double e = 0.0;
  for (int i = 0; i < l.size(); i++) e += 0.5 * l.m[i] * r.pot[i];
  return e / l.size();
}

}    // namespace

TEST(GravityEwald, DirectSumGivesTheScMadelungConstant)
{
  // One particle per box: the plain Ewald sum of its own images. With attraction (gravity)
  // and a background of negative mass density, the energy is +1.4186487 G m^2 / a: the
  // Coulomb (jellium) value -1.4186487 q^2 / a with q^2 -> -G m^2.
  GravityOptions opt = periodic_options(0.0, 1.0);
  const double x[3] = {0.1, 0.2, 0.3}, m[1] = {1.0};
  double acc[3] = {0, 0, 0}, pot[1] = {0};
  gravity_ewald_direct(opt, 1, x, m, acc, pot);
  const double e = 0.5 * pot[0];
  std::printf("Ewald direct, sc one per box: E/N = %.9f G m^2 / a\n", e);
  // converged Ewald sums (terms dropped below 1e-15): the constant to its 8 digits
  EXPECT_NEAR(e, kScConstant, 1e-7);
  EXPECT_NEAR(norm(Vec3::load(acc)), 0.0, 1e-13);
  // and with 4^3 particles per box (a = 1/4): the same per particle, no force
  const Lattice l = lattice(4, 0.25, opt.box_lo, {{0, 0, 0}}, {0.3, 0.1, 0.7});
  std::vector<double> acc4(3 * l.size(), 0.0), pot4(l.size(), 0.0);
  gravity_ewald_direct(opt, l.size(), l.x.data(), l.m.data(), acc4.data(), pot4.data());
  double worst = 0.0, e4 = 0.0;
  for (int i = 0; i < l.size(); i++) {
    worst = std::max(worst, norm(Vec3::load(&acc4[3 * i])));
    e4 += 0.5 * pot4[i] / l.size();
  }
  // in units of G m^2 / a and G m / a^2 (a = 1/4): round-off of ~64 * 1000 terms
  EXPECT_NEAR(e4 * 0.25, kScConstant, 1e-7);
  EXPECT_LT(worst * 0.25 * 0.25, 1e-10);
}

TEST(GravityEwald, TreeOnPerfectLattices)
{
  // sc with 4^3 per box, placed symmetrically about the box centre and off it; bcc with 3^3
  // cells. In units of G m / a^2 and G m^2 / a.
  struct Case {
    const char *name;
    int cells;
    std::vector<Vec3> basis;
    Vec3 offset;
    double tol_force[2];    // at theta 0 and 0.5
  };
  // The correction drops the box's moments of order >= 5 (gravity_ewald.h), so a lattice with
  // more than one particle per box keeps a residual force; measured 4.7e-4 (sc centred), 4.4e-3
  // (sc shifted), 5.3e-3 (bcc) at theta 0, and up to 1.4e-2 with the tree's own error at theta
  // 0.5. The bounds are twice those. One particle at the box centre has only a monopole: exact
  // at theta 0; at theta 0.5 its images act through the float cell and particle kernels, whose
  // opposite images cancel to float round-off (2^-25 = 3.0e-8 measured on an AVX-512 CPU's
  // x86-64-v4 build; below 1e-12 on an AVX2 Zen 2): bound 1e-6, far below the other lattices'
  // residuals.
  const Case cases[] = {
      {"sc 1 centred", 1, {{0, 0, 0}}, {0.5, 0.5, 0.5}, {1e-12, 1e-6}},
      {"sc 4^3 centred", 4, {{0, 0, 0}}, {0.5, 0.5, 0.5}, {1e-3, 1e-2}},
      {"sc 4^3 shifted", 4, {{0, 0, 0}}, {0.3, 0.1, 0.7}, {1e-2, 1.5e-2}},
      {"bcc 3^3 shifted", 3, {{0, 0, 0}, {0.5, 0.5, 0.5}}, {0.2, 0.4, 0.1}, {1.1e-2, 3e-2}},
  };
  for (const Case &c : cases) {
    const double a = 1.0 / c.cells;
    for (double theta : {0.0, 0.5}) {
      const GravityOptions opt = periodic_options(theta, 1.0);
      const Lattice l = lattice(c.cells, a, opt.box_lo, c.basis, c.offset);
      const Result r = tree_periodic(opt, l);
      const double force = max_acc(r) * a * a;
      const double e = energy_per_particle(r, l) * a;
      std::printf("%s theta %.1f: max |g| %.2e G m / a^2, E/N %.7f G m^2 / a\n", c.name, theta,
                  force, e);
      if (c.basis.size() == 1) {
        // measured 4e-5 (theta 0) and 2.2e-4 (theta 0.5) relative
        EXPECT_NEAR(e, kScConstant, 1e-3) << c.name;
      }
      EXPECT_LT(force, c.tol_force[theta > 0.0]) << c.name;
    }
  }
}

TEST(GravityEwald, OneParticleOffCentreConvergesAtFifthPower)
{
  // One particle per box at distance d from the box centre: its self-image force must vanish;
  // the truncated expansion leaves ~ (d / L)^5 (measured 5.2e-9 at d = 0.05 L, 1.6e-7 at 0.1 L).
  for (double d : {0.05, 0.1}) {
    GravityOptions opt = periodic_options(0.0, 1.0);
    const Vec3 c = opt.box_lo + 0.5 * opt.box_len;
    const double x[3] = {c.x + d, c.y + 0.7 * d, c.z - 0.3 * d}, m[1] = {1.0};
    GravityTree tree(opt);
    tree.build(1, x, m, nullptr);
    double acc[3] = {0, 0, 0}, pot[1] = {0};
    tree.evaluate({}, nullptr, acc, pot, nullptr);    // nullptr: this tree's own moments
    EXPECT_LT(norm(Vec3::load(acc)), 2e-6 * std::pow(d / 0.1, 5)) << d;
    EXPECT_NEAR(0.5 * pot[0], kScConstant, 1e-7) << d;    // the constant has 8 digits
  }
}

TEST(GravityEwald, RandomSetMatchesDirectEwald)
{
  const int n = 120;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double box : {1.0}) {
    Lattice l;
    const GravityOptions base = periodic_options(0.0, box);
    for (int i = 0; i < n; i++) {
      l.x.insert(l.x.end(), {base.box_lo.x + box * u(rng), base.box_lo.y + box * u(rng),
                             base.box_lo.z + box * u(rng)});
      l.m.push_back(0.5 + u(rng));
    }
    std::vector<double> acc(3 * n, 0.0), pot(n, 0.0);
    gravity_ewald_direct(base, n, l.x.data(), l.m.data(), acc.data(), pot.data());
    for (double theta : {0.0, 0.5}) {
      const Result r = tree_periodic(periodic_options(theta, box), l);
      double sum = 0.0, psum = 0.0, pref = 0.0;
      for (int i = 0; i < n; i++) {
        const Vec3 d = Vec3::load(&r.acc[3 * i]) - Vec3::load(&acc[3 * i]);
        sum += norm2(d) / norm2(Vec3::load(&acc[3 * i]));
        psum += (r.pot[i] - pot[i]) * (r.pot[i] - pot[i]);
        pref += pot[i] * pot[i];
      }
      std::printf("random periodic N=%d theta %.1f: rms rel force error %.3e, pot %.3e\n", n,
                  theta, std::sqrt(sum / n), std::sqrt(psum / pref));
      // measured 5.9e-4 (theta 0: the correction's truncation) and 1.3e-3 (theta 0.5)
      EXPECT_LT(std::sqrt(sum / n), theta > 0.0 ? 3e-3 : 1.5e-3);
      EXPECT_LT(std::sqrt(psum / pref), 2e-3);
    }
  }
}

TEST(GravityEwald, PeriodicLocallyEssentialTreeMatchesOneTree)
{
  // Two halves of a random periodic set (x below / above the box's middle), each importing the
  // other's shifted export for its own half-box and the summed box moments, against one tree.
  const GravityOptions opt = periodic_options(0.0, 1.0);
  const int n = 300;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Lattice all, half[2];
  std::vector<int> where[2];
  const double mid = opt.box_lo.x + 0.5;
  for (int i = 0; i < n; i++) {
    const Vec3 p = opt.box_lo + Vec3{u(rng), u(rng), u(rng)};
    all.x.insert(all.x.end(), {p.x, p.y, p.z});
    all.m.push_back(1.0);
    const int side = p.x < mid ? 0 : 1;
    half[side].x.insert(half[side].x.end(), {p.x, p.y, p.z});
    half[side].m.push_back(1.0);
    where[side].push_back(i);
  }
  const Result one = tree_periodic(opt, all);
  GravityTree tree[2] = {GravityTree(opt), GravityTree(opt)};
  const Vec3 centre = opt.box_lo + 0.5 * opt.box_len;
  GravityCellRecord total{};
  for (int s = 0; s < 2; s++) {
    tree[s].build(half[s].size(), half[s].x.data(), half[s].m.data(), nullptr);
    const GravityCellRecord part = tree[s].total_moments(centre);
    for (int k = 0; k < 35; k++) total.moments[k] += part.moments[k];
    centre.store(total.center);
  }
  const Vec3 lo[2] = {opt.box_lo, opt.box_lo + Vec3{0.5, 0.0, 0.0}};
  const Vec3 hi[2] = {opt.box_lo + Vec3{0.5, 1.0, 1.0}, opt.box_lo + Vec3{1.0, 1.0, 1.0}};
  double worst = 0.0;
  for (int s = 0; s < 2; s++) {
    GravityExport from_other;
    tree[1 - s].export_for(lo[s], hi[s], from_other);
    Result r{std::vector<double>(3 * half[s].size(), 0.0), std::vector<double>(half[s].size(), 0.0)};
    tree[s].evaluate({&from_other}, &total, r.acc.data(), r.pot.data(), nullptr);
    for (size_t k = 0; k < where[s].size(); k++) {
      const int i = where[s][k];
      const Vec3 a1 = Vec3::load(&one.acc[3 * i]);
      worst = std::max(worst, norm(Vec3::load(&r.acc[3 * k]) - a1) / norm(a1));
      worst = std::max(worst, std::fabs(r.pot[k] - one.pot[i]) / std::fabs(one.pot[i]));
    }
  }
  std::printf("periodic LET at theta 0: max rel difference from one tree %.2e\n", worst);
  // the same pairs and the same correction, summed in another order: round-off (the sums
  // of ~8000 image pairs cancel to |a| ~ 1e2 from terms of up to ~1e4)
  EXPECT_LT(worst, 1e-10);
}
