// pkddem: picks the build of the batched contact law (ssdem_batch.cpp) for this CPU.
#include "ssdem_batch.h"

#include <cstdlib>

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
void ssdem_batch_eval_x86_64_v4(PKDDEM_BATCH_ARGS);
void ssdem_batch_scan_x86_64_v4(PKDDEM_SCAN_ARGS);
#endif

namespace {
using BatchFn = void (*)(PKDDEM_BATCH_ARGS);
using ScanFn = void (*)(PKDDEM_SCAN_ARGS);

struct Build {
  const char *name;
  BatchFn eval;
  ScanFn scan;
};

// the builds this CPU runs, narrowest first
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
    if (v3) b.push_back({"x86-64-v3", &ssdem_batch_eval_x86_64_v3, &ssdem_batch_scan_x86_64_v3});
    if (v4) b.push_back({"x86-64-v4", &ssdem_batch_eval_x86_64_v4, &ssdem_batch_scan_x86_64_v4});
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

// the environment's PKDDEM_BATCH_BUILD if this CPU runs it, else the widest it runs
const Build *initial_build()
{
  const char *requested = std::getenv("PKDDEM_BATCH_BUILD");
  if (const Build *b = requested ? find_build(requested) : nullptr) return b;
  return &runnable_builds().back();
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
