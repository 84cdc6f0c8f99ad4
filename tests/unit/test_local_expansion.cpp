#include "core/local_expansion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace pkddem;

namespace {

struct Cell {
  Vec3 cm;
  std::vector<double> moments;
};

// `n` particles of mass 0.5..1.5 in a ball of radius `radius` about `centre`, as a cell: raw
// moments about their centre of mass, and the particles themselves.
Cell make_cell(int n, const Vec3 &centre, double radius, unsigned seed, std::vector<Vec3> &x,
               std::vector<double> &m)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  x.clear();
  m.clear();
  while (static_cast<int>(x.size()) < n) {
    const Vec3 d{u(rng), u(rng), u(rng)};
    if (norm2(d) > 1.0) continue;
    x.push_back(centre + radius * d);
    m.push_back(1.0 + 0.5 * u(rng));
  }
  Vec3 cm{};
  double mass = 0.0;
  for (size_t k = 0; k < x.size(); k++) {
    cm += m[k] * x[k];
    mass += m[k];
  }
  cm = (1.0 / mass) * cm;
  Cell c{cm, std::vector<double>(kMultipoleSize, 0.0)};
  for (size_t k = 0; k < x.size(); k++) multipole_add_point(c.moments.data(), 4, x[k] - cm, m[k]);
  return c;
}

// The multipole expansion of a cell (order 4) at target: what the local expansion re-expands.
void multipole_at(const Cell &c, const Vec3 &target, double &pot, Vec3 &acc)
{
  double field[kMultipoleSize];
  multipole_field(c.moments.data(), 4, field);
  pot = 0.0;
  acc = {};
  multipole_evaluate(field, 4, target - c.cm, pot, acc);
}

void local_at(const std::vector<Cell> &cells, const Vec3 &centre, const Vec3 &target,
              double &pot, Vec3 &acc)
{
  std::vector<double> cx, cy, cz;
  std::vector<std::vector<double>> folded;
  std::vector<const double *> mom;
  for (const auto &c : cells) {
    cx.push_back(c.cm.x);
    cy.push_back(c.cm.y);
    cz.push_back(c.cm.z);
    folded.emplace_back(kLocalTerms);
    local_moments(c.moments.data(), 4, folded.back().data());
  }
  for (const auto &f : folded) mom.push_back(f.data());
  double local[kLocalTerms] = {};
  const double ctr[3] = {centre.x, centre.y, centre.z};
  local_add_cells(static_cast<int>(cells.size()), cx.data(), cy.data(), cz.data(), mom.data(), 4,
                  ctr, local);
  double full[kLocalSize] = {};
  local_expand(local, full);
  pot = 0.0;
  double ax = 0.0, ay = 0.0, az = 0.0;
  local_evaluate(full, ctr, 1, &target.x, &target.y, &target.z, &ax, &ay, &az, &pot);
  acc = {ax, ay, az};
}

}    // namespace

TEST(LocalExpansion, PointMassTaylorSeriesConvergesAtTheFifthPower)
{
  // One unit mass at the origin (moments: mass only); the expansion about R = (3, -2, 1.5)
  // evaluated at |y| = h R / |R| rotated off-axis: the first dropped term is degree 5.
  const Vec3 R{3.0, -2.0, 1.5};
  std::vector<double> mom(kMultipoleSize, 0.0);
  mom[0] = 1.0;
  const Cell c{{0.0, 0.0, 0.0}, mom};
  const Vec3 dir = (1.0 / std::sqrt(3.0)) * Vec3{1.0, 1.0, -1.0};
  double err_pot[2], err_acc[2];
  for (int k = 0; k < 2; k++) {
    const Vec3 y = (0.4 / (k + 1)) * dir;
    const Vec3 target = R + y;
    double pot, pot_ref = -1.0 / norm(target);
    Vec3 acc, acc_ref = (-1.0 / std::pow(norm(target), 3)) * target;
    local_at({c}, R, target, pot, acc);
    err_pot[k] = std::fabs(pot - pot_ref) / std::fabs(pot_ref);
    err_acc[k] = norm(acc - acc_ref) / norm(acc_ref);
    std::printf("|y| = %.2f: potential %.3e, acceleration %.3e relative error\n", norm(y),
                err_pot[k], err_acc[k]);
  }
  // halving |y| divides the potential's error by ~2^5 and the gradient's (degree 4 left) by ~2^4
  EXPECT_GT(err_pot[0] / err_pot[1], 0.5 * std::pow(2.0, 5));
  EXPECT_GT(err_acc[0] / err_acc[1], 0.5 * std::pow(2.0, 4));
  // (|y| / |R|)^5 = (0.4 / 3.9)^5 ~ 1e-5
  EXPECT_LT(err_pot[0], 1e-4);
  EXPECT_LT(err_acc[0], 1e-3);
}

TEST(LocalExpansion, ReproducesACellsMultipoleExpansionNearTheCentre)
{
  // A cluster of radius 1 at distance 12 from the centre; targets within 0.5 of the centre.
  // Every moment enters exactly, so the local expansion departs from the cell's multipole
  // expansion only by the local truncation, (0.5 / 12)^5 ~ 1e-7 relative.
  std::vector<Vec3> x;
  std::vector<double> m;
  const Cell c = make_cell(50, {8.0, -7.0, 6.0}, 1.0, 3, x, m);
  const Vec3 centre{0.3, 0.1, -0.2};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5 / std::sqrt(3.0), 0.5 / std::sqrt(3.0));
  double worst_pot = 0.0, worst_acc = 0.0, higher_moments = 0.0;
  for (int k = 0; k < 20; k++) {
    const Vec3 target = centre + Vec3{u(rng), u(rng), u(rng)};
    double pot, pot_ref;
    Vec3 acc, acc_ref;
    local_at({c}, centre, target, pot, acc);
    multipole_at(c, target, pot_ref, acc_ref);
    worst_pot = std::max(worst_pot, std::fabs(pot - pot_ref) / std::fabs(pot_ref));
    worst_acc = std::max(worst_acc, norm(acc - acc_ref) / norm(acc_ref));
    // the size of what the quadrupole and higher add: the test must resolve it
    const double pot_mono = -c.moments[0] / norm(target - c.cm);
    higher_moments = std::max(higher_moments, std::fabs(pot_ref - pot_mono) / std::fabs(pot_ref));
  }
  std::printf("worst relative difference: potential %.3e, acceleration %.3e (higher moments "
              "add %.3e)\n", worst_pot, worst_acc, higher_moments);
  EXPECT_LT(worst_pot, 1e-6);
  EXPECT_LT(worst_acc, 1e-5);
  EXPECT_GT(higher_moments, 100.0 * worst_pot);
}

TEST(LocalExpansion, SumsAnyNumberOfCells)
{
  // 11 cells (a full block of 8 and a partial one): their joint expansion equals the sum of
  // each alone, to round-off, and the sum of the particles' direct potential to the
  // expansion's truncation.
  std::vector<Cell> cells;
  std::vector<Vec3> all_x;
  std::vector<double> all_m;
  for (int k = 0; k < 11; k++) {
    std::vector<Vec3> x;
    std::vector<double> m;
    const double phi = 0.57 * k, z = -0.8 + 0.15 * k;
    const Vec3 where = 10.0 * Vec3{std::sqrt(1 - z * z) * std::cos(phi),
                                   std::sqrt(1 - z * z) * std::sin(phi), z};
    cells.push_back(make_cell(20, where, 0.5, 100 + k, x, m));
    all_x.insert(all_x.end(), x.begin(), x.end());
    all_m.insert(all_m.end(), m.begin(), m.end());
  }
  const Vec3 centre{0.0, 0.0, 0.0}, target{0.2, -0.3, 0.1};
  double pot_all;
  Vec3 acc_all;
  local_at(cells, centre, target, pot_all, acc_all);
  double pot_sum = 0.0, pot_direct = 0.0;
  Vec3 acc_sum{}, acc_direct{};
  for (const auto &c : cells) {
    double p;
    Vec3 a;
    local_at({c}, centre, target, p, a);
    pot_sum += p;
    acc_sum += a;
  }
  for (size_t k = 0; k < all_x.size(); k++) {
    const Vec3 d = all_x[k] - target;
    pot_direct -= all_m[k] / norm(d);
    acc_direct += (all_m[k] / std::pow(norm(d), 3)) * d;
  }
  EXPECT_NEAR(pot_all, pot_sum, 1e-13 * std::fabs(pot_sum));
  EXPECT_LT(norm(acc_all - acc_sum), 1e-12 * norm(acc_sum));
  // multipole truncation (0.5 / 10)^5 and local (0.4 / 10)^5: both ~1e-7 .. 1e-6
  EXPECT_NEAR(pot_all, pot_direct, 1e-5 * std::fabs(pot_direct));
  EXPECT_LT(norm(acc_all - acc_direct), 1e-4 * norm(acc_direct));
}

TEST(LocalExpansion, ShiftIsExact)
{
  // An expansion is a polynomial: moved to another centre it gives the same values everywhere.
  std::vector<Vec3> x;
  std::vector<double> m;
  const Cell c = make_cell(30, {9.0, 4.0, -6.0}, 1.0, 8, x, m);
  std::vector<double> folded(kLocalTerms);
  local_moments(c.moments.data(), 4, folded.data());
  const double *f = folded.data();
  const double centre[3] = {0.1, 0.2, -0.3}, shift[3] = {0.35, -0.2, 0.15};
  const double moved[3] = {centre[0] + shift[0], centre[1] + shift[1], centre[2] + shift[2]};
  double independent[kLocalTerms] = {}, full[kLocalSize] = {}, shifted[kLocalSize] = {};
  local_add_cells(1, &c.cm.x, &c.cm.y, &c.cm.z, &f, 4, centre, independent);
  local_expand(independent, full);
  local_shift(full, shift, shifted);
  const double tx[3] = {0.4, -0.1, 0.6}, ty[3] = {0.0, 0.5, -0.4}, tz[3] = {-0.3, 0.2, 0.1};
  for (int i = 0; i < 3; i++) {
    double a[2][3] = {}, pot[2] = {};
    local_evaluate(full, centre, 1, &tx[i], &ty[i], &tz[i], &a[0][0], &a[0][1], &a[0][2], &pot[0]);
    local_evaluate(shifted, moved, 1, &tx[i], &ty[i], &tz[i], &a[1][0], &a[1][1], &a[1][2],
                   &pot[1]);
    const Vec3 a0 = Vec3::load(a[0]), a1 = Vec3::load(a[1]);
    EXPECT_NEAR(pot[1], pot[0], 1e-13 * std::fabs(pot[0])) << i;
    EXPECT_LT(norm(a1 - a0), 1e-12 * norm(a0)) << i;
  }
}
