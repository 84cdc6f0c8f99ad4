// pkddem: the contact histories of a neighbor list, one slot per contact, as the scan of the
// list (ssdem_batch_scan) reads and fills them, and their exchange with the per-particle store
// (ContactHistoryStore) that travels with the particles. Engine-free: the engine hands over
// its half neighbor list and the particles' IDs.
#ifndef PKDDEM_CORE_SSDEM_CONTACT_SLOTS_H
#define PKDDEM_CORE_SSDEM_CONTACT_SLOTS_H

#include "contact_history_store.h"
#include "ssdem_batch.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pkddem {

// Per neighbor-list entry (first_entry[ii] + jj): whether the pair touched at the last
// evaluation, and its slot: the list's contacts hold the first slots, in list order, and those
// that form later take the next ones (SsdemScanArrays).
class SsdemContactSlots {
 public:
  // Fills the slots of `list` from `store`: a pair's history is the one its owned particle
  // holds for the other's ID. id64 or id32: the particles' IDs (one of them non-null).
  void load(const SsdemNeighborList &list, int nlocal, const std::int64_t *id64,
            const std::int32_t *id32, const ContactHistoryStore &store);
  // Writes the contacts back into `store` (each particle's entries cleared first, for
  // particles below `cleared`): to the list's particle, and to its partner where
  // partner_too(j) holds (owned, or any with a newton list).
  template <class PartnerToo>
  void save(const SsdemNeighborList &list, int cleared, const std::int64_t *id64,
            const std::int32_t *id32, ContactHistoryStore &store, PartnerToo partner_too) const
  {
    for (int i = 0; i < cleared; i++) store.clear(i);
    double values[SsdemHistory::size];
    for (int ii = 0; ii < list.inum; ii++) {
      const int i = list.ilist[ii];
      const int *jlist = list.firstneigh[i];
      for (int jj = 0; jj < list.numneigh[i]; jj++) {
        const int entry = first_entry_[ii] + jj;
        if (!touching_[entry]) continue;
        const SsdemHistory &h = slots_[slot_of_[entry]];
        if (!h.in_contact()) continue;
        const int j = jlist[jj] & list.index_mask;
        h.pack(values);
        store.add(i, id_of(id64, id32, j), values);
        if (partner_too(j)) store.add(j, id_of(id64, id32, i), values);
      }
    }
  }
  // The slot of the pair i, j (either order), or nullptr.
  const SsdemHistory *find(const SsdemNeighborList &list, int i, int j) const;
  // What the scan reads and fills.
  void feed(SsdemScanArrays &arrays);
  SsdemHistory *slots() { return slots_.data(); }
  const SsdemHistory *slots() const { return slots_.data(); }
  std::size_t memory_bytes() const;

 private:
  static std::int64_t id_of(const std::int64_t *id64, const std::int32_t *id32, int i)
  {
    return id64 ? id64[i] : id32[i];
  }
  std::vector<SsdemHistory> slots_;    // room for one per pair of the list
  int slots_used_ = 0;
  std::vector<unsigned char> touching_;
  std::vector<int> slot_of_;          // per entry, or -1
  std::vector<int> first_entry_;      // per ilist position, size inum + 1
  std::vector<int> ilist_of_;         // per owned particle: its ilist position, or -1
};

}    // namespace pkddem

#endif
