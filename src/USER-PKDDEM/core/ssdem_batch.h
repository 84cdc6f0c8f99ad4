// pkddem: the contact law of ssdem_contact.h on a block of sphere pairs at once. The engine
// lists the pairs that overlap in an SsdemBatch; one call evaluates them all in one
// vectorisable loop, reading each sphere's state from the engine's own per-particle arrays
// (SsdemSphereArrays) and each contact's history from the engine's slots; the engine then
// adds the results to its particles. The arithmetic runs on as many pairs at a time as the
// CPU's vector unit holds, and the pairs are listed without copying the spheres.
// A pair enters as (first, second) in the engine's order, with a flag saying which is the
// law's "p" (the one whose frame keeps the history): the vector loop swaps the pair's two
// indices where second is p, so that listing pairs takes no data-dependent branch, and leaves
// the pair in the law's order (first = p), to which its results refer.
#ifndef PKDDEM_CORE_SSDEM_BATCH_H
#define PKDDEM_CORE_SSDEM_BATCH_H

#include "ssdem_contact.h"

#include <cstdint>
#include <string>
#include <vector>

namespace pkddem {

// A block is evaluated once it holds kSsdemBatchLanes pairs; its arrays have room for one
// more vector of pairs, as many as a vectorised scan of the neighbor list lists at once.
constexpr int kSsdemBatchLanes = 32;
constexpr int kSsdemBatchCapacity = kSsdemBatchLanes + 8;

inline Vec3 lane(const double (&a)[3][kSsdemBatchCapacity], int k)
{
  return {a[0][k], a[1][k], a[2][k]};
}

inline void set_lane(double (&a)[3][kSsdemBatchCapacity], int k, const Vec3 &v)
{
  a[0][k] = v.x;
  a[1][k] = v.y;
  a[2][k] = v.z;
}

// The engine's per-particle arrays, flat: particle i's velocity is v[3 * i + 0..2].
// Variants with rates (damping, rolling, twisting) also read the velocities at the end of the
// last step, v_end, from which they predict the velocities at the force's time,
// 2 v - v_end (S12; v is the drift velocity, half a step before).
struct SsdemSphereArrays {
  const double *v = nullptr, *omega = nullptr;
  const double *v_end = nullptr, *omega_end = nullptr;
  const double *radius = nullptr, *mass = nullptr;

  // (indexed, not through a pointer to particle i: the form the vectoriser turns into gathers)
  template <bool Rates> SsdemSphere sphere(int i) const
  {
    const int iv = 3 * i;
    SsdemSphere s;
    s.x = Vec3();
    s.v = {v[iv], v[iv + 1], v[iv + 2]};
    s.omega = {omega[iv], omega[iv + 1], omega[iv + 2]};
    if constexpr (Rates) {
      s.v_pred = 2.0 * s.v - Vec3(v_end[iv], v_end[iv + 1], v_end[iv + 2]);
      s.omega_pred = 2.0 * s.omega - Vec3(omega_end[iv], omega_end[iv + 1], omega_end[iv + 2]);
    } else {
      s.v_pred = s.v;
      s.omega_pred = s.omega;
    }
    s.radius = radius[i];
    s.mass = mass[i];
    return s;
  }
};

struct SsdemBatch {
  static constexpr int kLanes = kSsdemBatchLanes;
  static constexpr int kCapacity = kSsdemBatchCapacity;
  int size = 0;

  // in: x_second - x_first, the two particles' indices, 1 where second is p (else 0), the
  // type pair's index into the parameter table, the contact's history slot
  alignas(64) double rho[3][kCapacity];
  alignas(64) int first[kCapacity], second[kCapacity];
  alignas(64) int second_is_p[kCapacity];
  alignas(64) int param[kCapacity], slot[kCapacity];
  // (made by ssdem_batch_eval) the pair's sqrt(reduced mass): the history's, or for a new
  // contact the one it starts with
  alignas(64) double sqrt_mu_in[kCapacity];
  // out: the pair in the law's order (first = p, second = n, rho = x_n - x_p, second_is_p = 0),
  // the history advanced (variants with history: lane k's values, packed, are
  // history_lanes[0 .. SsdemHistory::size)[k]), the force on first = p (on second: -force),
  // the torques, the overlap and the elastic energy
  alignas(64) double history_lanes[SsdemHistory::size][kCapacity];
  alignas(64) double force[3][kCapacity], torque_first[3][kCapacity], torque_second[3][kCapacity];
  alignas(64) double overlap[kCapacity], energy[kCapacity];

  bool full() const { return size >= kLanes; }
  // Writes a pair into lane k (k < kCapacity), which counts once size is past it.
  void set(int k, const Vec3 &rho_12, int i1, int i2, bool second_p, int param_index,
           int history_slot)
  {
    set_lane(rho, k, rho_12);
    first[k] = i1;
    second[k] = i2;
    second_is_p[k] = second_p ? 1 : 0;
    param[k] = param_index;
    slot[k] = history_slot;
  }
  // Copies lane `from`'s pair (its inputs) into lane `to`.
  void copy_pair(int from, int to)
  {
    set(to, lane(rho, from), first[from], second[from], second_is_p[from] != 0, param[from],
        slot[from]);
  }
  // Appends a pair; returns its lane.
  int add(const Vec3 &rho_12, int i1, int i2, bool second_p, int param_index, int history_slot)
  {
    set(size, rho_12, i1, i2, second_p, param_index, history_slot);
    return size++;
  }
  void set_history(int k, const SsdemHistory &h)
  {
    h.write([this, k](int i) PKDDEM_HOT_LAMBDA -> double & { return history_lanes[i][k]; });
  }
  SsdemHistory history(int k) const
  {
    SsdemHistory h;
    h.read([this, k](int i) PKDDEM_HOT_LAMBDA -> const double & { return history_lanes[i][k]; });
    return h;
  }
  Vec3 force_on_first(int k) const { return lane(force, k); }
  Vec3 torque_on_first(int k) const { return lane(torque_first, k); }
  Vec3 torque_on_second(int k) const { return lane(torque_second, k); }
};

// Evaluates every lane of the batch, with the terms chosen at run time and the widest vector
// instructions this CPU has. params: the table that param[] indexes; history: the slots that
// slot[] indexes (read only: the advanced history is written to the batch; unused without
// history terms).
void ssdem_batch_eval(const SsdemTerms &terms, SsdemBatch &batch, const SsdemSphereArrays &spheres,
                      const SsdemParams *params, const SsdemHistory *history, double dt,
                      bool update_history);

// The engine's half neighbor list, flat (LAMMPS's layout): the neighbors of particle
// ilist[ii] are firstneigh[ilist[ii]][0 .. numneigh[ilist[ii]]), each a particle index in the
// bits of index_mask.
struct SsdemNeighborList {
  int inum = 0;
  const int *ilist = nullptr;
  const int *numneigh = nullptr;
  int *const *firstneigh = nullptr;
  int index_mask = ~0;
};

// What the scan of a neighbor list reads of each particle (flat arrays: x has 3 values per
// particle), and the contacts' history. The jj-th neighbor of ilist[ii] is the list's entry
// first_entry[ii] + jj; touching[entry] is 1 while the pair is in contact, and slot_of[entry]
// is the slot in `slots` its history has had since the pair first touched (-1: none yet). A
// pair that touches for the first time since the list was built gets the slot *slots_used,
// emptied, and *slots_used grows by one: the slots hold the contacts only, in the order they
// formed (the engine gives each list's old contacts theirs in list order), and need room for
// one per pair of the list. Without history (first_entry null) a pair's slot is its jj.
// Each first_entry[ii] is a multiple of kSsdemScanEntryGroup, and the entries from ii's last
// one up to the next multiple are ii's too, with touching 0 and slot_of -1 (the scan keeps
// them so): a vector scan then reads and writes a group's flags at once, at a list's end too.
constexpr int kSsdemScanEntryGroup = 4;
// The entries of a particle with `neighbors` neighbors in the list: whole groups.
constexpr int ssdem_scan_entries(int neighbors)
{
  return (neighbors + kSsdemScanEntryGroup - 1) / kSsdemScanEntryGroup * kSsdemScanEntryGroup;
}
struct SsdemScanArrays {
  const double *x = nullptr;
  const double *radius = nullptr;
  const int *type = nullptr;
  int type_row = 0;    // a pair's parameter index: type[i] * type_row + type[j]
  // >= 0 where every particle has one type: that pair's index (type is then not read per pair)
  int one_param = -1;
  // the particles' IDs, in one of two widths: the lower ID of a pair is the law's p
  const std::int32_t *id32 = nullptr;
  const std::int64_t *id64 = nullptr;
  const int *first_entry = nullptr;
  unsigned char *touching = nullptr;
  int *slot_of = nullptr;
  SsdemHistory *slots = nullptr;
  int *slots_used = nullptr;
};

// Receives a block of pairs to evaluate and add to the particles; it leaves the block as it is
// (the scan empties it).
using SsdemBatchSink = void (*)(void *context, SsdemBatch &batch);

// Lists the list's overlapping pairs in batch, in the list's order (first: ilist[ii]), and
// hands the batch to sink with kLanes pairs each time it holds that many (the pairs listed
// past them start the next block), and at the end with the rest, if any. A contact that has ended since the last scan gets its history slot cleared.
void ssdem_batch_scan(const SsdemNeighborList &list, const SsdemScanArrays &arrays,
                      SsdemBatch &batch, SsdemBatchSink sink, void *context);

// The builds of the batched law and scan this CPU runs, narrowest first ("generic",
// "x86-64-v3", "x86-64-v4"; all give the same results), the one ssdem_batch_eval and
// ssdem_batch_scan run (the widest, or the environment's PKDDEM_BATCH_BUILD), and a switch
// to another (false: not one this CPU runs).
std::vector<std::string> ssdem_batch_builds();
const char *ssdem_batch_build();
bool use_ssdem_batch_build(const std::string &name);

}    // namespace pkddem

#endif
