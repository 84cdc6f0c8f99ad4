/* pkddem: compute wall/pkd/atom, each atom's contacts with the walls of one fix wall/pkd and
   the force they exert on it (docs/compute_wall_pkd_atom.md). The fix keeps these values only
   once such a compute asks for them (FixWallPkd::request_atom_output); this compute copies
   them for the atoms of its group. For LAMMPS and LIGGGHTS 3.8 (PKDDEM_LIGGGHTS). */
#ifndef LMP_COMPUTE_WALL_PKD_ATOM_H
#define LMP_COMPUTE_WALL_PKD_ATOM_H

#include "engine/engine_compat.h"
#include "compute.h"

#include <string>

namespace LAMMPS_NS {

class FixWallPkd;

class ComputeWallPkdAtom : public Compute {
 public:
#if PKDDEM_LIGGGHTS
  ComputeWallPkdAtom(class LAMMPS *, int &iarg, int, char **);
  static Compute *creator(LAMMPS *lmp, int iarg, int narg, char **arg)
  {
    return new ComputeWallPkdAtom(lmp, iarg, narg, arg);
  }
  FmtError error{Pointers::error};
#else
  ComputeWallPkdAtom(class LAMMPS *, int, char **);
#endif
  ~ComputeWallPkdAtom() override;
  void init() override;
  void compute_peratom() override;
  double memory_usage() override;

 private:
  std::string wall_id;
  FixWallPkd *wall = nullptr;
  int nmax = 0;
  double **values = nullptr;

  void setup_compute(int narg, char **arg);
  FixWallPkd *find_wall();
};

}    // namespace LAMMPS_NS

#endif
