#include "hsdem_candidates.h"

#include <algorithm>
#include <cstdint>

namespace pkddem {

void HsdemGrid::build(const std::vector<Vec3> &points, double min_cell,
                      const std::vector<char> *skip)
{
  const int n = static_cast<int>(points.size());
  auto binned = [&](int k) { return !skip || !(*skip)[k]; };
  members_.clear();
  int count = 0;
  for (int k = 0; k < n; k++) {
    if (!binned(k)) continue;
    const Vec3 &p = points[k];
    if (count++ == 0) {
      lo_[0] = span_[0] = p.x;    // span_ holds hi until the end of the loop
      lo_[1] = span_[1] = p.y;
      lo_[2] = span_[2] = p.z;
    }
    const double at[3] = {p.x, p.y, p.z};
    for (int d = 0; d < 3; d++) {
      lo_[d] = std::min(lo_[d], at[d]);
      span_[d] = std::max(span_[d], at[d]);
    }
  }
  for (int d = 0; d < 3; d++) span_[d] = count ? span_[d] - lo_[d] : 0.0;
  // As many cells as fit across the extent, each at least min_cell wide, and no more than a
  // few per point.
  for (int d = 0; d < 3; d++)
    dims_[d] = min_cell > 0.0
        ? std::max(1, static_cast<int>(std::min(1024.0, span_[d] / min_cell)))
        : 1;
  const int64_t max_cells = 4 * static_cast<int64_t>(count) + 64;
  while (static_cast<int64_t>(dims_[0]) * dims_[1] * dims_[2] > max_cells) {
    int *longest = std::max_element(dims_, dims_ + 3);
    *longest = (*longest + 1) / 2;
  }
  const int ncells = dims_[0] * dims_[1] * dims_[2];

  // the counting sort: cells' sizes, their starts, then the points in index order
  where_.assign(3 * static_cast<std::size_t>(n), 0);
  std::vector<int> cell_of(n, -1);
  first_.assign(ncells + 1, 0);
  for (int k = 0; k < n; k++) {
    if (!binned(k)) continue;
    const double at[3] = {points[k].x, points[k].y, points[k].z};
    int *c = &where_[3 * static_cast<std::size_t>(k)];
    for (int d = 0; d < 3; d++) c[d] = cell_coordinate(d, at[d]);
    cell_of[k] = cell_key(c[0], c[1], c[2]);
    ++first_[cell_of[k] + 1];
  }
  for (int c = 0; c < ncells; c++) first_[c + 1] += first_[c];
  members_.resize(count);
  std::vector<int> filled(first_.begin(), first_.end() - 1);
  for (int k = 0; k < n; k++)
    if (cell_of[k] >= 0) members_[filled[cell_of[k]]++] = k;
}

void hsdem_candidate_pairs(const std::vector<HardSphere> &bodies, int n_query, double margin,
                           std::vector<std::pair<int, int>> &pairs)
{
  pairs.clear();
  const int n = static_cast<int>(bodies.size());
  n_query = std::min(n_query, n);
  if (n_query <= 0) return;
  double rmax = 0.0;
  std::vector<Vec3> centres(n);
  for (int k = 0; k < n; k++) {
    rmax = std::max(rmax, bodies[k].r);
    centres[k] = bodies[k].x;
  }
  HsdemGrid grid;
  grid.build(centres, 2.0 * rmax + margin);
  for (int a = 0; a < n_query; a++)
    grid.visit_neighbours(a, [&](int b) {
      if (b == a || (b < n_query && b < a)) return;
      const double reach = bodies[a].r + bodies[b].r + margin;
      if (norm2(bodies[b].x - bodies[a].x) < reach * reach) pairs.emplace_back(a, b);
    });
}

}    // namespace pkddem
