// pkddem: picks the build of the batched contact law (ssdem_batch.cpp) for this CPU.
#include "ssdem_batch.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>

namespace pkddem {

#define PKDDEM_BATCH_ARGS                                                                     \
  const SsdemTerms &, SsdemBatch &, const SsdemSphereArrays &, const SsdemParams *,          \
      const SsdemHistory *, double, bool
#define PKDDEM_SCAN_ARGS                                                                      \
  const SsdemNeighborList &, const SsdemScanArrays &, SsdemBatch &, SsdemBatchSink, void *
void ssdem_batch_eval_generic(PKDDEM_BATCH_ARGS);
void ssdem_batch_scan_generic(PKDDEM_SCAN_ARGS);
#if PKDDEM_BATCH_X86
void ssdem_batch_eval_x86_64_v3(PKDDEM_BATCH_ARGS);
void ssdem_batch_scan_x86_64_v3(PKDDEM_SCAN_ARGS);
void ssdem_batch_eval_x86_64_v3_gather(PKDDEM_BATCH_ARGS);
void ssdem_batch_scan_x86_64_v3_gather(PKDDEM_SCAN_ARGS);
void ssdem_batch_eval_x86_64_v4(PKDDEM_BATCH_ARGS);
void ssdem_batch_scan_x86_64_v4(PKDDEM_SCAN_ARGS);
void ssdem_batch_eval_x86_64_v4_gather(PKDDEM_BATCH_ARGS);
void ssdem_batch_scan_x86_64_v4_gather(PKDDEM_SCAN_ARGS);
#endif

namespace {
using BatchFn = void (*)(PKDDEM_BATCH_ARGS);
using ScanFn = void (*)(PKDDEM_SCAN_ARGS);

struct Build {
  const char *name;
  BatchFn eval;
  ScanFn scan;
  bool gathers = false;    // (after its instruction set's build without them)
};

// the builds this CPU runs, narrowest first (an instruction set's build with gathers after
// the one without)
const std::vector<Build> &runnable_builds()
{
  static const std::vector<Build> builds = [] {
    std::vector<Build> b{{"generic", &ssdem_batch_eval_generic, &ssdem_batch_scan_generic}};
#if PKDDEM_BATCH_X86
    __builtin_cpu_init();
    const bool v3 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
        __builtin_cpu_supports("bmi2");
    const bool v4 = v3 && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw");
    if (v3) {
      b.push_back({"x86-64-v3", &ssdem_batch_eval_x86_64_v3, &ssdem_batch_scan_x86_64_v3});
      b.push_back({"x86-64-v3-gather", &ssdem_batch_eval_x86_64_v3_gather,
                   &ssdem_batch_scan_x86_64_v3_gather, true});
    }
    if (v4) {
      b.push_back({"x86-64-v4", &ssdem_batch_eval_x86_64_v4, &ssdem_batch_scan_x86_64_v4});
      b.push_back({"x86-64-v4-gather", &ssdem_batch_eval_x86_64_v4_gather,
                   &ssdem_batch_scan_x86_64_v4_gather, true});
    }
#endif
    return b;
  }();
  return builds;
}

const Build *find_build(const std::string &name)
{
  for (const Build &b : runnable_builds())
    if (name == b.name) return &b;
  return nullptr;
}

// A block loop (friction and dashpots) on spheres read at scattered indices, as a neighbor
// list reads them, to time the builds on: a fraction of a millisecond a pass.
class TimingScene {
 public:
  TimingScene()
      : v(3 * kSpheres), omega(3 * kSpheres), radius(kSpheres, 0.5), mass(kSpheres, 1.0),
        history(kPairs), batch(std::make_unique<SsdemBatch>())
  {
    unsigned state = 12345u;    // (a fixed sequence: the same scene on every CPU)
    auto next = [&state] { return state = state * 1664525u + 1013904223u; };
    for (double &x : v) x = 1e-3 * (static_cast<int>((next() >> 8) % 2001) - 1000);
    for (double &x : omega) x = 1e-3 * (static_cast<int>((next() >> 8) % 2001) - 1000);
    for (int k = 0; k < 2 * kPairs; k++)
      index.push_back(static_cast<int>((next() >> 10) % kSpheres));
    spheres.v = spheres.v_end = v.data();
    spheres.omega = spheres.omega_end = omega.data();
    spheres.radius = radius.data();
    spheres.mass = mass.data();
    SsdemMaterial m;
    m.kn = 1.0;
    m.kt = 2.0 / 7.0;
    m.en = m.et = 0.8;
    m.mus = 0.5;
    params = SsdemParams(m);
    terms.include(m);
  }
  double seconds(const Build &build)
  {
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < kPairs; k++) {
      batch->add(Vec3(0.99, 0.0, 0.0), index[2 * k], index[2 * k + 1], false, 0, k);
      if (batch->full()) {
        build.eval(terms, *batch, spheres, &params, history.data(), 1e-3, true);
        batch->size = 0;
      }
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

 private:
  static constexpr int kSpheres = 16384, kPairs = 4096;
  std::vector<double> v, omega, radius, mass;
  std::vector<int> index;
  std::vector<SsdemHistory> history;
  std::unique_ptr<SsdemBatch> batch;
  SsdemSphereArrays spheres;
  SsdemParams params;
  SsdemTerms terms;
};

// the faster of two builds here: the best of a few passes each, interleaved
const Build *faster(const Build *a, const Build *b)
{
  TimingScene scene;
  double best_a = 1e30, best_b = 1e30;
  for (int pass = 0; pass < 5; pass++) {
    best_a = std::min(best_a, scene.seconds(*a));
    best_b = std::min(best_b, scene.seconds(*b));
  }
  return best_a <= best_b ? a : b;
}

// the environment's PKDDEM_BATCH_BUILD if this CPU runs it, else the widest instruction set it
// runs, with or without gathers, whichever ran faster here (gathers are faster than loads on
// some CPUs and slower on others; both give the same results)
const Build *initial_build()
{
  const char *requested = std::getenv("PKDDEM_BATCH_BUILD");
  if (const Build *b = requested ? find_build(requested) : nullptr) return b;
  const std::vector<Build> &builds = runnable_builds();
  const Build *widest = &builds.back();
  return widest->gathers ? faster(widest - 1, widest) : widest;
}

const Build *&current_build()
{
  static const Build *build = initial_build();
  return build;
}
}    // namespace

void ssdem_batch_eval(const SsdemTerms &terms, SsdemBatch &batch, const SsdemSphereArrays &spheres,
                      const SsdemParams *params, const SsdemHistory *history, double dt,
                      bool update_history)
{
  current_build()->eval(terms, batch, spheres, params, history, dt, update_history);
}

void ssdem_batch_scan(const SsdemNeighborList &list, const SsdemScanArrays &arrays,
                      SsdemBatch &batch, SsdemBatchSink sink, void *context)
{
  current_build()->scan(list, arrays, batch, sink, context);
}

const char *ssdem_batch_build() { return current_build()->name; }

bool use_ssdem_batch_build(const std::string &name)
{
  const Build *build = find_build(name);
  if (build) current_build() = build;
  return build != nullptr;
}

std::vector<std::string> ssdem_batch_builds()
{
  std::vector<std::string> names;
  for (const Build &b : runnable_builds()) names.push_back(b.name);
  return names;
}

}    // namespace pkddem
