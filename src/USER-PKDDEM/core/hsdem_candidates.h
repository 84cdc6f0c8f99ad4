// pkddem: the candidate pairs of a hard-sphere drift (HsdemDrift::begin): the pairs close
// enough to touch within it. Engine-free; fix hsdem passes a rank's local atoms and ghosts.
#ifndef PKDDEM_CORE_HSDEM_CANDIDATES_H
#define PKDDEM_CORE_HSDEM_CANDIDATES_H

#include "hard_sphere.h"

#include <utility>
#include <vector>

namespace pkddem {

// Every pair (a, b) of bodies whose centres are closer than r_a + r_b + margin, where a is one
// of the first n_query bodies: a body that moves at most margin / 2 in the drift can touch no
// other. Bodies from n_query on (another rank's atoms) are partners only: pairs among them are
// left to the rank that owns them. Each pair comes once, as (a, b) with a < b when b < n_query
// too (HsdemDrift::begin takes them in any order). Space is open: a periodic image is a body
// of its own. Bodies are binned in a uniform grid over their extent, of cells at least
// 2 r_max + margin wide, so each body's partners lie in its own and the 26 neighbouring cells.
void hsdem_candidate_pairs(const std::vector<HardSphere> &bodies, int n_query, double margin,
                           std::vector<std::pair<int, int>> &pairs);

}    // namespace pkddem

#endif
