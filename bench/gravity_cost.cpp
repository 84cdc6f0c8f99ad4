// pkddem bench: cost and accuracy of the gravity tree (no LAMMPS) on a Plummer sphere.
// For theta in {0.3, 0.5, 0.7, 0.9} and order 0..4: seconds per evaluation (build + walk),
// microseconds per particle, interactions per particle, and the rms and 99th-percentile
// relative force error against the exact sum on up to 1000 random targets.
// Build: target pkddem_gravity_cost; run: build/bench/pkddem_gravity_cost [N] [reps]
#include "core/gravity_tree.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using namespace pkddem;

namespace {

// Plummer sphere of scale radius 1 and total mass 1, truncated at 20 scale radii.
void plummer(int n, unsigned seed, std::vector<double> &x, std::vector<double> &m)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  x.resize(3 * n);
  m.assign(n, 1.0 / n);
  for (int i = 0; i < n; i++) {
    double r;
    do {
      r = 1.0 / std::sqrt(std::pow(u(rng), -2.0 / 3.0) - 1.0);
    } while (!(r < 20.0));
    const double cz = 2.0 * u(rng) - 1.0, phi = 2.0 * M_PI * u(rng);
    const double sz = std::sqrt(1.0 - cz * cz);
    x[3 * i] = r * sz * std::cos(phi);
    x[3 * i + 1] = r * sz * std::sin(phi);
    x[3 * i + 2] = r * cz;
  }
}

double seconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}    // namespace

int main(int argc, char **argv)
{
  const int n = argc > 1 ? std::atoi(argv[1]) : 100000;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 1;
  std::vector<double> x, m;
  plummer(n, 1989, x, m);

  // exact accelerations on a random subset of targets
  const int ntarget = std::min(n, 1000);
  std::vector<int> targets(n);
  for (int i = 0; i < n; i++) targets[i] = i;
  std::shuffle(targets.begin(), targets.end(), std::mt19937(7));
  targets.resize(ntarget);
  std::vector<double> exact(3 * ntarget, 0.0);
  for (int t = 0; t < ntarget; t++) {
    const int i = targets[t];
    double a[3] = {0, 0, 0};
    for (int j = 0; j < n; j++) {
      if (j == i) continue;
      const double d[3] = {x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1], x[3 * j + 2] - x[3 * i + 2]};
      const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      const double f = m[j] / (r2 * std::sqrt(r2));
      for (int k = 0; k < 3; k++) a[k] += f * d[k];
    }
    for (int k = 0; k < 3; k++) exact[3 * t + k] = a[k];
  }

  std::printf("Plummer sphere, N = %d, bucket %d, %d rep(s) per point, exact reference on %d "
              "targets\n", n, GravityOptions{}.bucket, reps, ntarget);
  std::printf("%5s %5s %10s %8s %8s %8s %8s %10s %10s\n", "theta", "order", "s/eval", "us/part",
              "build_s", "pp/part", "pc/part", "rms_err", "p99_err");
  std::vector<double> acc(3 * n), pot(n);
  for (double theta : {0.3, 0.5, 0.7, 0.9}) {
    for (int order = 0; order <= 4; order++) {
      GravityOptions opt;
      opt.theta = theta;
      opt.order = order;
      GravityTree tree(opt);
      GravityStats stats;
      double best = 1e300;
      for (int r = 0; r < reps; r++) {
        std::fill(acc.begin(), acc.end(), 0.0);
        std::fill(pot.begin(), pot.end(), 0.0);
        stats = GravityStats{};
        const double t0 = seconds();
        tree.build(n, x.data(), m.data(), nullptr);
        tree.evaluate({}, nullptr, acc.data(), pot.data(), &stats);
        best = std::min(best, seconds() - t0);
      }
      std::vector<double> err(ntarget);
      double sum2 = 0.0;
      for (int t = 0; t < ntarget; t++) {
        const int i = targets[t];
        double e2 = 0.0, a2 = 0.0;
        for (int k = 0; k < 3; k++) {
          const double d = acc[3 * i + k] - exact[3 * t + k];
          e2 += d * d;
          a2 += exact[3 * t + k] * exact[3 * t + k];
        }
        err[t] = std::sqrt(e2 / a2);
        sum2 += e2 / a2;
      }
      std::sort(err.begin(), err.end());
      std::printf("%5.2f %5d %10.4f %8.3f %8.4f %8.1f %8.1f %10.3e %10.3e\n", theta, order, best,
                  1e6 * best / n, stats.build_seconds, stats.pp / n, stats.pc / n,
                  std::sqrt(sum2 / ntarget), err[static_cast<int>(0.99 * (ntarget - 1))]);
      std::fflush(stdout);
    }
  }
  return 0;
}
