// pkddem: self-gravity by a pkdgrav-style tree. Engine-free (no LAMMPS, MPI, OpenMP or threads).
//
// A binary k-D tree split on the longest axis of each cell's squeezed bounding box at its spatial
// midpoint (midpoint, not median: cells keep a bounded aspect ratio, which is what the multipole
// error depends on, and squeezing already drops empty space; a cell whose particles all sit at
// one point is split by count). Leaves ("buckets") hold up to options.bucket particles. Every
// cell carries raw moments to hexadecapole about its centre of mass (multipole.h) and
// B_max, the largest distance of its particles from that centre (bounded by both the children's
// balls and the farthest corner of its box), and the opening radius
// r_open = (2 / sqrt 3) B_max / theta. The targets of a group (the largest cells of at most
// 128 particles, or a larger leaf) share one walk, which builds a cell list (c-list) and a
// particle list (p-list): a cell is accepted (c-list) when the distance from its centre of
// mass to the nearest point of the group's box exceeds r_open, so the test holds for every
// particle of the group; otherwise it is opened, and an opened leaf's particles go on the
// p-list. Accepted cells with few particles also go on the p-list: that is exact and cheaper
// than a multipole. theta = 0 opens everything (exact direct summation).
// Far cells: the walk descends the tree of targets with a checklist (pkdgrav3's scheme). At a
// cell of targets T, a checklist cell that T's box accepts and whose centre of mass lies beyond
// 3 / theta half-diagonals of T's box from its centre is Taylor-expanded about T's centre
// (local_expansion.h, FMM's multipole-to-local step); T's expansion is shifted to its children
// and summed with theirs down to the groups, where each target evaluates one polynomial. A
// checklist cell that T must open is opened there when it is the larger of the two (B_max
// against T's half-diagonal), otherwise passed down; the groups walk what is left as above.
// The expansion adds at most ~2 (theta / 3)^4 of a far cell's force (far less in practice),
// falling with theta like the multipoles' error. Not with Plummer softening (its accepted cells
// keep a softened monopole).
// Precision: see gravity_kernels.h (single-precision terms at theta > 0, double sums).
// Softening: per pair eps_ij = (eps_i + eps_j) / 2, pkdgrav's choice (its "twoh = h_i + h_j").
//   spline:  Hernquist & Katz 1989 / Monaghan kernel, exactly Newtonian for r >= 2 eps_ij.
//            A cell is accepted only when every pair it stands for is beyond 2 eps_ij, so cells
//            are exact Newtonian expansions.
//   plummer: phi = -G m / sqrt(r^2 + eps_ij^2). Same guard; accepted cells use the softened
//            monopole with the target's eps and Newtonian higher moments (an approximation of
//            relative size (eps / r)^2 (B_max / r)^2).
// Self-interaction is excluded; two distinct particles at one point interact only if softened.
//
// Periodic (options.periodic): positions are wrapped into [box_lo, box_lo + box_len). The walk
// covers the source tree shifted to the box and its 26 neighbours (a target's own images are
// ordinary sources there), and gravity_ewald.h adds the rest of the periodic sum from the
// whole box's moments, with the neutralising uniform background.
//
// The parts, one concern a file: gravity_kernels (the softened pair and multipole kernels),
// gravity_tree_build (the tree and its moments), gravity_walk (evaluate: the descent and the
// groups' walks), gravity_opening.h (the opening criterion the walk and the export share),
// gravity_essential_tree (export for other ranks, their import, the wire format),
// gravity_reference (direct sums the tests and benches compare with).
#ifndef PKDDEM_CORE_GRAVITY_TREE_H
#define PKDDEM_CORE_GRAVITY_TREE_H

#include "gravity_essential_tree.h"
#include "gravity_node.h"
#include "gravity_types.h"
#include "vec3.h"

#include <vector>

namespace pkddem {

class GravityTree {
 public:
  explicit GravityTree(const GravityOptions &options);

  // x: n positions as x[3*i..3*i+2]; m: masses; eps: per-particle softening lengths or nullptr
  // (then options.eps). The tree copies what it needs (in its own order); build again each step.
  void build(int n, const double *x, const double *m, const double *eps);

  // Locally essential tree (Salmon & Warren) for a target region [lo, hi] (another rank's
  // particles' bounding box), appended to out: this tree pruned where every target in the box
  // accepts a cell, by the same test as the walk (see GravityExport). The receiver's evaluate
  // walks it per group with the local walk's test, so it gets the lists one tree of all the
  // particles would give. Periodic: one root per image shift ((2R+1)^3), the nodes and
  // particles already shifted by the image's offset. Without a target eps the softening guard
  // assumes the targets' eps are at most this tree's largest (or options.eps).
  void export_for(const Vec3 &lo, const Vec3 &hi, GravityExport &out) const;
  void export_for(const Vec3 &lo, const Vec3 &hi, GravityExport &out, double target_eps_max) const;

  // Moments of all this tree's particles about `center` (additive over ranks).
  GravityCellRecord total_moments(const Vec3 &center) const;

  // Adds accelerations into acc[3*i..] and potentials per unit mass into pot[i] (energy =
  // 1/2 sum m_i pot_i) of this tree's own particles (i as given to build) from this tree and the
  // imported trees (export_for of the other ranks' trees for a box holding all of this tree's
  // particles), each walked per group like this tree. Periodic: global_moments is the
  // whole system's total_moments about the box centre (on one rank, this tree's), and the
  // Ewald correction is added; otherwise it is ignored (may be nullptr). acc or pot may be
  // nullptr; stats (may be nullptr) is added to.
  void evaluate(const std::vector<const GravityExport *> &imported,
                const GravityCellRecord *global_moments, double *acc, double *pot,
                GravityStats *stats) const;

  // Two particles at the same point that are not softened (eps_i + eps_j = 0): their force
  // is infinite, and the kernels, which take r = 0 for a particle's own pair, would drop it.
  // Sets i, j (as given to build) and returns true for the first such pair found. Such pairs
  // always share a leaf, or a cell of zero size that held more than a bucket; so this scans
  // the leaves, O(n bucket).
  bool coincident_unsoftened(int &i, int &j) const;

  int size() const { return n_; }
  int cell_count() const { return static_cast<int>(nodes_.size()); }
  const GravityOptions &options() const { return opt_; }
 private:
  struct Lists;
  struct Check;
  struct Descent;
  struct WalkTarget;
  struct Judged;

  static double clock_seconds();
  void finish_node(int index);
  bool accepts(const GravityNode &cell, const Vec3 &shift, const double *lo, const double *hi,
               double target_eps_max, bool &as_particles) const;
  void import_forest(const std::vector<const GravityExport *> &imported,
                     GravityImportedForest &in) const;
  WalkTarget walk_target(const GravityNode &nd, const Descent &d) const;
  Judged judge_entry(const Check &e, const WalkTarget &target, const Descent &d) const;
  void descend(int index, const double *parent_local, const double *parent_centre,
               const std::vector<Check> &list, size_t depth, Descent &d) const;
  void sift(const WalkTarget &target, const std::vector<Check> &list, std::vector<Check> &kept,
            Descent &d) const;
  void walk(const WalkTarget &target, const std::vector<Check> &list, Descent &d) const;
  void evaluate_group(const GravityNode &nd, const WalkTarget &target,
                      const std::vector<Check> &list, double *local, Descent &d) const;
  void export_shifted(const Vec3 &lo, const Vec3 &hi, double target_eps_max, const Vec3 &shift,
                      GravityExport &out) const;
  int shift_count() const
  {
    const int side = 2 * opt_.ewald_replicas + 1;
    return opt_.periodic ? side * side * side : 1;
  }
  Vec3 shift_vector(int s) const;

  GravityOptions opt_;
  int n_ = 0;
  double build_seconds_ = 0.0;
  double eps_max_ = 0.0;
  std::vector<int> perm_;                        // tree position -> caller's index
  std::vector<double> x_, y_, z_, m_, eps_;      // particles in tree order
  std::vector<GravityNode> nodes_;
  std::vector<double> moments_;                  // 35 per node, raw, about its cm
  std::vector<double> field_;                    // 35 per node, multipole_field
  std::vector<int> groups_;                      // cells whose particles share one walk
  std::vector<float> field_f_;                   // 35 per node, field_ in float kernel units
  std::vector<double> local_moments_;            // kLocalTerms per node (local_expansion.h)
  double float_sl_ = 1.0, float_sm_ = 1.0;       // those units: powers of two ~ 1/size, 1/mass
};

}    // namespace pkddem

#endif
