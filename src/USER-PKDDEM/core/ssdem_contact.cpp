#include "ssdem_contact.h"

#include <array>
#include <utility>

namespace pkddem {

namespace {
using ContactFn = bool (*)(const SsdemParams &, const SsdemSphere &, const SsdemSphere &,
                           SsdemHistory &, double, bool, SsdemContact &);

using WallContactFn = void (*)(const SsdemParams &, const SsdemSphere &, const Vec3 &, double,
                               const Vec3 &, const Vec3 &, SsdemHistory &, double, bool,
                               SsdemContact &);

constexpr int kCount = SsdemTerms::kVariants;

// (index() sets the clamp's bit only with damping: the other indices are never used)
template <int Index> constexpr ContactFn variant()
{
  return &ssdem_contact<(Index & 1) != 0, (Index & 2) != 0, (Index & 4) != 0, (Index & 8) != 0,
                        (Index & 17) == 17>;
}

template <int Index> constexpr WallContactFn wall_variant()
{
  return &ssdem_wall_contact<(Index & 1) != 0, (Index & 2) != 0, (Index & 4) != 0,
                             (Index & 8) != 0, (Index & 17) == 17>;
}

template <int... I>
constexpr std::array<ContactFn, kCount> table(std::integer_sequence<int, I...>)
{
  return {variant<I>()...};
}

template <int... I>
constexpr std::array<WallContactFn, kCount> wall_table(std::integer_sequence<int, I...>)
{
  return {wall_variant<I>()...};
}

constexpr std::array<ContactFn, kCount> kVariants =
    table(std::make_integer_sequence<int, kCount>{});
constexpr std::array<WallContactFn, kCount> kWallVariants =
    wall_table(std::make_integer_sequence<int, kCount>{});
}    // namespace

bool ssdem_contact_dynamic(const SsdemTerms &terms, const SsdemParams &c, const SsdemSphere &p,
                           const SsdemSphere &n, SsdemHistory &history, double dt,
                           bool update_history, SsdemContact &out)
{
  return kVariants[terms.index()](c, p, n, history, dt, update_history, out);
}

void ssdem_wall_contact_dynamic(const SsdemTerms &terms, const SsdemParams &c,
                                const SsdemSphere &p, const Vec3 &normal_to_sphere,
                                double overlap, const Vec3 &wall_velocity, const Vec3 &wall_spin,
                                SsdemHistory &history, double dt, bool update_history,
                                SsdemContact &out)
{
  kWallVariants[terms.index()](c, p, normal_to_sphere, overlap, wall_velocity, wall_spin,
                               history, dt, update_history, out);
}

}    // namespace pkddem
