#include "contact_history_store.h"

#include <algorithm>

namespace pkddem {

// Partner IDs are stored as doubles: exact for every ID below 2^53.
void ContactHistoryStore::add(int i, std::int64_t partner, const double *values)
{
  auto &list = lists_[i];
  list.push_back(static_cast<double>(partner));
  list.insert(list.end(), values, values + nvalues_);
}

const double *ContactHistoryStore::find(int i, std::int64_t partner) const
{
  const auto &list = lists_[i];
  const double key = static_cast<double>(partner);
  for (std::size_t k = 0; k < list.size(); k += stride())
    if (list[k] == key) return &list[k + 1];
  return nullptr;
}

int ContactHistoryStore::pack(int i, double *buf) const
{
  const auto &list = lists_[i];
  buf[0] = count(i);
  std::copy(list.begin(), list.end(), buf + 1);
  return packed_size(i);
}

int ContactHistoryStore::unpack(int i, const double *buf)
{
  const int n = static_cast<int>(buf[0]) * stride();
  lists_[i].assign(buf + 1, buf + 1 + n);
  return 1 + n;
}

int ContactHistoryStore::append(int i, const double *buf)
{
  const int n = static_cast<int>(buf[0]) * stride();
  lists_[i].insert(lists_[i].end(), buf + 1, buf + 1 + n);
  return 1 + n;
}

int ContactHistoryStore::max_packed_size(int n) const
{
  int most = 1;
  for (int i = 0; i < n; i++) most = std::max(most, packed_size(i));
  return most;
}

}    // namespace pkddem
