// pkddem: the candidate pairs of a hard-sphere drift (HsdemDrift::begin): the pairs close
// enough to touch within it, and the grid that finds them, which HsdemDrift also asks for the
// bodies near one that grew in a merge. Engine-free; fix hsdem passes a rank's local atoms and
// ghosts.
#ifndef PKDDEM_CORE_HSDEM_CANDIDATES_H
#define PKDDEM_CORE_HSDEM_CANDIDATES_H

#include "hard_sphere.h"

#include <utility>
#include <vector>

namespace pkddem {

// Points (body centres) binned in a uniform grid over their extent, as one array of point
// indices sorted by cell (a counting sort), each cell's points in index order, a row of cells
// along z one contiguous run. Cells are at least min_cell wide, and no more than a few per
// point: where the points are sparse, wider cells (halving the longest row) cost fewer empty
// cells than they add distance tests. The queries visit the points of a block of cells; the
// caller tests the distances.
class HsdemGrid {
 public:
  // Bins points[k] for every k not flagged in skip (nullptr: none skipped; else one flag per
  // point). Replaces what was binned before.
  void build(const std::vector<Vec3> &points, double min_cell,
             const std::vector<char> *skip = nullptr);

  // Calls visit(p) for every point p binned in the 27 cells around binned point k's cell (k
  // itself included): every point closer to it than min_cell along each axis, and others.
  template <class Visit> void visit_neighbours(int k, Visit &&visit) const
  {
    const int *c = &where_[3 * static_cast<std::size_t>(k)];
    const int lo[3] = {c[0] - 1, c[1] - 1, c[2] - 1}, hi[3] = {c[0] + 1, c[1] + 1, c[2] + 1};
    visit_cells(lo, hi, visit);
  }

  // Calls visit(p) for every binned point p in the cells that the box [x - reach, x + reach]
  // overlaps (x anywhere, inside the points' extent or not): every point whose coordinates
  // each lie within reach of x's (as x -/+ reach round), and others.
  template <class Visit> void visit_box(const Vec3 &x, double reach, Visit &&visit) const
  {
    if (members_.empty()) return;
    const double x_lo[3] = {x.x - reach, x.y - reach, x.z - reach};
    const double x_hi[3] = {x.x + reach, x.y + reach, x.z + reach};
    int lo[3], hi[3];
    for (int d = 0; d < 3; d++) {
      lo[d] = cell_coordinate(d, x_lo[d]);
      hi[d] = cell_coordinate(d, x_hi[d]);
    }
    visit_cells(lo, hi, visit);
  }

 private:
  // the cell along axis d of coordinate x, clamped to the grid (a monotone function of x)
  int cell_coordinate(int d, double x) const
  {
    if (!(span_[d] > 0.0)) return 0;
    const double c = (x - lo_[d]) / span_[d] * dims_[d];
    if (!(c > 0.0)) return 0;    // (NaN too)
    return c >= dims_[d] - 1 ? dims_[d] - 1 : static_cast<int>(c);
  }
  int cell_key(int cx, int cy, int cz) const { return (cx * dims_[1] + cy) * dims_[2] + cz; }

  // the points of the cells lo..hi (clamped to the grid), one z-row at a time
  template <class Visit> void visit_cells(const int *lo, const int *hi, Visit &visit) const
  {
    int from[3], to[3];
    for (int d = 0; d < 3; d++) {
      from[d] = lo[d] < 0 ? 0 : lo[d];
      to[d] = hi[d] > dims_[d] - 1 ? dims_[d] - 1 : hi[d];
    }
    for (int cx = from[0]; cx <= to[0]; cx++)
      for (int cy = from[1]; cy <= to[1]; cy++) {
        const int row_end = first_[cell_key(cx, cy, to[2]) + 1];
        for (int m = first_[cell_key(cx, cy, from[2])]; m < row_end; m++) visit(members_[m]);
      }
  }

  double lo_[3] = {0.0, 0.0, 0.0}, span_[3] = {0.0, 0.0, 0.0};
  int dims_[3] = {1, 1, 1};
  std::vector<int> where_;      // 3 cell coordinates per point (0 for skipped points)
  std::vector<int> first_;      // cell c holds members_[first_[c]] to members_[first_[c + 1] - 1]
  std::vector<int> members_;    // the binned points' indices, by cell
};

// Every pair (a, b) of bodies whose centres are closer than r_a + r_b + margin, where a is one
// of the first n_query bodies: a body that moves at most margin / 2 in the drift can touch no
// other. Bodies from n_query on (another rank's atoms) are partners only: pairs among them are
// left to the rank that owns them. Each pair comes once, as (a, b) with a < b when b < n_query
// too (HsdemDrift::begin takes them in any order). Space is open: a periodic image is a body
// of its own. The bodies are binned in an HsdemGrid of cells at least 2 r_max + margin wide,
// so each body's partners lie in its own and the 26 neighbouring cells.
void hsdem_candidate_pairs(const std::vector<HardSphere> &bodies, int n_query, double margin,
                           std::vector<std::pair<int, int>> &pairs);

}    // namespace pkddem

#endif
