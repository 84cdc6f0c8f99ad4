// The gravity kernels' versions side by side. The resolver runs only the widest version this
// CPU has (simd_kernel.h), so the unit tests of the tree run that one alone; here each version
// is also built alone (pkddem_add_gravity_version, tests/CMakeLists.txt) and run on the same
// particles: the baseline, x86-64-v3 (AVX2 + FMA, with its own single-precision particle
// kernel) and x86-64-v4 (AVX-512), each where this CPU runs it.
#include "gravity_version_probe.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

using pkddem_test::GravityProbeCase;
using pkddem_test::GravityProbeResult;

namespace {

using Probe = void (*)(const GravityProbeCase &, GravityProbeResult &);

bool cpu_has_v3()
{
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
      __builtin_cpu_supports("bmi2");
}

bool cpu_has_v4()
{
  return cpu_has_v3() && __builtin_cpu_supports("avx512f") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512bw");
}

struct Case {
  std::string name;
  GravityProbeCase c;
};

// Two Plummer spheres 12 scale radii apart (so far cells act through local expansions), with
// softenings, under each kernel: the double kernels at theta 0, the single-precision particle
// and cell kernels of every order above it, each softening; and one periodic box.
std::vector<Case> cases()
{
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GravityProbeCase base;
  const int n = 1500;
  for (int i = 0; i < n; i++) {
    double r;
    do {
      r = 1.0 / std::sqrt(std::pow(u(rng), -2.0 / 3.0) - 1.0);
    } while (!(r < 10.0));
    const double cz = 2.0 * u(rng) - 1.0, phi = 6.283185307179586 * u(rng);
    const double sz = std::sqrt(1.0 - cz * cz);
    base.x.insert(base.x.end(), {r * sz * std::cos(phi) + (i % 2 ? 12.0 : 0.0),
                                 r * sz * std::sin(phi), r * cz});
    base.m.push_back(1.0 / n);
    base.eps.push_back(0.02 + 0.02 * u(rng));
  }
  std::vector<Case> out;
  const char *soft_names[] = {"none", "plummer", "spline"};
  for (int soft = 0; soft < 3; soft++) {
    GravityProbeCase c = base;
    c.softening = soft;
    c.theta = 0.0;
    out.push_back({std::string("theta 0, softening ") + soft_names[soft], c});
    for (double theta : {0.5, 0.8})
      for (int order = 1; order <= 4; order++) {
        c.theta = theta;
        c.order = order;
        out.push_back({"theta " + std::to_string(theta).substr(0, 3) + ", order " +
                           std::to_string(order) + ", softening " + soft_names[soft],
                       c});
      }
  }
  GravityProbeCase box = base;
  for (double &x : box.x) x = std::fmod(std::fabs(x), 8.0);
  box.periodic = true;
  box.theta = 0.6;
  for (int d = 0; d < 3; d++) box.box_len[d] = 8.0;
  out.push_back({"periodic, theta 0.6, order 4", box});
  return out;
}

struct Difference {
  // relative to the reference's: each particle's force, and the rms potential (a periodic
  // one is near zero at places)
  double acc_max = 0.0, acc_rms = 0.0, pot_max = 0.0;
  bool same_bits = true;
};

Difference difference(const GravityProbeResult &a, const GravityProbeResult &ref)
{
  Difference d;
  const std::size_t n = ref.pot.size();
  double sum2 = 0.0, pot2 = 0.0;
  for (double p : ref.pot) pot2 += p * p;
  const double pot_rms = std::sqrt(pot2 / static_cast<double>(n));
  for (std::size_t i = 0; i < n; i++) {
    double e2 = 0.0, r2 = 0.0;
    for (int k = 0; k < 3; k++) {
      e2 += (a.acc[3 * i + k] - ref.acc[3 * i + k]) * (a.acc[3 * i + k] - ref.acc[3 * i + k]);
      r2 += ref.acc[3 * i + k] * ref.acc[3 * i + k];
    }
    d.acc_max = std::max(d.acc_max, std::sqrt(e2 / r2));
    sum2 += e2 / r2;
    d.pot_max = std::max(d.pot_max, std::fabs(a.pot[i] - ref.pot[i]) / pot_rms);
  }
  d.acc_rms = std::sqrt(sum2 / static_cast<double>(n));
  d.same_bits = a.acc.size() == ref.acc.size() &&
      std::memcmp(a.acc.data(), ref.acc.data(), sizeof(double) * a.acc.size()) == 0 &&
      std::memcmp(a.pot.data(), ref.pot.data(), sizeof(double) * n) == 0;
  return d;
}

// Version `probe` against the baseline on every case: theta 0 (the double kernels) to
// round-off, theta > 0 to the single-precision kernels' accuracy (gravity_kernels.h: ~1e-7
// relative a term, as the tree tests allow float rounding: 1e-6 rms). Returns how many cases
// gave other bits than the baseline.
int check_against_baseline(const char *version, Probe probe)
{
  int differing = 0;
  for (const Case &k : cases()) {
    GravityProbeResult got, ref;
    probe(k.c, got);
    pkddem_kernels_baseline::gravity_probe(k.c, ref);
    const Difference d = difference(got, ref);
    std::printf("%s against the baseline, %s: acc max %.1e rms %.1e, pot max %.1e%s\n", version,
                k.name.c_str(), d.acc_max, d.acc_rms, d.pot_max, d.same_bits ? " (same bits)" : "");
    const bool exact = k.c.theta == 0.0;
    EXPECT_LT(d.acc_max, exact ? 1e-12 : 1e-5) << version << ", " << k.name;
    EXPECT_LT(d.acc_rms, exact ? 1e-13 : 1e-6) << version << ", " << k.name;
    EXPECT_LT(d.pot_max, exact ? 1e-12 : 3e-6) << version << ", " << k.name;
    if (!d.same_bits) ++differing;
  }
  return differing;
}

}    // namespace

TEST(GravityKernelVersions, X86_64_V3MatchesTheBaseline)
{
  if (!cpu_has_v3()) GTEST_SKIP() << "this CPU has no AVX2 + FMA (x86-64-v3)";
  const int differing =
      check_against_baseline("x86-64-v3", &pkddem_kernels_x86_64_v3::gravity_probe);
  // its own single-precision particle kernel (rsqrt and a Newton step) ran: not the baseline's
  // bits
  EXPECT_GT(differing, 0);
}

TEST(GravityKernelVersions, X86_64_V4MatchesTheBaseline)
{
  if (!cpu_has_v4()) GTEST_SKIP() << "this CPU has no AVX-512 (x86-64-v4)";
  check_against_baseline("x86-64-v4", &pkddem_kernels_x86_64_v4::gravity_probe);
}

// A version built alone is the resolver's clone: the core (which runs the widest version this
// CPU has) gives its bits exactly.
TEST(GravityKernelVersions, TheResolversPickIsTheWidestVersionAlone)
{
  const bool v4 = cpu_has_v4(), v3 = cpu_has_v3();
  const Probe alone = v4 ? &pkddem_kernels_x86_64_v4::gravity_probe
                         : (v3 ? &pkddem_kernels_x86_64_v3::gravity_probe
                               : &pkddem_kernels_baseline::gravity_probe);
  std::printf("this CPU runs %s\n", v4 ? "x86-64-v4" : (v3 ? "x86-64-v3" : "the baseline"));
  for (const Case &k : cases()) {
    GravityProbeResult core, ref;
    pkddem::gravity_probe(k.c, core);
    alone(k.c, ref);
    EXPECT_TRUE(difference(core, ref).same_bits) << k.name;
  }
}
