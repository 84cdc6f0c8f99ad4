// pkddem: locally essential trees (Salmon & Warren 1994): the part of one rank's gravity tree
// that another rank's targets need, its records, and the wire format they travel in between
// ranks: plain arrays of doubles, so the adapter's MPI calls move them without knowing their
// layout. Engine-free (no LAMMPS, no MPI).
//
// GravityTree::export_for (gravity_essential_tree.cpp) prunes a tree for a target box;
// gravity_export_pack / gravity_export_unpack carry the pieces; GravityTree::evaluate walks the
// received ones with the same opening test as its own cells (gravity_opening.h).
#ifndef PKDDEM_CORE_GRAVITY_ESSENTIAL_TREE_H
#define PKDDEM_CORE_GRAVITY_ESSENTIAL_TREE_H

#include "gravity_types.h"

#include <cstddef>
#include <string>
#include <vector>

namespace pkddem {

// One node of an exported tree: what the receiver's walk needs for the same opening test as
// the local tree (centre of mass, B_max, largest softening, particle count) and the links
// within the export (43 doubles). Indices are stored as doubles (exact below 2^53).
// A record of its own, not GravityNode: a fixed layout of doubles that crosses MPI, with the
// cell's moments (a GravityNode's stay in its tree's array, keeping the walk's cells small),
// links within the export instead of the sender's indices, and nothing the receiver does not
// read (bounds) or works out itself (r_open2, for its own theta). gravity_essential_tree.cpp
// converts node <-> record in one place (node_record, imported_node).
struct GravityNodeRecord {
  GravityCellRecord cell;    // centre of mass (image shift included), B_max, moments
  double eps_max;            // largest softening of its particles
  double count;              // particles it stands for
  double child;              // index in nodes of its first child (the second is child + 1), or -1
  double first;              // its `count` particles start here in particles, or -1
};
struct GravityParticleRecord {    // 5 doubles
  double x[3];
  double m;
  double eps;
};
// A pruned copy of a tree (a forest: one root per image shift), walkable by the receiver.
// A node every point of the target box accepts is childless and has no particles (the
// receiver's groups lie inside that box, so they accept it too); a node that must be opened
// somewhere in the box has its two children; a leaf that must be opened, and any node of at
// most a few particles (which the walk puts on the p-list whether accepted or opened), has
// its particles instead. Children always come after their parent.
struct GravityExport {
  std::vector<int> roots;
  std::vector<GravityNodeRecord> nodes;
  std::vector<GravityParticleRecord> particles;
  void clear()
  {
    roots.clear();
    nodes.clear();
    particles.clear();
  }
};

// What one rank's targets are, for the others' exports: the bounding box of its particles,
// whether it has any, and their largest softening (cells the targets' softening reaches must be
// opened). Travels as kGravityTargetBoxDoubles doubles: lo, hi, has_targets (1 or 0), eps_max.
struct GravityTargetBox {
  Vec3 lo{}, hi{};
  bool has_targets = false;
  double eps_max = 0.0;
};
constexpr int kGravityTargetBoxDoubles = 8;
// The box of n positions x[3*i..] with softenings eps (nullptr: none) and at least eps_floor.
GravityTargetBox gravity_target_box(int n, const double *x, const double *eps, double eps_floor);
void gravity_target_box_pack(const GravityTargetBox &box, double *out);
GravityTargetBox gravity_target_box_unpack(const double *in);

// The wire format of one export: the counts of roots, nodes and particles, the root indices,
// then the node and the particle records, as doubles. Appends to out.
void gravity_export_pack(const GravityExport &piece, std::vector<double> &out);
// Reads an export packed by gravity_export_pack from exactly `count` doubles; false (and out
// empty) when the counts it starts with do not add up to `count`.
bool gravity_export_unpack(const double *in, std::size_t count, GravityExport &out);

// What to do when the locally essential trees one rank sends to the others hold more than
// `limit` doubles (MPI counts are ints, so INT_MAX), or "" when they fit. `values` is the
// count so far, after the piece for rank `to_rank` of `nodes` cells and `particles` particles.
std::string gravity_export_size_problem(std::size_t values, int to_rank, std::size_t nodes,
                                        std::size_t particles, std::size_t limit);

}    // namespace pkddem

#endif
