#include "hsdem_candidates.h"

#include <algorithm>
#include <array>
#include <unordered_map>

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
  const double cell = 2.0 * rmax + margin;
  int dims[3];
  const double span[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
  for (int d = 0; d < 3; d++)
    dims[d] = cell > 0.0 ? std::max(1, static_cast<int>(std::min(1024.0, span[d] / cell))) : 1;
  std::unordered_map<long, std::vector<int>> grid;
  auto cell_key = [&](int cx, int cy, int cz) {
    return (static_cast<long>(cx) * dims[1] + cy) * dims[2] + cz;
  };
  std::vector<std::array<int, 3>> where(n);
  for (int k = 0; k < n; k++) {
    const double p[3] = {bodies[k].x.x - lo.x, bodies[k].x.y - lo.y, bodies[k].x.z - lo.z};
    for (int d = 0; d < 3; d++)
      where[k][d] = span[d] > 0.0 ? std::min(dims[d] - 1, static_cast<int>(p[d] / span[d] * dims[d])) : 0;
    grid[cell_key(where[k][0], where[k][1], where[k][2])].push_back(k);
  }
  for (int a = 0; a < n_query; a++) {
    const auto &c = where[a];
    for (int dx = -1; dx <= 1; dx++)
      for (int dy = -1; dy <= 1; dy++)
        for (int dz = -1; dz <= 1; dz++) {
          const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
          if (cx < 0 || cy < 0 || cz < 0 || cx >= dims[0] || cy >= dims[1] || cz >= dims[2])
            continue;
          auto it = grid.find(cell_key(cx, cy, cz));
          if (it == grid.end()) continue;
          for (int b : it->second) {
            if (b == a || (b < n_query && b < a)) continue;
            const double reach = bodies[a].r + bodies[b].r + margin;
            if (norm2(bodies[b].x - bodies[a].x) < reach * reach) pairs.emplace_back(a, b);
          }
        }
  }
}

}    // namespace pkddem
