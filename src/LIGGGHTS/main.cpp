/* pkddem-liggghts: LIGGGHTS 3.8 with pkddem's styles. LIGGGHTS has no plugin loader, but its
   style maps (Force::pair_map, Modify::fix_map) are public: this launcher makes the LIGGGHTS
   instance from the command line (every LIGGGHTS option passes through), adds pkddem's
   creators to those maps and runs the input script, as /usr/bin/liggghts does. */

#include "compute_wall_pkd_atom.h"
#include "fix_gravity_tree.h"
#include "fix_hsdem.h"
#include "fix_ssdem_state.h"
#include "fix_wall_pkd.h"
#include "pair_ssdem.h"

#include "force.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"

#include <mpi.h>

#include <cstdio>
#include <map>
#include <string>

using namespace LAMMPS_NS;

#ifndef PKDDEM_VERSION
#define PKDDEM_VERSION "unknown"
#endif

// Modify::fix_map is private in LIGGGHTS 3.8 (Force::pair_map is public). An explicit template
// instantiation may name a private member (C++17 [temp.spec]/6): this one hands out a reference.
using FixMap = std::map<std::string, Fix *(*) (LAMMPS *, int, char **)>;
FixMap *&fix_map_of(Modify &);
template <FixMap *Modify::*Member> struct FixMapAccess {
  friend FixMap *&fix_map_of(Modify &m) { return m.*Member; }
};
template struct FixMapAccess<&Modify::fix_map>;
// and Modify::compute_map, the same way
using ComputeMap = std::map<std::string, Compute *(*) (LAMMPS *, int, int, char **)>;
ComputeMap *&compute_map_of(Modify &);
template <ComputeMap *Modify::*Member> struct ComputeMapAccess {
  friend ComputeMap *&compute_map_of(Modify &m) { return m.*Member; }
};
template struct ComputeMapAccess<&Modify::compute_map>;

static void register_styles(LAMMPS *lmp)
{
  (*lmp->force->pair_map)["ssdem"] = &PairSSDEM::creator;
  FixMap &fixes = *fix_map_of(*lmp->modify);
  fixes[FixSsdemState::STYLE] = &FixSsdemState::creator;
  fixes["wall/pkd"] = &FixWallPkd::creator;
  fixes["gravity/tree"] = &FixGravityTree::creator;
  fixes["hsdem"] = &FixHsdem::creator;
  (*compute_map_of(*lmp->modify))["wall/pkd/atom"] = &ComputeWallPkdAtom::creator;
}

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  LAMMPS *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  register_styles(lmp);
  int me = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &me);
  if (me == 0) {
    const char *line = "pkddem " PKDDEM_VERSION " for LIGGGHTS: pair_style ssdem, fix wall/pkd, fix gravity/tree, fix hsdem, compute wall/pkd/atom\n";
    if (lmp->screen) std::fputs(line, lmp->screen);
    if (lmp->logfile) std::fputs(line, lmp->logfile);
  }
  lmp->input->file();
  delete lmp;
  MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
  return 0;
}
