// pkddem: per-particle contact memory that travels with particles between ranks.
// Each particle keeps, for every partner it touches, the partner's ID and a fixed number of
// history values. Engine-free; the engine adapter maps it onto its exchange and restart hooks.
#ifndef PKDDEM_CORE_CONTACT_HISTORY_STORE_H
#define PKDDEM_CORE_CONTACT_HISTORY_STORE_H

#include <cstdint>
#include <vector>

namespace pkddem {

class ContactHistoryStore {
 public:
  explicit ContactHistoryStore(int values_per_contact) : nvalues_(values_per_contact) {}

  int values_per_contact() const { return nvalues_; }
  int size() const { return static_cast<int>(lists_.size()); }
  void resize(int nparticles) { lists_.resize(nparticles); }

  int count(int i) const { return static_cast<int>(lists_[i].size()) / stride(); }
  void clear(int i) { lists_[i].clear(); }
  void copy(int from, int to) { if (from != to) lists_[to] = lists_[from]; }
  void add(int i, std::int64_t partner, const double *values);
  // The values stored for partner, or nullptr.
  const double *find(int i, std::int64_t partner) const;
  std::int64_t partner(int i, int k) const
  {
    return static_cast<std::int64_t>(lists_[i][k * stride()]);
  }

  // Flat form for exchange and restart: [count, (partner, values...) x count].
  int packed_size(int i) const { return 1 + static_cast<int>(lists_[i].size()); }
  int pack(int i, double *buf) const;
  int unpack(int i, const double *buf);    // returns the number of doubles read
  int append(int i, const double *buf);    // unpack, after i's own entries
  int max_packed_size(int n) const;        // over particles 0..n-1

 private:
  int stride() const { return 1 + nvalues_; }
  int nvalues_;
  std::vector<std::vector<double>> lists_;
};

}    // namespace pkddem

#endif
