// pkddem bench: times the gravity tree (build + evaluate, no LAMMPS) on particles read from a
// file, so that every code in bench/gravity/run_gravity_bench.py sees the same particles.
//
//   pkddem_gravity_bench IN OUTDIR REPS THETA:ORDER[:BUCKET] [THETA:ORDER[:BUCKET] ...]
//
// IN: int64 n, then 3n doubles (x0 y0 z0 x1 ...), then n doubles (masses). For each
// THETA:ORDER (bucket BUCKET, default 16; G = 1, no softening, open boundaries) it runs REPS
// evaluations (build + evaluate), prints one line
//   theta order best_seconds build_seconds pp pc best_cpu_seconds far bucket
// (pp, pc: interactions per particle, far: those of pc through local expansions; wall-clock
// and thread CPU time, each the best of REPS) and writes the accelerations of the last one to
// OUTDIR/acc_THETA_ORDER_BUCKET.bin as 3n doubles.
#include "core/gravity_tree.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace pkddem;

namespace {

// CPU time of this thread: what the timings use when the core is shared with other jobs.
double cpu_seconds()
{
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double seconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}    // namespace

int main(int argc, char **argv)
{
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s IN OUTDIR REPS THETA:ORDER [THETA:ORDER ...]\n", argv[0]);
    return 2;
  }
  std::FILE *in = std::fopen(argv[1], "rb");
  if (!in) {
    std::fprintf(stderr, "cannot open %s\n", argv[1]);
    return 1;
  }
  std::int64_t n64 = 0;
  if (std::fread(&n64, sizeof n64, 1, in) != 1) return 1;
  const int n = static_cast<int>(n64);
  std::vector<double> x(3 * static_cast<size_t>(n)), m(n);
  if (std::fread(x.data(), sizeof(double), x.size(), in) != x.size()) return 1;
  if (std::fread(m.data(), sizeof(double), m.size(), in) != m.size()) return 1;
  std::fclose(in);
  const std::string outdir = argv[2];
  const int reps = std::max(1, std::atoi(argv[3]));

  std::vector<double> acc(3 * static_cast<size_t>(n)), pot(n);
  for (int a = 4; a < argc; a++) {
    double theta = 0.5;
    int order = 4, bucket = 16;
    if (std::sscanf(argv[a], "%lf:%d:%d", &theta, &order, &bucket) < 2) {
      std::fprintf(stderr, "bad THETA:ORDER %s\n", argv[a]);
      return 2;
    }
    GravityOptions opt;
    opt.theta = theta;
    opt.order = order;
    opt.bucket = bucket;
    GravityTree tree(opt);
    double best = 1e300, build = 0.0, best_cpu = 1e300;
    GravityStats stats;
    for (int r = 0; r < reps; r++) {
      std::fill(acc.begin(), acc.end(), 0.0);
      std::fill(pot.begin(), pot.end(), 0.0);
      stats = GravityStats{};
      const double t0 = seconds(), c0 = cpu_seconds();
      tree.build(n, x.data(), m.data(), nullptr);
      tree.evaluate({}, nullptr, acc.data(), pot.data(), &stats);
      const double t = seconds() - t0;
      best_cpu = std::min(best_cpu, cpu_seconds() - c0);
      if (t < best) {
        best = t;
        build = stats.build_seconds;
      }
    }
    std::printf("%g %d %.6f %.6f %.2f %.2f %.6f %.2f %d\n", theta, order, best, build,
                stats.pp / n, stats.pc / n, best_cpu, stats.far / n, bucket);
    std::fflush(stdout);
    char name[64];
    std::snprintf(name, sizeof name, "/acc_%g_%d_%d.bin", theta, order, bucket);
    std::FILE *out = std::fopen((outdir + name).c_str(), "wb");
    if (!out) {
      std::fprintf(stderr, "cannot write %s%s\n", outdir.c_str(), name);
      return 1;
    }
    std::fwrite(acc.data(), sizeof(double), acc.size(), out);
    std::fclose(out);
  }
  return 0;
}
