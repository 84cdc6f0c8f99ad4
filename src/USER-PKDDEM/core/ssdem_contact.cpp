#include "ssdem_contact.h"

#include <array>
#include <utility>

namespace pkddem {

namespace {
using ContactFn = bool (*)(const SsdemParams &, const SsdemSphere &, const SsdemSphere &,
                           SsdemHistory &, double, bool, SsdemContact &);

template <int Index> constexpr ContactFn variant()
{
  return &ssdem_contact<(Index & 1) != 0, (Index & 2) != 0, (Index & 4) != 0, (Index & 8) != 0>;
}

template <int... I> constexpr std::array<ContactFn, 16> table(std::integer_sequence<int, I...>)
{
  return {variant<I>()...};
}

constexpr std::array<ContactFn, 16> kVariants = table(std::make_integer_sequence<int, 16>{});
}    // namespace

bool ssdem_contact_dynamic(const SsdemTerms &terms, const SsdemParams &c, const SsdemSphere &p,
                           const SsdemSphere &n, SsdemHistory &history, double dt,
                           bool update_history, SsdemContact &out)
{
  return kVariants[terms.index()](c, p, n, history, dt, update_history, out);
}

}    // namespace pkddem
