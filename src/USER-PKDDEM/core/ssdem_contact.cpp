#include "ssdem_contact.h"

namespace pkddem {

bool ssdem_contact_dynamic(const SsdemTerms &terms, const SsdemParams &c, const SsdemSphere &p,
                           const SsdemSphere &n, SsdemHistory &history, double dt,
                           bool update_history, SsdemContact &out)
{
  bool touching = false;
  ssdem_dispatch<SsdemTerms::kVariants>(terms.index(), [&](auto index) {
    using Law = SsdemLawOf<decltype(index)::value>;
    touching = ssdem_contact<Law>(c, p, n, history, dt, update_history, out);
  });
  return touching;
}

void ssdem_wall_contact_dynamic(const SsdemTerms &terms, const SsdemParams &c,
                                const SsdemSphere &p, const Vec3 &normal_to_sphere,
                                double overlap, const Vec3 &wall_velocity, const Vec3 &wall_spin,
                                SsdemHistory &history, double dt, bool update_history,
                                SsdemContact &out)
{
  ssdem_dispatch<SsdemTerms::kVariants>(terms.index(), [&](auto index) {
    using Law = SsdemLawOf<decltype(index)::value>;
    ssdem_wall_contact<Law>(c, p, normal_to_sphere, overlap, wall_velocity, wall_spin, history,
                            dt, update_history, out);
  });
}

}    // namespace pkddem
