// pkddem: the gravity tree's opening criterion, shared by the walk (gravity_walk.cpp) and the
// export of locally essential trees (gravity_essential_tree.cpp), which must judge a cell
// alike: a remote rank's cell is exported pruned exactly where the receiver's walk would accept
// it. A new criterion goes here. Engine-free.
#ifndef PKDDEM_CORE_GRAVITY_OPENING_H
#define PKDDEM_CORE_GRAVITY_OPENING_H

#include "gravity_node.h"
#include "multipole.h"
#include "simd_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pkddem {
namespace gravity {

// r_open^2 of a cell: r_open = (2 / sqrt 3) B_max / theta; theta = 0 opens every cell.
inline double opening_radius2(double bmax, double theta)
{
  if (!(theta > 0.0)) return std::numeric_limits<double>::infinity();
  const double r_open = 2.0 / std::sqrt(3.0) * bmax / theta;
  return r_open * r_open;
}

// Accepted cells with at most this many particles go on the p-list: a particle interaction
// costs about a fifth of a hexadecapole cell's, and is exact.
inline int small_cell_limit(int order)
{
  static const int limit[] = {1, 1, 2, 3, 4};
  return limit[std::clamp(order, 0, kMultipoleMaxOrder)];
}

// The opening test, for a cell whose centre of mass (image shift included) is at cm, against
// the target box lo..hi: accepted when cm lies beyond the cell's opening radius from the box
// and, with softening, every pair lies beyond 2 eps_ij = eps_i + eps_j (the expansion then
// exactly Newtonian).
PKDDEM_INLINE bool opens_far(const GravityNode &cell, const double *cm, const double *lo,
                             const double *hi, bool softened, double target_eps_max)
{
  double d2 = 0.0;    // from the centre of mass to the nearest point of the target box
  for (int d = 0; d < 3; d++) {
    const double gap = std::max({lo[d] - cm[d], 0.0, cm[d] - hi[d]});
    d2 += gap * gap;
  }
  if (!(d2 > cell.r_open2)) return false;
  if (softened) {
    const double reach = cell.bmax + cell.eps_max + target_eps_max;
    if (d2 < reach * reach) return false;
  }
  return true;
}

// Walk groups: the targets of a cell of up to this many particles share one walk (and one
// p-list and c-list), its opening tests made against the cell's box. The walk and the list
// set-up are paid once per group; the lists get longer and the forces more accurate at a
// given theta. Measured on Plummer spheres of 1e5: at rms force error 1e-3 groups of 128 cost
// ~10% less than 64 and ~20% less than 32 (and than a walk per bucket).
constexpr int kGroup = 128;

// A walk group: the largest cells of at most kGroup particles, or a larger leaf.
inline bool is_walk_group(const GravityNode &nd)
{
  return nd.leaf() || nd.count <= kGroup;
}

// An accepted cell acts through a local expansion when its centre of mass is more than
// kFarRatio / theta half-diagonals of the target cell's box from the box's centre: the
// expansion's relative error in that cell's force, at most ~2 (half-diagonal / distance)^4,
// then falls with theta like the multipoles' own. Measured on Plummer spheres of 1e4..1e6 at
// rms errors 1e-3 and 5e-5: 3 costs 5-10% less than 4, 2.5 and 6 more.
constexpr double kFarRatio = 3.0;

// Whether a cell with centre of mass cm is beyond sqrt(far2) of a target cell's centre.
inline bool far_from(const double *centre, double far2, const double *cm)
{
  const double dx = cm[0] - centre[0], dy = cm[1] - centre[1], dz = cm[2] - centre[2];
  return dx * dx + dy * dy + dz * dz > far2;
}

// The opening test of a checklist entry for a target box lo..hi: the cell is used (accepted,
// or moments-only: an imported cell accepted for this rank's whole box), its particles are (a
// leaf, or a cell of a few), or it must be opened.
enum class Verdict { cell, particles, open };

PKDDEM_INLINE Verdict judge(const GravityNode &nd, const double *cm, const double *lo,
                            const double *hi, double target_eps_max, bool softened, int small)
{
  const bool accepted = opens_far(nd, cm, lo, hi, softened, target_eps_max);
  if ((accepted && nd.count > small) || nd.moments_only()) return Verdict::cell;
  if (accepted || nd.leaf()) return Verdict::particles;
  return Verdict::open;
}

}    // namespace gravity
}    // namespace pkddem

#endif
