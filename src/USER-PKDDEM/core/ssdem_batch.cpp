// pkddem: the batched contact law, compiled once per instruction set (PKDDEM_BATCH_ISA, see
// cmake/PkddemCore.cmake) and chosen at run time. Every build runs the same IEEE operations in
// the same order, with no fused multiply-adds: its results equal ssdem_contact's, bit for bit,
// on every CPU.
#include "ssdem_batch.h"

#include <array>
#include <type_traits>
#include <utility>

#ifndef PKDDEM_BATCH_ISA
#define PKDDEM_BATCH_ISA generic
#endif
#define PKDDEM_CAT_(a, b) a##b
#define PKDDEM_CAT(a, b) PKDDEM_CAT_(a, b)
#define PKDDEM_BATCH_EVAL PKDDEM_CAT(ssdem_batch_eval_, PKDDEM_BATCH_ISA)

#if defined(__GNUC__) && !defined(__clang__)
#define PKDDEM_SCALAR_LOOP __attribute__((optimize("no-tree-vectorize")))
#else
#define PKDDEM_SCALAR_LOOP
#endif

namespace pkddem {

namespace {

// The history slots and the parameter table read as flat arrays of doubles, by index: the
// form the vectoriser turns into gathers (it makes none for members of an indexed struct).
static_assert(sizeof(SsdemHistory) == SsdemHistory::size * sizeof(double) &&
                  std::is_standard_layout_v<SsdemHistory>,
              "SsdemHistory must be its doubles, in order");
constexpr int kParamsSize = 9;
static_assert(sizeof(SsdemParams) == kParamsSize * sizeof(double) &&
                  std::is_standard_layout_v<SsdemParams>,
              "SsdemParams must be its doubles, in order");

PKDDEM_HOT_INLINE SsdemParams params_at(const double *table, int index)
{
  const int o = kParamsSize * index;
  SsdemParams c;
  c.kn = table[o];
  c.kt = table[o + 1];
  c.cn_factor = table[o + 2];
  c.ct_factor = table[o + 3];
  c.tau_factor = table[o + 4];
  c.kt_inv = table[o + 5];
  c.mus = table[o + 6];
  c.mur = table[o + 7];
  c.mut = table[o + 8];
  return c;
}

// Where a lane's parameters come from: the table (a lane's type pair), or one set for the
// whole batch (a batch of one type pair: most scenes), which then costs no loads per lane.
struct TableParams {
  const double *table;
  const int *index;
  PKDDEM_HOT_INLINE SsdemParams operator()(int k) const { return params_at(table, index[k]); }
};

struct UniformParams {
  SsdemParams c;
  PKDDEM_HOT_INLINE const SsdemParams &operator()(int) const { return c; }
};

template <bool D, bool F, bool R, bool T, bool Update, class Params>
void eval_lanes(SsdemBatch &b, const SsdemSphereArrays &arrays, const Params params_of,
                const SsdemHistory *history, double dt)
{
  constexpr bool kRates = D || R || T;
  constexpr bool kHistory = F || R || T;
  const int size = b.size;
  // a copy: its pointers then stay in registers, which the stores to b could not otherwise
  // be proven to leave alone
  const SsdemSphereArrays spheres = arrays;
  const double *slots = reinterpret_cast<const double *>(history);
#pragma GCC ivdep
  for (int k = 0; k < size; k++) {
    const bool swap = b.second_is_p[k] != 0;
    const SsdemSphere s1 = spheres.sphere<kRates>(b.first[k]);
    const SsdemSphere s2 = spheres.sphere<kRates>(b.second[k]);
    const SsdemSphere p = select(swap, s2, s1), n = select(swap, s1, s2);
    const Vec3 rho_12 = lane(b.rho, k);
    const Vec3 rho = select(swap, -rho_12, rho_12);
    SsdemHistory h =
        kHistory ? SsdemHistory::unpack(slots, SsdemHistory::size * b.slot[k]) : SsdemHistory();
    SsdemFrame f = sphere_frame<D, F, R, T>(p, n, rho, norm2(rho), h);
    if constexpr (kRates && kHistory) {
      // from start_masses: the masses are not read here, nor a root taken per lane
      h.sqrt_reduced_mass = b.sqrt_mu_in[k];
      f.reduced_mass = 0.0;    // (unused: the history has the root)
    }
    SsdemContact out;
    ssdem_law<D, F, R, T>(params_of(k), f, h, dt, Update, out);
    if constexpr (kHistory) b.set_history(k, h);
    set_lane(b.force, k, select(swap, -out.force, out.force));
    set_lane(b.torque_first, k, select(swap, out.torque_n, out.torque_p));
    set_lane(b.torque_second, k, select(swap, out.torque_p, out.torque_n));
    b.overlap[k] = out.overlap;
    b.energy[k] = out.energy;
  }
}

// sqrt_mu_in: the history's root of the reduced mass, or that of a contact's first step. A
// scalar loop: vectorised, it would take the root for every lane, where only new contacts
// (a few) need one.
PKDDEM_SCALAR_LOOP void start_masses(SsdemBatch &b, const SsdemSphereArrays &a,
                                     const SsdemHistory *history)
{
  for (int k = 0; k < b.size; k++) {
    const double stored = history[b.slot[k]].sqrt_reduced_mass;
    b.sqrt_mu_in[k] = stored != 0.0
        ? stored
        : std::sqrt(reduced_mass(a.mass[b.first[k]], a.mass[b.second[k]]));
  }
}

template <bool D, bool F, bool R, bool T, bool Update>
void eval_batch(SsdemBatch &b, const SsdemSphereArrays &spheres, const SsdemParams *params,
                const SsdemHistory *history, double dt)
{
  if constexpr ((D || R || T) && (F || R || T)) start_masses(b, spheres, history);
  bool uniform = true;
  for (int k = 1; k < b.size; k++) uniform &= b.param[k] == b.param[0];
  // (a run's setup, Update = false, is rare: one loop serves every batch)
  if (Update && uniform)
    eval_lanes<D, F, R, T, Update>(b, spheres, UniformParams{params[b.param[0]]}, history, dt);
  else
    eval_lanes<D, F, R, T, Update>(
        b, spheres, TableParams{reinterpret_cast<const double *>(params), b.param}, history, dt);
}

using EvalFn = void (*)(SsdemBatch &, const SsdemSphereArrays &, const SsdemParams *,
                        const SsdemHistory *, double);

template <int I> constexpr EvalFn variant()
{
  constexpr bool D = I & 1, F = I & 2, R = I & 4, T = I & 8, Update = I & 16;
  return &eval_batch<D, F, R, T, Update>;
}

template <int... I> constexpr std::array<EvalFn, 32> table(std::integer_sequence<int, I...>)
{
  return {variant<I>()...};
}

constexpr std::array<EvalFn, 32> kVariants = table(std::make_integer_sequence<int, 32>{});

}    // namespace

void PKDDEM_BATCH_EVAL(const SsdemTerms &terms, SsdemBatch &batch,
                       const SsdemSphereArrays &spheres, const SsdemParams *params,
                       const SsdemHistory *history, double dt, bool update_history)
{
  kVariants[terms.index() | (update_history ? 16 : 0)](batch, spheres, params, history, dt);
}

}    // namespace pkddem
