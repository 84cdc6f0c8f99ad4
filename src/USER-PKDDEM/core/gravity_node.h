// pkddem: the cell of the gravity tree, one type for the local tree's cells and for the cells
// imported from other ranks' locally essential trees, and the imported forest. Engine-free.
#ifndef PKDDEM_CORE_GRAVITY_NODE_H
#define PKDDEM_CORE_GRAVITY_NODE_H

#include <cstdint>
#include <vector>

namespace pkddem {

// A cell. Local cells always have their particles (contiguous in tree order) and either no
// children or two; an imported cell has particles, or two children, or neither: then it stands
// for its moments alone (a cell every target of the receiving rank accepts).
struct GravityNode {
  double lo[3], hi[3];    // squeezed bounds (local cells; imported cells do not carry them)
  double cm[3];
  double bmax;            // largest distance of its particles from cm
  double r_open2;         // r_open^2 (infinite at theta = 0)
  double eps_max;         // largest softening of its particles
  int first, count;       // its particles start at `first` of its forest's; first < 0: none held
  int left, right;        // children; -1 for a leaf
  bool leaf() const { return left < 0; }
  bool holds_particles() const { return first >= 0; }
  // an imported cell with neither children nor particles: accepted wherever it is judged
  bool moments_only() const { return left < 0 && first < 0; }
};

// Which cells a checklist entry names: the local tree's (under one of its image shifts) or the
// imported forest's (already shifted by the sender).
enum class GravityForest : std::uint8_t { local, imported };

// The imported trees of one evaluate, flattened into one forest, with the fields of its cells
// in the receiving tree's float units.
struct GravityImportedForest {
  std::vector<GravityNode> nodes;
  std::vector<int> roots;
  std::vector<float> field_f;           // 35 per node (zero for nodes never used as cells)
  std::vector<double> local_moments;    // kLocalTerms per node, likewise
  std::vector<double> x, y, z, m, eps;  // the particles
};

}    // namespace pkddem

#endif
