// pkddem: the batched contact law, compiled once per instruction set, with and without gather
// instructions (PKDDEM_BATCH_ISA, PKDDEM_BATCH_GATHER: cmake/PkddemCore.cmake), and chosen at
// run time. Every build runs the same IEEE operations in the same order, with no fused
// multiply-adds: its results equal ssdem_contact's, bit for bit, on every CPU.
#include "ssdem_batch.h"

#include <cstring>
#include <type_traits>
#include <utility>

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include <immintrin.h>
#define PKDDEM_SCAN_AVX512 1
#elif defined(__AVX2__)
#include <immintrin.h>
#define PKDDEM_SCAN_AVX2 1
#endif

#ifndef PKDDEM_BATCH_ISA
#define PKDDEM_BATCH_ISA generic
#endif
#define PKDDEM_CAT_(a, b) a##b
#define PKDDEM_CAT(a, b) PKDDEM_CAT_(a, b)
#define PKDDEM_BATCH_EVAL PKDDEM_CAT(ssdem_batch_eval_, PKDDEM_BATCH_ISA)
#define PKDDEM_BATCH_SCAN PKDDEM_CAT(ssdem_batch_scan_, PKDDEM_BATCH_ISA)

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
static_assert(sizeof(SsdemParams) == SsdemParams::kSize * sizeof(double) &&
                  std::is_trivially_copyable_v<SsdemParams>,
              "SsdemParams must be its terms' doubles, in order");

// Where a lane's parameters come from: the table (a lane's type pair), or one set for the
// whole batch (a batch of one type pair: most scenes), which then costs no loads per lane.
struct TableParams {
  const double *table;
  const int *index;
  PKDDEM_HOT_INLINE SsdemParams operator()(int k) const
  {
    return SsdemLawTerms::load<SsdemParams>(table, SsdemParams::kSize * index[k]);
  }
};

struct UniformParams {
  SsdemParams c;
  PKDDEM_HOT_INLINE const SsdemParams &operator()(int) const { return c; }
};

// The block loop runs on whole vectors of the widest build: lanes past b.size, up to a multiple
// of kVectorLanes, repeat the last pair, and their results are not read (a scalar remainder
// loop of a few lanes costs as much as a few whole vectors).
constexpr int kVectorLanes = 8;
static_assert(SsdemBatch::kCapacity % kVectorLanes == 0, "the batch holds whole vectors");

int pad_to_vectors(SsdemBatch &b)
{
  const int lanes = (b.size + kVectorLanes - 1) / kVectorLanes * kVectorLanes;
  const int last = b.size - 1;
  for (int k = b.size; k < lanes; k++) b.copy_pair(last, k);
  return lanes;
}

template <class Law, bool Update, class Params>
void eval_lanes(SsdemBatch &b, int lanes, const SsdemSphereArrays &arrays, const Params params_of,
                const SsdemHistory *history, double dt)
{
  constexpr SsdemNeeds kNeeds = SsdemLawTerms::needs<Law>();
  constexpr bool kRates = kNeeds.predicted;
  constexpr bool kHistory = kNeeds.history;
  // a copy: its pointers then stay in registers, which the stores to b could not otherwise
  // be proven to leave alone
  const SsdemSphereArrays spheres = arrays;
  const double *slots = reinterpret_cast<const double *>(history);
#pragma GCC ivdep
  for (int k = 0; k < lanes; k++) {
    // the pair put in the law's order by swapping its two indices (not the spheres' values)
    const bool swap = b.second_is_p[k] != 0;
    const int ip = swap ? b.second[k] : b.first[k], in = swap ? b.first[k] : b.second[k];
    const SsdemSphere p = spheres.sphere<kRates>(ip), n = spheres.sphere<kRates>(in);
    const Vec3 rho_12 = lane(b.rho, k);
    const Vec3 rho = select(swap, -rho_12, rho_12);
    b.first[k] = ip;
    b.second[k] = in;
    b.second_is_p[k] = 0;
    set_lane(b.rho, k, rho);
    SsdemHistory h =
        kHistory ? SsdemHistory::unpack(slots, SsdemHistory::size * b.slot[k]) : SsdemHistory();
    SsdemFrame f = sphere_frame<Law>(p, n, rho, norm2(rho), h);
    if constexpr (kRates && kHistory) {
      // from start_masses: the masses are not read here, nor a root taken per lane
      h.sqrt_reduced_mass = b.sqrt_mu_in[k];
      f.reduced_mass = 0.0;    // (unused: the history has the root)
    }
    SsdemContact out;
    ssdem_law<Law>(params_of(k), f, h, dt, Update, out);
    if constexpr (kHistory) b.set_history(k, h);
    set_lane(b.force, k, out.force);
    set_lane(b.torque_first, k, out.torque_p);
    set_lane(b.torque_second, k, out.torque_n);
    b.overlap[k] = out.overlap;
    b.energy[k] = out.energy;
  }
}

// sqrt_mu_in: the history's root of the reduced mass, or that of a contact's first step. A
// scalar loop: vectorised, it would take the root for every lane, where only new contacts
// (a few) need one.
PKDDEM_SCALAR_LOOP void start_masses(SsdemBatch &b, int lanes, const SsdemSphereArrays &a,
                                     const SsdemHistory *history)
{
  for (int k = 0; k < lanes; k++) {
    const double stored = history[b.slot[k]].sqrt_reduced_mass;
    b.sqrt_mu_in[k] = stored != 0.0
        ? stored
        : std::sqrt(reduced_mass(a.mass[b.first[k]], a.mass[b.second[k]]));
  }
}

template <class Law, bool Update>
void eval_batch(SsdemBatch &b, const SsdemSphereArrays &spheres, const SsdemParams *params,
                const SsdemHistory *history, double dt)
{
  constexpr SsdemNeeds kNeeds = SsdemLawTerms::needs<Law>();
  if (b.size == 0) return;
  const int lanes = pad_to_vectors(b);
  if constexpr (kNeeds.predicted && kNeeds.history) start_masses(b, lanes, spheres, history);
  bool uniform = true;
  for (int k = 1; k < b.size; k++) uniform &= b.param[k] == b.param[0];
  // (a run's setup, Update = false, is rare: one loop serves every batch)
  if (Update && uniform)
    eval_lanes<Law, Update>(b, lanes, spheres, UniformParams{params[b.param[0]]}, history, dt);
  else
    eval_lanes<Law, Update>(b, lanes, spheres,
                            TableParams{reinterpret_cast<const double *>(params), b.param},
                            history, dt);
}

/* ----------------------------------------------------------------------
   the scan of the neighbor list: the distance of every pair, and the overlapping ones listed
------------------------------------------------------------------------- */

// One particle i's share of the scan (the values of i in locals).
template <class Id> struct ScanFirst {
  int i, first_entry, param_row;
  double x, y, z, radius;
  Id id;
};

template <class Id>
PKDDEM_HOT_INLINE ScanFirst<Id> scan_first(const SsdemNeighborList &list,
                                           const SsdemScanArrays &a, const Id *id, int ii)
{
  const int i = list.ilist[ii];
  return {i,
          a.first_entry ? a.first_entry[ii] : 0,
          a.type[i] * a.type_row,
          a.x[3 * i],
          a.x[3 * i + 1],
          a.x[3 * i + 2],
          a.radius[i],
          id[i]};
}

// A pair's first contact since the list was built: the next free slot, empty.
PKDDEM_HOT_INLINE void give_slot(const SsdemScanArrays &a, int entry)
{
  const int slot = (*a.slots_used)++;
  a.slot_of[entry] = slot;
  a.slots[slot] = SsdemHistory();
}

// For a vector scan's entries entry + k, k the set bits: the contacts that have ended (their
// slots emptied), and the first contacts (each the next free slot, in the list's order).
PKDDEM_HOT_INLINE void end_contacts(const SsdemScanArrays &a, int entry, unsigned ended)
{
  for (; ended; ended &= ended - 1)
    a.slots[a.slot_of[entry + __builtin_ctz(ended)]] = SsdemHistory();
}

PKDDEM_HOT_INLINE void start_contacts(const SsdemScanArrays &a, int entry, unsigned fresh)
{
  for (; fresh; fresh &= fresh - 1) give_slot(a, entry + __builtin_ctz(fresh));
}

// Hands the block's first kLanes pairs to the sink once it holds that many; the pairs listed
// past them (a vectorised scan lists several at once) then start the next block, so that every
// block but the last is whole vectors, with no padded lanes to evaluate. Returns the lanes in
// use.
PKDDEM_HOT_INLINE int hand_over_if_full(SsdemBatch &b, int lanes, SsdemBatchSink sink,
                                        void *context)
{
  if (lanes < SsdemBatch::kLanes) return lanes;
  b.size = SsdemBatch::kLanes;
  sink(context, b);
  const int carried = lanes - SsdemBatch::kLanes;
  for (int k = 0; k < carried; k++) b.copy_pair(SsdemBatch::kLanes + k, k);
  return carried;
}

// One pair at a time, without branching on which pairs touch (a branch mispredicted on a good
// share of them): every pair is written into the next lane, which only a contact keeps.
template <class Id, bool kOneType>
PKDDEM_HOT_INLINE int scan_scalar(const ScanFirst<Id> &p, const int *jlist, int jnum,
                                  const SsdemNeighborList &list, const SsdemScanArrays &a,
                                  const Id *id, SsdemBatch &b, int lanes, SsdemBatchSink sink,
                                  void *context)
{
  const bool history = a.first_entry != nullptr;
  for (int jj = 0; jj < jnum; jj++) {
    const int j = jlist[jj] & list.index_mask;
    const double delx = a.x[3 * j] - p.x;
    const double dely = a.x[3 * j + 1] - p.y;
    const double delz = a.x[3 * j + 2] - p.z;
    const double rsq = delx * delx + dely * dely + delz * delz;
    const double radsum = p.radius + a.radius[j];
    const bool touch = rsq < radsum * radsum;
    int slot = jj;
    if (history) {
      const int entry = p.first_entry + jj;
      if (a.touching[entry] & !touch) a.slots[a.slot_of[entry]] = SsdemHistory();    // ended
      a.touching[entry] = touch;
      if (touch & (a.slot_of[entry] < 0)) give_slot(a, entry);    // (rare: new contacts)
      slot = a.slot_of[entry];
    }
    const int param = kOneType ? a.one_param : p.param_row + a.type[j];
    b.set(lanes, Vec3(delx, dely, delz), p.i, j, id[j] < p.id, param, slot);
    lanes = hand_over_if_full(b, lanes + touch, sink, context);
  }
  return lanes;
}

#if PKDDEM_SCAN_AVX512
// Eight pairs at a time: the neighbors' positions (neighbor_positions) and radii read, the
// distances in one vector (the same operations, in the same order, as scan_scalar), the
// overlapping pairs compressed into the next lanes (whose arrays have room for eight more).
template <class Id>
PKDDEM_HOT_INLINE __mmask8 id_below(const Id *id, __m256i j, __mmask8 live, Id mine)
{
  if constexpr (sizeof(Id) == 4) {
    const __m256i ids = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), live, j,
                                                     reinterpret_cast<const int *>(id), 4);
    return _mm256_cmplt_epi32_mask(ids, _mm256_set1_epi32(static_cast<int>(mine)));
  } else {
    const __m512i ids = _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), live, j,
                                                    reinterpret_cast<const long long *>(id), 8);
    return _mm512_cmplt_epi64_mask(ids, _mm512_set1_epi64(static_cast<long long>(mine)));
  }
}

// The eight neighbors' positions x[3 j .. 3 j + 2], each of x, y, z in a vector: gathered, or
// (in the builds without gathers, for CPUs where they are slow) loaded a particle at a time and
// transposed.
struct Positions {
  __m512d x, y, z;
};

#pragma GCC diagnostic push
// (GCC 12's insert and unpack intrinsics start from an "undefined" vector it then warns of)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
PKDDEM_HOT_INLINE Positions neighbor_positions(const double *x, __m256i j, __mmask8 live)
{
  const __m256i j3 = _mm256_add_epi32(j, _mm256_add_epi32(j, j));
#if PKDDEM_BATCH_GATHER
  const __m512d zero = _mm512_setzero_pd();
  return {_mm512_mask_i32gather_pd(zero, live, j3, x, 8),
          _mm512_mask_i32gather_pd(zero, live, j3, x + 1, 8),
          _mm512_mask_i32gather_pd(zero, live, j3, x + 2, 8)};
#else
  (void) live;    // (the lanes past the list read particle 0: j is 0 there)
  alignas(32) int at[8];
  _mm256_store_si256(reinterpret_cast<__m256i *>(at), j3);
  // row k: (x, y, z, 0) of neighbor k (a masked load: nothing read past particle j)
  auto row = [&](int k) { return _mm256_maskz_loadu_pd(0x7, x + at[k]); };
  // pairs of rows k, k + 4 in the halves of a vector, then unpacked and permuted
  const __m512d a0 = _mm512_insertf64x4(_mm512_zextpd256_pd512(row(0)), row(4), 1);
  const __m512d a1 = _mm512_insertf64x4(_mm512_zextpd256_pd512(row(1)), row(5), 1);
  const __m512d a2 = _mm512_insertf64x4(_mm512_zextpd256_pd512(row(2)), row(6), 1);
  const __m512d a3 = _mm512_insertf64x4(_mm512_zextpd256_pd512(row(3)), row(7), 1);
  const __m512d xz01 = _mm512_unpacklo_pd(a0, a1), y01 = _mm512_unpackhi_pd(a0, a1);
  const __m512d xz23 = _mm512_unpacklo_pd(a2, a3), y23 = _mm512_unpackhi_pd(a2, a3);
  const __m512i low = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i high = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  return {_mm512_permutex2var_pd(xz01, low, xz23), _mm512_permutex2var_pd(y01, low, y23),
          _mm512_permutex2var_pd(xz01, high, xz23)};
#endif
}
#pragma GCC diagnostic pop

template <class Id, bool kOneType>
PKDDEM_HOT_INLINE int scan_avx512(const ScanFirst<Id> &p, const int *jlist, int jnum,
                                  const SsdemNeighborList &list, const SsdemScanArrays &a,
                                  const Id *id, SsdemBatch &b, int lanes, SsdemBatchSink sink,
                                  void *context)
{
  const bool history = a.first_entry != nullptr;
  const __m512d xi = _mm512_set1_pd(p.x), yi = _mm512_set1_pd(p.y), zi = _mm512_set1_pd(p.z);
  const __m512d radi = _mm512_set1_pd(p.radius);
  const __m256i index_mask = _mm256_set1_epi32(list.index_mask);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (int jj = 0; jj < jnum; jj += 8) {
    const __mmask8 live = static_cast<__mmask8>(jnum - jj >= 8 ? 0xff : (1u << (jnum - jj)) - 1);
    const __m256i j = _mm256_and_si256(_mm256_maskz_loadu_epi32(live, jlist + jj), index_mask);
    const Positions xj = neighbor_positions(a.x, j, live);
    const __m512d zero = _mm512_setzero_pd();
    const __m512d delx = _mm512_sub_pd(xj.x, xi);
    const __m512d dely = _mm512_sub_pd(xj.y, yi);
    const __m512d delz = _mm512_sub_pd(xj.z, zi);
    const __m512d rsq = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(delx, delx), _mm512_mul_pd(dely, dely)),
        _mm512_mul_pd(delz, delz));
    const __m512d radsum =
        _mm512_add_pd(radi, _mm512_mask_i32gather_pd(zero, live, j, a.radius, 8));
    const __mmask8 touch =
        _mm512_mask_cmp_pd_mask(live, rsq, _mm512_mul_pd(radsum, radsum), _CMP_LT_OQ);
    __m256i slots = _mm256_add_epi32(iota, _mm256_set1_epi32(jj));
    if (history) {
      const int entry = p.first_entry + jj;
      unsigned char *flags = a.touching + entry;
      const __m128i was = _mm_maskz_loadu_epi8(live, flags);
      end_contacts(a, entry, _mm_test_epi8_mask(was, was) & live & ~touch);
      _mm_mask_storeu_epi8(flags, live, _mm_maskz_mov_epi8(touch, _mm_set1_epi8(1)));
      slots = _mm256_maskz_loadu_epi32(live, a.slot_of + entry);
      const unsigned fresh = _mm256_mask_cmplt_epi32_mask(touch, slots, _mm256_setzero_si256());
      if (fresh) {    // (rare: new contacts)
        start_contacts(a, entry, fresh);
        slots = _mm256_maskz_loadu_epi32(live, a.slot_of + entry);
      }
    }
    const __m256i second_p =
        _mm256_maskz_mov_epi32(id_below(id, j, live, p.id), _mm256_set1_epi32(1));
    _mm512_storeu_pd(&b.rho[0][lanes], _mm512_maskz_compress_pd(touch, delx));
    _mm512_storeu_pd(&b.rho[1][lanes], _mm512_maskz_compress_pd(touch, dely));
    _mm512_storeu_pd(&b.rho[2][lanes], _mm512_maskz_compress_pd(touch, delz));
    auto store = [&](int *to, __m256i values) {
      _mm256_storeu_si256(reinterpret_cast<__m256i *>(to),
                          _mm256_maskz_compress_epi32(touch, values));
    };
    _mm256_storeu_si256(reinterpret_cast<__m256i *>(&b.first[lanes]), _mm256_set1_epi32(p.i));
    store(&b.second[lanes], j);
    store(&b.second_is_p[lanes], second_p);
    if constexpr (kOneType) {
      _mm256_storeu_si256(reinterpret_cast<__m256i *>(&b.param[lanes]),
                          _mm256_set1_epi32(a.one_param));
    } else {
      const __m256i types =
          _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), live, j, a.type, 4);
      store(&b.param[lanes], _mm256_add_epi32(types, _mm256_set1_epi32(p.param_row)));
    }
    store(&b.slot[lanes], slots);
    lanes = hand_over_if_full(b, lanes + __builtin_popcount(touch), sink, context);
  }
  return lanes;
}
#endif

#if PKDDEM_SCAN_AVX2
// Four pairs at a time, as scan_avx512 does eight: AVX2 has no compress instruction, so a
// table of permutations, one per pattern of overlapping lanes, moves those lanes to the front.
static_assert(kSsdemScanEntryGroup % 4 == 0, "the scan reads four entries' flags at once");
struct CompressTable {
  int doubles[16][8];    // for 64-bit values: the 32-bit halves of the kept lanes, in order
  int ints[16][8];       // for 32-bit values in the low 4 lanes: the kept lanes, in order
  unsigned bytes[16];    // a 1 byte in each kept lane (the touching flags of four entries)
  constexpr CompressTable() : doubles(), ints(), bytes()
  {
    for (int m = 0; m < 16; m++) {
      int kept = 0;
      for (int l = 0; l < 4; l++) {
        if (!(m >> l & 1)) continue;
        doubles[m][2 * kept] = 2 * l;
        doubles[m][2 * kept + 1] = 2 * l + 1;
        ints[m][kept++] = l;
        bytes[m] |= 1u << (8 * l);
      }
    }
  }
};
constexpr CompressTable kCompress{};

PKDDEM_HOT_INLINE __m256d compress(__m256d v, __m256i doubles)
{
  return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), doubles));
}

PKDDEM_HOT_INLINE __m128i compress(__m128i v, __m256i ints)
{
  return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(v), ints));
}

// 1 in each lane k whose neighbor at[k] has an ID below mine (else 0): one comparison of four
// IDs, 32 or 64 bits wide.
template <class Id>
PKDDEM_HOT_INLINE __m128i id_below(const Id *id, const int (&at)[4], Id mine)
{
  if constexpr (sizeof(Id) == 4) {
    const __m128i ids = _mm_setr_epi32(id[at[0]], id[at[1]], id[at[2]], id[at[3]]);
    return _mm_srli_epi32(_mm_cmplt_epi32(ids, _mm_set1_epi32(static_cast<int>(mine))), 31);
  } else {
    const __m256i ids = _mm256_setr_epi64x(id[at[0]], id[at[1]], id[at[2]], id[at[3]]);
    const __m256i mine4 = _mm256_set1_epi64x(static_cast<long long>(mine));
    // (the low halves of the four 64-bit results)
    const __m256i low = _mm256_permutevar8x32_epi32(_mm256_cmpgt_epi64(mine4, ids),
                                                    _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6));
    return _mm_srli_epi32(_mm256_castsi256_si128(low), 31);
  }
}

template <class Id, bool kOneType>
PKDDEM_HOT_INLINE int scan_avx2(const ScanFirst<Id> &p, const int *jlist, int jnum,
                                const SsdemNeighborList &list, const SsdemScanArrays &a,
                                const Id *id, SsdemBatch &b, int lanes, SsdemBatchSink sink,
                                void *context)
{
  const bool history = a.first_entry != nullptr;
  const __m256d xi = _mm256_set1_pd(p.x), yi = _mm256_set1_pd(p.y), zi = _mm256_set1_pd(p.z);
  const __m256d radi = _mm256_set1_pd(p.radius);
  const __m128i index_mask = _mm_set1_epi32(list.index_mask);
  const __m128i iota = _mm_setr_epi32(0, 1, 2, 3);
  for (int jj = 0; jj < jnum; jj += 4) {
    const int live_count = jnum - jj < 4 ? jnum - jj : 4;
    const unsigned live = (1u << live_count) - 1;
    const __m128i live_lanes = _mm_cmplt_epi32(iota, _mm_set1_epi32(live_count));
    // (the lanes past the list read particle 0: j is 0 there)
    const __m128i j = _mm_and_si128(_mm_maskload_epi32(jlist + jj, live_lanes), index_mask);
    alignas(16) int at[4];
    _mm_store_si128(reinterpret_cast<__m128i *>(at), j);
#if PKDDEM_BATCH_GATHER
    // (from zeros, under an all-lanes mask: the plain gather starts from an "undefined"
    // vector GCC 12 warns of)
    const __m256d zero = _mm256_setzero_pd();
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    const __m128i j3 = _mm_add_epi32(j, _mm_add_epi32(j, j));
    const __m256d xj = _mm256_mask_i32gather_pd(zero, a.x, j3, all, 8);
    const __m256d yj = _mm256_mask_i32gather_pd(zero, a.x + 1, j3, all, 8);
    const __m256d zj = _mm256_mask_i32gather_pd(zero, a.x + 2, j3, all, 8);
    const __m256d radj = _mm256_mask_i32gather_pd(zero, a.radius, j, all, 8);
#else
    // rows (x, y, z, 0) of the four neighbors (masked: nothing read past particle j),
    // transposed
    const __m256i xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
    const __m256d r0 = _mm256_maskload_pd(a.x + 3 * at[0], xyz);
    const __m256d r1 = _mm256_maskload_pd(a.x + 3 * at[1], xyz);
    const __m256d r2 = _mm256_maskload_pd(a.x + 3 * at[2], xyz);
    const __m256d r3 = _mm256_maskload_pd(a.x + 3 * at[3], xyz);
    const __m256d xz01 = _mm256_unpacklo_pd(r0, r1), y01 = _mm256_unpackhi_pd(r0, r1);
    const __m256d xz23 = _mm256_unpacklo_pd(r2, r3), y23 = _mm256_unpackhi_pd(r2, r3);
    const __m256d xj = _mm256_permute2f128_pd(xz01, xz23, 0x20);
    const __m256d yj = _mm256_permute2f128_pd(y01, y23, 0x20);
    const __m256d zj = _mm256_permute2f128_pd(xz01, xz23, 0x31);
    const __m256d radj =
        _mm256_setr_pd(a.radius[at[0]], a.radius[at[1]], a.radius[at[2]], a.radius[at[3]]);
#endif
    const __m256d delx = _mm256_sub_pd(xj, xi);
    const __m256d dely = _mm256_sub_pd(yj, yi);
    const __m256d delz = _mm256_sub_pd(zj, zi);
    const __m256d rsq = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(delx, delx), _mm256_mul_pd(dely, dely)),
        _mm256_mul_pd(delz, delz));
    const __m256d radsum = _mm256_add_pd(radi, radj);
    const unsigned touch = static_cast<unsigned>(_mm256_movemask_pd(
                               _mm256_cmp_pd(rsq, _mm256_mul_pd(radsum, radsum), _CMP_LT_OQ))) &
        live;
    __m128i slots = _mm_add_epi32(iota, _mm_set1_epi32(jj));
    if (history) {
      const int entry = p.first_entry + jj;
      unsigned char *flags = a.touching + entry;
      // four flags at once (past the list's end, entries of i's group: 0, and kept so)
      unsigned four;
      std::memcpy(&four, flags, 4);
      const unsigned was = ~static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(
                               _mm_cvtsi32_si128(static_cast<int>(four)), _mm_setzero_si128()))) &
          live;
      four = kCompress.bytes[touch];
      std::memcpy(flags, &four, 4);
      end_contacts(a, entry, was & ~touch);
      slots = _mm_maskload_epi32(a.slot_of + entry, live_lanes);
      const unsigned fresh = touch &
          static_cast<unsigned>(_mm_movemask_ps(
              _mm_castsi128_ps(_mm_cmplt_epi32(slots, _mm_setzero_si128()))));
      if (fresh) {    // (rare: new contacts)
        start_contacts(a, entry, fresh);
        slots = _mm_maskload_epi32(a.slot_of + entry, live_lanes);
      }
    }
    const __m128i second_p = id_below(id, at, p.id);
    const __m256i doubles = _mm256_loadu_si256(
        reinterpret_cast<const __m256i *>(kCompress.doubles[touch]));
    const __m256i ints =
        _mm256_loadu_si256(reinterpret_cast<const __m256i *>(kCompress.ints[touch]));
    _mm256_storeu_pd(&b.rho[0][lanes], compress(delx, doubles));
    _mm256_storeu_pd(&b.rho[1][lanes], compress(dely, doubles));
    _mm256_storeu_pd(&b.rho[2][lanes], compress(delz, doubles));
    auto store = [&](int *to, __m128i values) {
      _mm_storeu_si128(reinterpret_cast<__m128i *>(to), compress(values, ints));
    };
    _mm_storeu_si128(reinterpret_cast<__m128i *>(&b.first[lanes]), _mm_set1_epi32(p.i));
    store(&b.second[lanes], j);
    store(&b.second_is_p[lanes], second_p);
    if constexpr (kOneType) {
      _mm_storeu_si128(reinterpret_cast<__m128i *>(&b.param[lanes]), _mm_set1_epi32(a.one_param));
    } else {
      const __m128i types =
          _mm_setr_epi32(a.type[at[0]], a.type[at[1]], a.type[at[2]], a.type[at[3]]);
      store(&b.param[lanes], _mm_add_epi32(types, _mm_set1_epi32(p.param_row)));
    }
    store(&b.slot[lanes], slots);
    lanes = hand_over_if_full(b, lanes + __builtin_popcount(touch), sink, context);
  }
  return lanes;
}
#endif

// kOneType: every pair has the parameters a.one_param (no types read per pair).
template <class Id, bool kOneType>
void scan_list(const SsdemNeighborList &list_in, const SsdemScanArrays &arrays, const Id *id,
               SsdemBatch &b, SsdemBatchSink sink, void *context)
{
  // copies: their pointers then stay in registers, where the stores of the touching flags
  // (chars, which may alias anything) and the sink's calls would otherwise make the loop
  // read them again
  const SsdemNeighborList list = list_in;
  const SsdemScanArrays a = arrays;
  int lanes = 0;    // b.size, in a register: the stores into b could alias it
  for (int ii = 0; ii < list.inum; ii++) {
    const ScanFirst<Id> p = scan_first(list, a, id, ii);
    const int *jlist = list.firstneigh[p.i];
    const int jnum = list.numneigh[p.i];
#if PKDDEM_SCAN_AVX512
    lanes = scan_avx512<Id, kOneType>(p, jlist, jnum, list, a, id, b, lanes, sink, context);
#elif PKDDEM_SCAN_AVX2
    lanes = scan_avx2<Id, kOneType>(p, jlist, jnum, list, a, id, b, lanes, sink, context);
#else
    lanes = scan_scalar<Id, kOneType>(p, jlist, jnum, list, a, id, b, lanes, sink, context);
#endif
  }
  b.size = lanes;
  if (lanes > 0) sink(context, b);
  b.size = 0;
}

}    // namespace

void PKDDEM_BATCH_SCAN(const SsdemNeighborList &list, const SsdemScanArrays &arrays,
                       SsdemBatch &batch, SsdemBatchSink sink, void *context)
{
  ssdem_dispatch<2>(arrays.one_param >= 0, [&](auto one_type) {
    constexpr bool kOneType = decltype(one_type)::value;
    if (arrays.id64)
      scan_list<std::int64_t, kOneType>(list, arrays, arrays.id64, batch, sink, context);
    else
      scan_list<std::int32_t, kOneType>(list, arrays, arrays.id32, batch, sink, context);
  });
}

void PKDDEM_BATCH_EVAL(const SsdemTerms &terms, SsdemBatch &batch,
                       const SsdemSphereArrays &spheres, const SsdemParams *params,
                       const SsdemHistory *history, double dt, bool update_history)
{
  constexpr int kVariants = SsdemTerms::kVariants;
  ssdem_dispatch<2 * kVariants>(terms.index() + (update_history ? kVariants : 0), [&](auto i) {
    constexpr int index = decltype(i)::value;
    using Law = SsdemLawOf<index % kVariants>;
    eval_batch<Law, (index >= kVariants)>(batch, spheres, params, history, dt);
  });
}

}    // namespace pkddem
