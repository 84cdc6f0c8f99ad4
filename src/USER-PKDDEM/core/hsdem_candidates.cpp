#include "hsdem_candidates.h"

#include <algorithm>
#include <cstdint>

namespace pkddem {

void hsdem_candidate_pairs(const std::vector<HardSphere> &bodies, int n_query, double margin,
                           std::vector<std::pair<int, int>> &pairs)
{
  pairs.clear();
  const int n = static_cast<int>(bodies.size());
  n_query = std::min(n_query, n);
  if (n_query <= 0) return;
  double rmax = 0.0;
  Vec3 lo = bodies[0].x, hi = bodies[0].x;
  for (const auto &b : bodies) {
    rmax = std::max(rmax, b.r);
    lo = {std::min(lo.x, b.x.x), std::min(lo.y, b.x.y), std::min(lo.z, b.x.z)};
    hi = {std::max(hi.x, b.x.x), std::max(hi.y, b.x.y), std::max(hi.z, b.x.z)};
  }
  // As many cells as fit across the bodies' extent, each at least `cell` wide, and no more
  // cells than a few per body: where the bodies are sparse, wider cells (halving the longest
  // row) cost fewer empty cells than they add distance tests.
  const double cell = 2.0 * rmax + margin;
  const double span[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
  int dims[3];
  for (int d = 0; d < 3; d++)
    dims[d] = cell > 0.0 ? std::max(1, static_cast<int>(std::min(1024.0, span[d] / cell))) : 1;
  const int64_t max_cells = 4 * static_cast<int64_t>(n) + 64;
  while (static_cast<int64_t>(dims[0]) * dims[1] * dims[2] > max_cells) {
    int *longest = std::max_element(dims, dims + 3);
    *longest = (*longest + 1) / 2;
  }
  const int ncells = dims[0] * dims[1] * dims[2];
  auto cell_key = [&](int cx, int cy, int cz) { return (cx * dims[1] + cy) * dims[2] + cz; };

  // The grid as one array of body indices sorted by cell (a counting sort), each cell's bodies
  // in index order: cell c holds members[first[c]] to members[first[c + 1] - 1], and a row of
  // cells along z is one contiguous run.
  std::vector<int> where(3 * static_cast<std::size_t>(n)), cell_of(n), first(ncells + 1, 0);
  for (int k = 0; k < n; k++) {
    const double p[3] = {bodies[k].x.x - lo.x, bodies[k].x.y - lo.y, bodies[k].x.z - lo.z};
    int *c = &where[3 * static_cast<std::size_t>(k)];
    for (int d = 0; d < 3; d++)
      c[d] = span[d] > 0.0 ? std::min(dims[d] - 1, static_cast<int>(p[d] / span[d] * dims[d]))
                           : 0;
    cell_of[k] = cell_key(c[0], c[1], c[2]);
    ++first[cell_of[k] + 1];
  }
  for (int c = 0; c < ncells; c++) first[c + 1] += first[c];
  std::vector<int> members(n), filled(first.begin(), first.end() - 1);
  for (int k = 0; k < n; k++) members[filled[cell_of[k]]++] = k;

  for (int a = 0; a < n_query; a++) {
    const int *c = &where[3 * static_cast<std::size_t>(a)];
    const int z_lo = std::max(0, c[2] - 1), z_hi = std::min(dims[2] - 1, c[2] + 1);
    for (int cx = std::max(0, c[0] - 1); cx <= std::min(dims[0] - 1, c[0] + 1); cx++)
      for (int cy = std::max(0, c[1] - 1); cy <= std::min(dims[1] - 1, c[1] + 1); cy++) {
        const int row_end = first[cell_key(cx, cy, z_hi) + 1];
        for (int m = first[cell_key(cx, cy, z_lo)]; m < row_end; m++) {
          const int b = members[m];
          if (b == a || (b < n_query && b < a)) continue;
          const double reach = bodies[a].r + bodies[b].r + margin;
          if (norm2(bodies[b].x - bodies[a].x) < reach * reach) pairs.emplace_back(a, b);
        }
      }
  }
}

}    // namespace pkddem
