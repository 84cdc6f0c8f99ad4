#include "core/ssdem_contact.h"
#include "kernel_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>
#include <utility>
#include <vector>

using namespace pkddem;
using namespace pkddem::testing;

namespace {

constexpr double kRoundoff = 1e-12;    // relative, for O(1)-conditioned expressions

}    // namespace

TEST(SsdemContact, ApartMeansNoContact)
{
  SsdemHistory h;
  SsdemContact c;
  const auto p = sphere({0, 0, 0}, 1.0, 1.0), n = sphere({2.0, 0, 0}, 1.0, 1.0);
  EXPECT_FALSE(ssdem_contact_dynamic(all_terms(), params(100), p, n, h, 1e-3, true, c));
  EXPECT_FALSE(h.in_contact());
}

TEST(SsdemContact, NormalSpringAndDashpot)
{
  // n approaches p at 0.5 along +x... i.e. u.n = -0.5
  const double kn = 1000, en = 0.7, mp = 2.0, mn = 3.0;
  const auto p = sphere({0, 0, 0}, 1.0, mp), n = sphere({1.9, 0, 0}, 1.0, mn, {-0.5, 0, 0});
  SsdemHistory h;
  SsdemContact c;
  SsdemTerms t;
  t.damping = true;
  ASSERT_TRUE(ssdem_contact_dynamic(t, params(kn, en), p, n, h, 1e-3, true, c));
  const double mu = mp * mn / (mp + mn);
  const double ln_e = std::log(en);
  const double cn = -2.0 * ln_e * std::sqrt(kn * mu) / std::sqrt(M_PI * M_PI + ln_e * ln_e);
  const double expected = kn * 0.1 + cn * 0.5;    // S12 eq. 15, repulsive
  EXPECT_NEAR(c.overlap, 0.1, 1e-15);
  EXPECT_NEAR(c.normal_force, expected, kRoundoff * expected);
  EXPECT_NEAR(c.force.x, -expected, kRoundoff * expected);    // pushes p away from n
  EXPECT_EQ(c.force.y, 0.0);
  EXPECT_NEAR(c.energy, 0.5 * kn * 0.01, kRoundoff);
}

TEST(SsdemContact, LeverArmsMeetAtTheIntersectionCircle)
{
  // unequal radii: both lever arms end at the same point, so torques conserve spin exactly
  const double sp = 1.0, sn = 0.5, r = 1.3;
  const double lp = (sp * sp - sn * sn + r * r) / (2 * r);
  const auto p = sphere({0, 0, 0}, sp, 1.0, {}, {0, 0, 3.0});
  const auto n = sphere({r, 0, 0}, sn, 0.2, {0, 0.4, 0});
  SsdemHistory h;
  SsdemContact c;
  SsdemTerms t;
  t.friction = true;
  ASSERT_TRUE(ssdem_contact_dynamic(t, params(1e4, 1, 1, 0.5), p, n, h, 1e-3, true, c));
  // the spring after one step is h u_t, u_t = (v_n - v_p) + l_n (n x w_n) + l_p (n x w_p) with
  // n = x, w_n = 0, n x w_p = x x (3 z) = -3 y: u_t = (0.4 - 3 l_p) y, which points along -y
  const double ut_y = 0.4 - 3.0 * lp;
  ASSERT_LT(ut_y, 0.0);
  EXPECT_NEAR(h.spring.y, ut_y * 1e-3, 1e-15);
  EXPECT_EQ(h.spring.x, 0.0);
  EXPECT_EQ(h.spring.z, 0.0);
  // below the Coulomb limit the force on p is the spring's: it drags p along n's surface motion
  EXPECT_LT(c.tangential_force.y, 0.0);
  // torque on p = l_p n x F_t; on n = l_n n x F_t
  EXPECT_NEAR(c.torque_p.z, lp * c.tangential_force.y, 1e-13);
  EXPECT_NEAR(c.torque_n.z, (r - lp) * c.tangential_force.y, 1e-13);
  // total angular momentum change about the origin: r_p x F + r_n x (-F) + torques = 0
  const Vec3 total = cross(p.x, c.force) + cross(n.x, -c.force) + c.torque_p + c.torque_n;
  EXPECT_NEAR(norm(total), 0.0, 1e-13);
}

TEST(SsdemContact, SticksBelowAndSlidesAtTheCoulombLimit)
{
  const double kn = 1e4, mus = 0.3;
  const auto p = sphere({0, 0, 0}, 1.0, 1.0);
  SsdemTerms t;
  t.friction = true;
  const auto prm = params(kn, 1, 1, mus);
  SsdemHistory h;
  SsdemContact c;
  // n slides slowly along +y: the spring grows linearly while k_t S < mu_s F_n ...
  const auto n = sphere({1.99, 0, 0}, 1.0, 1.0, {0, 1.0, 0});
  const double dt = 1e-4, fn = kn * 0.01, ft_max = mus * fn;
  int steps_stuck = 0;
  for (int step = 1; step <= 200; step++) {
    ASSERT_TRUE(ssdem_contact_dynamic(t, prm, p, n, h, dt, true, c));
    const double ft = norm(c.tangential_force);
    EXPECT_LE(ft, ft_max * (1 + 1e-14));
    if (prm.kt * step * dt < ft_max) {
      EXPECT_NEAR(ft, prm.kt * step * dt, 1e-12 * ft_max);
      steps_stuck++;
    } else {
      // ... then it sits on the limit, the spring reset onto it, the force along +y on p
      EXPECT_NEAR(ft, ft_max, 1e-12 * ft_max);
      EXPECT_NEAR(norm(h.spring), ft_max / prm.kt, 1e-12 * ft_max / prm.kt);
      EXPECT_GT(c.tangential_force.y, 0.0);
    }
  }
  EXPECT_GT(steps_stuck, 10);
  EXPECT_LT(steps_stuck, 200);
}

TEST(SsdemContact, SpringTurnsRigidlyWithThePair)
{
  // A stuck pair turning rigidly about z: S keeps its length and stays in the tangent plane
  // (a projection would lose |S| (1 - cos dtheta) each step).
  SsdemTerms t;
  t.friction = true;
  const auto prm = params(1e4, 1, 1, 10.0);
  SsdemHistory h;
  SsdemContact c;
  const double r = 1.98, dt = 1e-3, w = 2.0;
  auto pair_at = [&](double theta, SsdemSphere &p, SsdemSphere &n) {
    const Vec3 e{std::cos(theta), std::sin(theta), 0};
    p = sphere(-0.5 * r * e, 1.0, 1.0, -0.5 * r * w * Vec3{-e.y, e.x, 0}, {0, 0, w});
    n = sphere(0.5 * r * e, 1.0, 1.0, 0.5 * r * w * Vec3{-e.y, e.x, 0}, {0, 0, w});
  };
  SsdemSphere p, n;
  pair_at(0.0, p, n);
  h.spring = {0, 1e-3, 2e-3};    // a loaded spring in the tangent plane of x
  h.normal = {1, 0, 0};
  for (int step = 1; step <= 500; step++) {
    pair_at(w * dt * step, p, n);
    ASSERT_TRUE(ssdem_contact_dynamic(t, prm, p, n, h, dt, true, c));
  }
  // rigid rotation: relative surface velocity is zero, so only the rotation acts on S
  EXPECT_NEAR(norm(h.spring), std::sqrt(5e-6), 1e-12);
  EXPECT_NEAR(dot(h.spring, h.normal), 0.0, 1e-15);
  const double theta = w * dt * 500;
  EXPECT_NEAR(h.spring.x, -1e-3 * std::sin(theta), 1e-12);
  EXPECT_NEAR(h.spring.y, 1e-3 * std::cos(theta), 1e-12);
  EXPECT_NEAR(h.spring.z, 2e-3, 1e-12);
}

TEST(SsdemContact, RollingAndTwistingOpposeRelativeSpinAfterOneContactTime)
{
  const double kn = 1e4, mur = 0.1, mut = 0.2;
  const auto prm = params(kn, 1, 1, 0, mur, mut);
  SsdemTerms t;
  t.rolling = t.twisting = true;
  const auto p = sphere({0, 0, 0}, 1.0, 1.0, {}, {0.0, 2.0, 1.0});    // roll about y, twist x?
  const auto n = sphere({1.99, 0, 0}, 1.0, 1.0);
  SsdemHistory h;
  SsdemContact c;
  ASSERT_TRUE(ssdem_contact_dynamic(t, prm, p, n, h, 1e-3, true, c));
  EXPECT_EQ(norm(c.torque_p), 0.0);    // younger than tau: a bounce feels none
  h.age = 1.0;                          // >> tau = pi sqrt(0.5 / 1e4)
  const auto spin = sphere({0, 0, 0}, 1.0, 1.0, {}, {3.0, 2.0, 0.0});
  ASSERT_TRUE(ssdem_contact_dynamic(t, prm, spin, n, h, 1e-3, true, c));
  const double fn = kn * 0.01;
  const double lp = 0.5 * 1.99, rc = std::sqrt(1.0 - lp * lp);
  // twisting about the normal x: -mut fn rc sign(w_p.x); rolling about y: -mur fn R* y
  EXPECT_NEAR(c.torque_p.x, -mut * fn * rc, 1e-12);
  EXPECT_NEAR(c.torque_p.y, -mur * fn * 0.5, 1e-12);
  EXPECT_NEAR(c.torque_p.z, 0.0, 1e-15);
  EXPECT_NEAR(norm(c.torque_p + c.torque_n), 0.0, 1e-15);    // a pure couple
}

TEST(SsdemContact, VariantsWithoutATermEqualTheTermAtZero)
{
  // Leaving a term out must change nothing when its coefficient is zero: the compile-time
  // variants are an optimisation, not a different model.
  const auto p = sphere({0.1, -0.2, 0}, 1.0, 1.3, {0.2, 0.1, -0.3}, {1, -2, 0.5});
  const auto n = sphere({1.2, 0.9, 0.5}, 0.8, 0.7, {-0.1, 0.4, 0.2}, {-0.3, 0.7, 2});
  for (int mask = 0; mask < 16; mask++) {
    const SsdemTerms t = SsdemTerms::from_index(mask);
    const auto prm = params(5e3, t.damping ? 0.6 : 1.0, t.damping ? 0.4 : 1.0,
                            t.friction ? 0.5 : 0.0, t.rolling ? 0.1 : 0.0, t.twisting ? 0.1 : 0.0);
    SsdemHistory h1, h2;
    h1.age = h2.age = 10.0;
    SsdemContact c1, c2;
    ASSERT_TRUE(ssdem_contact_dynamic(t, prm, p, n, h1, 1e-3, true, c1));
    ASSERT_TRUE(ssdem_contact_dynamic(all_terms(), prm, p, n, h2, 1e-3, true, c2));
    EXPECT_NEAR(norm(c1.force - c2.force), 0.0, 1e-12 * norm(c2.force)) << mask;
    EXPECT_NEAR(norm(c1.torque_p - c2.torque_p), 0.0, 1e-12) << mask;
    EXPECT_NEAR(norm(c1.torque_n - c2.torque_n), 0.0, 1e-12) << mask;
  }
}

// Integrates a head-on collision with the kernel and velocity Verlet (LAMMPS's scheme, with
// the dashpot fed predicted velocities as pair_style ssdem does): returns the restitution and
// the contact duration in units of the analytic tau; with limit_damping, the normal force
// clamped at zero; normal_forces, if given, receives F_N at each step of the contact.
static void collide(double en, double steps_per_tau, double &restitution, double &duration,
                    double gap = 1e-5, bool limit_damping = false,
                    std::vector<double> *normal_forces = nullptr)
{
  const double kn = 1e4, m = 0.01, r = 0.01, v0 = 0.5;
  const double mu = 0.5 * m;
  const double tau = contact_time(kn, en, mu);
  const double dt = tau / steps_per_tau;
  auto prm = params(kn, en);
  if (limit_damping) prm.fn_min = 0.0;
  SsdemTerms t;
  t.damping = true;
  t.limit_damping = limit_damping;
  double x1 = -r - 0.5 * gap, x2 = r + 0.5 * gap, v1 = v0, v2 = -v0, f1 = 0;
  SsdemHistory h;
  bool touching = false;
  auto force = [&]() {
    // S12's prediction of the velocities at the force's time: v(t+h) ~ v(t+h/2) + h/2 a(t)
    auto p = sphere({x1, 0, 0}, r, m, {v1, 0, 0}), n = sphere({x2, 0, 0}, r, m, {v2, 0, 0});
    p.v_pred.x = v1 + 0.5 * dt * f1 / m;
    n.v_pred.x = v2 - 0.5 * dt * f1 / m;
    SsdemContact c;
    touching = ssdem_contact_dynamic(t, prm, p, n, h, dt, true, c);
    if (!touching) return 0.0;
    if (normal_forces) normal_forces->push_back(c.normal_force);
    return c.force.x;
  };
  int contact_steps = 0;
  for (int step = 0; step < 1000000 && !(contact_steps > 0 && !touching); step++) {
    v1 += 0.5 * dt * f1 / m;
    v2 -= 0.5 * dt * f1 / m;
    x1 += dt * v1;
    x2 += dt * v2;
    f1 = force();
    if (touching) contact_steps++;
    v1 += 0.5 * dt * f1 / m;
    v2 -= 0.5 * dt * f1 / m;
  }
  restitution = (v2 - v1) / (2 * v0);
  duration = contact_steps * dt / tau;
}

TEST(SsdemContact, HeadOnRestitutionAndDurationAtTauOver50)
{
  // The integrator's error at h = tau/50 is O((h/tau)^2) ~ 4e-4 on e and one step (2%)
  // on the duration: 1% and 2% bound them (the targets).
  for (double en : {0.5, 0.8, 0.95}) {
    double e, d;
    collide(en, 50, e, d);
    EXPECT_NEAR(e, en, 0.01 * en) << en;
    EXPECT_NEAR(d, 1.0, 0.02) << en;
  }
}

TEST(SsdemContact, RestitutionErrorFallsWithTheStep)
{
  double previous = 1.0;
  for (double steps : {10.0, 20.0, 50.0, 100.0}) {
    double e, d;
    collide(0.8, steps, e, d);
    const double err = std::fabs(e - 0.8) / 0.8;
    EXPECT_LT(err, previous) << steps;
    previous = err;
  }
}

TEST(SsdemContact, RestitutionDoesNotDependOnWhereInAStepTheContactStarts)
{
  // Without the dashpot's entry/exit weighting the error would swing by 2 zeta h/tau = 1.7%
  // at en = 0.5, h = tau/50 as the first overlap moves through a step; with it, the spread
  // is O((h/tau)^2), measured 5e-4: 0.2% bounds it with margin.
  const double en = 0.5;
  double lo = 1.0, hi = 0.0;
  for (int k = 0; k < 10; k++) {
    double e, d;
    const double step_travel = 1.0 * contact_time(1e4, en, 0.005) / 50;    // 2 v0 h
    collide(en, 50, e, d, 1e-5 + 0.1 * k * step_travel);
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  EXPECT_LT((hi - lo) / en, 0.002);
  EXPECT_NEAR(0.5 * (hi + lo), en, 0.003 * en);
}

// The damped linear oscillator (unit natural frequency, damping ratio zeta) closes at x = 0
// with speed v0: x = v0/wd exp(-zeta t) sin(wd t). Its force kn x + C_n dx/dt is zero at
// wd t* = pi - 2 asin(zeta) and tensile from there to the parting at wd t = pi, where it is
// C_n u_n (u_n = -en v0: the most negative value, since the force still falls there for
// zeta < 1/2). Clamped at zero, the spheres fly apart from t* with the speed they have then,
// v0 exp(-zeta t*): the restitution is en exp(2 zeta asin(zeta) / sqrt(1 - zeta^2)).
static double clamped_restitution(double en)
{
  const double zeta = damping_ratio(en);
  return en * std::exp(2.0 * zeta * std::asin(zeta) / std::sqrt(1.0 - zeta * zeta));
}

TEST(SsdemContact, WithoutLimitDampingTheNormalForceTurnsTensileBeforeParting)
{
  // At h = tau/20000 the sampled contact is the analytic one: the force before the last step
  // is C_n u_n at parting to 1% (kn x there is below 0.5% of it), and the force is tensile
  // for the last 2 asin(zeta)/pi of the contact (13.8% at en 0.5, 4.5% at 0.8, 1.0% at 0.95)
  // to a few steps. The last step's force is the dashpot's times its weight, the fraction of
  // its kick in contact, which reaches 1.5 there (core/ssdem_contact.h): so the most negative
  // force a step applies lies between C_n u_n and 1.5 C_n u_n.
  for (double en : {0.5, 0.8, 0.95}) {
    std::vector<double> fn;
    double e, d;
    collide(en, 20000, e, d, 1e-5, false, &fn);
    ASSERT_GT(fn.size(), 10000u);
    const double mu = 0.005, kn = 1e4, v0 = 0.5;
    const double cn = 2.0 * damping_ratio(en) * std::sqrt(kn * mu);
    const double at_parting = -cn * en * 2.0 * v0;
    const double before_last = *std::min_element(fn.begin(), fn.end() - 1);
    EXPECT_NEAR(before_last, at_parting, 0.01 * std::fabs(at_parting)) << en;
    EXPECT_EQ(before_last, fn[fn.size() - 2]) << en;    // still falling at parting
    EXPECT_LE(fn.back(), 0.0) << en;
    EXPECT_GE(fn.back(), 1.5 * 1.01 * at_parting) << en;
    const double negative =
        static_cast<double>(std::count_if(fn.begin(), fn.end(), [](double f) { return f < 0; }));
    EXPECT_NEAR(negative / fn.size(), 2.0 * std::asin(damping_ratio(en)) / M_PI, 0.001) << en;
    EXPECT_NEAR(e, en, 0.001 * en) << en;
  }
}

TEST(SsdemContact, LimitDampingKeepsTheNormalForceRepulsiveAndRaisesTheRestitution)
{
  // with the clamp the restitution is the clamped oscillator's, above en (0.5503 for 0.5,
  // 0.8081 for 0.8, 0.9505 for 0.95), to the integrator's error: 1% at S12's h = tau/50,
  // 0.1% at tau/2000
  for (double steps : {50.0, 2000.0}) {
    for (double en : {0.5, 0.8, 0.95}) {
      std::vector<double> fn;
      double e, d;
      collide(en, steps, e, d, 1e-5, true, &fn);
      ASSERT_FALSE(fn.empty());
      EXPECT_GE(*std::min_element(fn.begin(), fn.end()), 0.0) << en << " tau/" << steps;
      const double expected = clamped_restitution(en);
      EXPECT_GT(expected, en);
      EXPECT_NEAR(e, expected, (steps == 50.0 ? 0.01 : 0.001) * expected)
          << en << " tau/" << steps;
      // and the clamp acts: at tau/50 the unclamped law gives en, well apart for en <= 0.8
      double e_free, d_free;
      collide(en, steps, e_free, d_free);
      if (en <= 0.8) {
        EXPECT_GT(e - e_free, 0.5 * (expected - en)) << en << " tau/" << steps;
      }
    }
  }
}

TEST(SsdemContact, LimitDampingClampsOnlyTheTypePairsThatAskForIt)
{
  // a parting pair, where the dashpot outweighs the spring: F_N < 0 without the clamp; the
  // clamped variant with the pair's fn_min = -inf (no limit_damping) gives the same bits,
  // with fn_min = 0 zero normal force, and friction then has no Coulomb limit to act with
  SsdemTerms free_terms, clamped_terms;
  free_terms.damping = free_terms.friction = true;
  clamped_terms = free_terms;
  clamped_terms.limit_damping = true;
  ASSERT_EQ(clamped_terms.index(), free_terms.index() | 16);
  const auto p = sphere({0, 0, 0}, 1.0, 1.0), n = sphere({1.9999, 0, 0}, 1.0, 1.0, {0.5, 5.0, 0});
  auto prm = params(1e4, 0.5, 0.5, 0.5);
  SsdemHistory h1, h2, h3;
  SsdemContact free_law, unclamped_pair, clamped_pair;
  ASSERT_TRUE(ssdem_contact_dynamic(free_terms, prm, p, n, h1, 1e-4, true, free_law));
  ASSERT_TRUE(ssdem_contact_dynamic(clamped_terms, prm, p, n, h2, 1e-4, true, unclamped_pair));
  prm.fn_min = 0.0;
  ASSERT_TRUE(ssdem_contact_dynamic(clamped_terms, prm, p, n, h3, 1e-4, true, clamped_pair));
  ASSERT_LT(free_law.normal_force, 0.0);
  EXPECT_EQ(unclamped_pair.normal_force, free_law.normal_force);
  EXPECT_EQ(unclamped_pair.force.x, free_law.force.x);
  EXPECT_EQ(unclamped_pair.force.y, free_law.force.y);
  // unclamped, friction acts with |F_N| (the tangential dashpot alone is over the limit)
  EXPECT_NEAR(norm(free_law.tangential_force), 0.5 * std::fabs(free_law.normal_force), 1e-12);
  EXPECT_EQ(clamped_pair.normal_force, 0.0);
  EXPECT_EQ(norm(clamped_pair.force), 0.0);
  // without damping the force is never attractive: the clamp is no variant of its own
  SsdemTerms elastic;
  elastic.limit_damping = true;
  EXPECT_EQ(elastic.index(), 0);
  EXPECT_FALSE(SsdemTerms::from_index(16).limit_damping);
}

TEST(SsdemContact, AnEvaluationWithoutUpdateRepeatsASlidingForce)
{
  // A sliding contact whose dashpot points partly against the spring: after the update the
  // spring sits on the Coulomb limit; evaluating again without an update (a run's setup,
  // single()) must give the force the update applied, not kt S + Ct ut below the limit.
  SsdemTerms t;
  t.damping = t.friction = true;
  const auto prm = params(1e4, 0.5, 0.2, 0.3);
  SsdemHistory h;
  h.normal = {1, 0, 0};
  h.spring = {0, 0.0175, 0};    // kt S = 50 along +y, beyond mus fn = 30
  h.age = 1.0;
  // the dashpot (Ct = 34.5) opposes the spring along y and adds along z: the trial force
  // (39.6, 13.8) is over the limit, the reset spring's (19.6, 13.8) would be under it
  const auto p = sphere({0, 0, 0}, 1.0, 1.0);
  const auto n = sphere({1.99, 0, 0}, 1.0, 1.0, {0, -0.3, 0.4});
  SsdemContact stepped, repeated;
  ASSERT_TRUE(ssdem_contact_dynamic(t, prm, p, n, h, 1e-6, true, stepped));
  ASSERT_EQ(h.slipping, 1.0);
  ASSERT_TRUE(ssdem_contact_dynamic(t, prm, p, n, h, 1e-6, false, repeated));
  EXPECT_NEAR(norm(repeated.force - stepped.force), 0.0, 1e-12 * norm(stepped.force));
  EXPECT_NEAR(norm(repeated.tangential_force), 0.3 * std::fabs(stepped.normal_force), 1e-12);
}

TEST(SsdemContact, TouchingWithZeroOverlapByRoundingIsFinite)
{
  // Spheres whose centres are closer than the sum of the radii (rsq < radsum^2: a contact) by
  // so little that the overlap radsum - sqrt(rsq) rounds to exactly 0, approaching at the last
  // drift and parting at the next: the dashpot's weights divide the overlap by the distances
  // travelled, and must give a finite force (a NaN here once stopped a run). With no overlap
  // there is no spring force: what is left is the dashpot's, at most C_n |u_n|, and friction
  // within its Coulomb limit.
  const double r = 0.0025, radsum = 2 * r;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec3 x{}, dir{};
  for (int k = 0; k < 10000; k++) {
    dir = {u(rng), u(rng), u(rng)};
    dir = (1.0 / norm(dir)) * dir;
    x = radsum * dir;
    if (norm2(x) < radsum * radsum && radsum - std::sqrt(norm2(x)) == 0.0) break;
  }
  ASSERT_TRUE(norm2(x) < radsum * radsum && radsum - std::sqrt(norm2(x)) == 0.0);
  const double m = 1.6e-4;
  for (int index = 0; index < 16; index++) {
    const SsdemTerms t = SsdemTerms::from_index(index);
    // closing or opening over the last drift, and over the next (the predicted velocity)
    for (const auto &[vn, vn_next] : {std::pair{-1e-3, -1e-3}, {-1e-3, 1e-3}, {1e-3, 1e-3},
                                      {1e-3, -1e-3}}) {
      SsdemSphere p = sphere({0, 0, 0}, r, m), n = sphere(x, r, m, vn * dir + Vec3{0, 0, 1e-4});
      n.v_pred = vn_next * dir + Vec3{0, 0, 1e-4};
      SsdemHistory h;
      SsdemContact c;
      ASSERT_TRUE(ssdem_contact_dynamic(t, params(100, 0.8, 0.8, 0.5, 0.05, 0.05), p, n, h,
                                        1e-6, true, c));
      EXPECT_EQ(c.overlap, 0.0);
      for (double v : {c.force.x, c.force.y, c.force.z, c.torque_p.x, c.torque_p.y, c.torque_p.z,
                       c.torque_n.x, c.torque_n.y, c.torque_n.z, c.energy, h.spring.x})
        EXPECT_TRUE(std::isfinite(v)) << "terms " << index << ", vn " << vn << " " << vn_next;
      const double cn = t.damping ? 2 * damping_ratio(0.8) * std::sqrt(100 * 0.5 * m) : 0.0;
      const double un_max = 1e-3 + 1e-4;    // |u_n| of either velocity is at most |vn| + 1e-4
      EXPECT_LE(std::fabs(c.normal_force), cn * un_max * (1 + 1e-12)) << "terms " << index;
      EXPECT_LE(norm(c.tangential_force), 0.5 * std::fabs(c.normal_force) * (1 + 1e-12) + 1e-300);
    }
  }
}
