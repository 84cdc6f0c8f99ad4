#include "ssdem_contact_slots.h"

#include <utility>

namespace pkddem {

void SsdemContactSlots::load(const SsdemNeighborList &list, int nlocal, const std::int64_t *id64,
                             const std::int32_t *id32, const ContactHistoryStore &store)
{
  const int inum = list.inum;
  first_entry_.resize(inum + 1);
  ilist_of_.assign(nlocal, -1);
  first_entry_[0] = 0;
  int pairs = 0;
  for (int ii = 0; ii < inum; ii++) {
    const int numneigh = list.numneigh[list.ilist[ii]];
    pairs += numneigh;
    first_entry_[ii + 1] = first_entry_[ii] + ssdem_scan_entries(numneigh);
    ilist_of_[list.ilist[ii]] = ii;
  }
  const int entries = first_entry_[inum];
  // one slot per pair at most (slots past slots_used_ are emptied when a contact takes them)
  if (static_cast<int>(slots_.size()) < pairs) slots_.resize(pairs);
  touching_.assign(entries, 0);
  slot_of_.assign(entries, -1);
  slots_used_ = 0;
  for (int ii = 0; ii < inum; ii++) {
    const int i = list.ilist[ii];
    const int *jlist = list.firstneigh[i];
    for (int jj = 0; jj < list.numneigh[i]; jj++) {
      const int j = jlist[jj] & list.index_mask;
      const double *values = store.find(i, id_of(id64, id32, j));
      if (values) {
        const int entry = first_entry_[ii] + jj;
        slots_[slots_used_] = SsdemHistory::unpack(values);
        slot_of_[entry] = slots_used_++;
        touching_[entry] = 1;
      }
    }
  }
}

const SsdemHistory *SsdemContactSlots::find(const SsdemNeighborList &list, int i, int j) const
{
  for (int pass = 0; pass < 2; pass++, std::swap(i, j)) {
    if (i >= static_cast<int>(ilist_of_.size()) || ilist_of_[i] < 0) continue;
    const int ii = ilist_of_[i];
    const int *jlist = list.firstneigh[i];
    for (int jj = 0; jj < list.numneigh[i]; jj++) {
      if ((jlist[jj] & list.index_mask) != j) continue;
      const int slot = slot_of_[first_entry_[ii] + jj];
      return slot >= 0 ? &slots_[slot] : nullptr;
    }
  }
  return nullptr;
}

void SsdemContactSlots::feed(SsdemScanArrays &arrays)
{
  arrays.first_entry = first_entry_.data();
  arrays.touching = touching_.data();
  arrays.slot_of = slot_of_.data();
  arrays.slots = slots_.data();
  arrays.slots_used = &slots_used_;
}

std::size_t SsdemContactSlots::memory_bytes() const
{
  return slots_.capacity() * sizeof(SsdemHistory) +
      (first_entry_.capacity() + ilist_of_.capacity() + slot_of_.capacity()) * sizeof(int) +
      touching_.capacity();
}

}    // namespace pkddem
