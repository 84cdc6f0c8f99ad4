/* pkddem: fix gravity/tree, pkdgrav-style self-gravity. The LAMMPS and LIGGGHTS 3.8 adapter
   around core/gravity_tree.h: gathers the group's atoms, exchanges locally essential trees
   between ranks, and adds the forces (LIGGGHTS's differences: engine_compat.h and the
   `#if PKDDEM_LIGGGHTS` block). */
#ifndef LMP_FIX_GRAVITY_TREE_H
#define LMP_FIX_GRAVITY_TREE_H

#include "engine/engine_compat.h"
#include "engine/fix_per_atom_state.h"
#include "fix.h"

#include "core/gravity_tree.h"

#include <vector>

namespace LAMMPS_NS {

class FixGravityTree : public FixPerAtomState {
 public:
  FixGravityTree(class LAMMPS *, int, char **);
  ~FixGravityTree() override;
  static Fix *creator(LAMMPS *lmp, int narg, char **arg)
  {
    return new FixGravityTree(lmp, narg, arg);
  }
  int setmask() override;
  void init() override;
  void setup(int) override;
  void min_setup(int) override;
  void post_force(int) override;
  void min_post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  double memory_usage() override;
  void grow_arrays(int) override;
#if PKDDEM_LIGGGHTS
  // no fmt-style error messages in LIGGGHTS 3.8's Error (FmtError, liggghts_compat.h)
  FmtError error{Pointers::error};
#endif

 private:
  pkddem::GravityOptions options;
  bool eps_from_radius;
  double *potential_energy;    // per atom: 1/2 m phi, so that the atoms' sum is the total

  // gathered group atoms (positions wrapped into the box when periodic)
  std::vector<int> members;
  std::vector<double> x_local, m_local, eps_local, acc, phi;

  double energy_local, energy;
  bool energy_summed;
  // last evaluation: pp and pc interactions and group atoms (summed over ranks), and seconds
  // of tree build, walk and exchange (the slowest rank's)
  double counts_local[4], counts[4], seconds_local[3], seconds[3];    // counts: pp, pc, atoms, far
  bool stats_summed;

  void gather();
  void exchange_essential_trees(const pkddem::GravityTree &tree,
                                std::vector<pkddem::GravityExport> &received);
};

}    // namespace LAMMPS_NS

#endif
