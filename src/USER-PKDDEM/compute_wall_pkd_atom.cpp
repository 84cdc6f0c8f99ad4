/* pkddem: compute wall/pkd/atom. The values are made by fix wall/pkd in its force loop; this
   compute copies them for its group. */

#include "compute_wall_pkd_atom.h"

#include "fix_wall_pkd.h"

#include "atom.h"
#include "error.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <algorithm>

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   compute ID group wall/pkd/atom FIX-ID
------------------------------------------------------------------------- */

#if PKDDEM_LIGGGHTS
ComputeWallPkdAtom::ComputeWallPkdAtom(LAMMPS *lmp, int &iarg, int narg, char **arg) :
    Compute(lmp, iarg, narg, arg)
{
  setup_compute(narg, arg);
}
#else
ComputeWallPkdAtom::ComputeWallPkdAtom(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg)
{
  setup_compute(narg, arg);
}
#endif

void ComputeWallPkdAtom::setup_compute(int narg, char **arg)
{
  if (narg != 4)
    error->all(FLERR, "Compute wall/pkd/atom: expected one argument, the ID of a fix wall/pkd "
               "(compute ID group wall/pkd/atom FIX-ID), got {}", narg - 3);
  wall_id = arg[3];
  find_wall();    // (an ERROR now rather than at the run)
  peratom_flag = 1;
  size_peratom_cols = FixWallPkd::kAtomColumns;
}

ComputeWallPkdAtom::~ComputeWallPkdAtom()
{
  memory->destroy(values);
}

FixWallPkd *ComputeWallPkdAtom::find_wall()
{
  Fix *fix = pkdcompat::get_fix_by_id(modify, wall_id);
  if (!fix)
    error->all(FLERR, "Compute wall/pkd/atom {}: FIX-ID {}: no fix with this ID", id, wall_id);
  auto *found = dynamic_cast<FixWallPkd *>(fix);
  if (!found)
    error->all(FLERR, "Compute wall/pkd/atom {}: FIX-ID {}: fix {} is fix {}, not fix wall/pkd",
               id, wall_id, wall_id, fix->style);
  return found;
}

void ComputeWallPkdAtom::init()
{
  // found again: the fix may have been deleted or defined anew since
  wall = find_wall();
  wall->request_atom_output();
}

void ComputeWallPkdAtom::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  if (atom->nmax > nmax) {
    memory->destroy(values);
    nmax = atom->nmax;
    memory->create(values, nmax, FixWallPkd::kAtomColumns, "wall/pkd/atom:values");
    array_atom = values;
  }
  double **source = wall->atom_output();
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if ((mask[i] & groupbit) && source)
      std::copy(source[i], source[i] + FixWallPkd::kAtomColumns, values[i]);
    else
      std::fill(values[i], values[i] + FixWallPkd::kAtomColumns, 0.0);
  }
}

double ComputeWallPkdAtom::memory_usage()
{
  return static_cast<double>(nmax) * FixWallPkd::kAtomColumns * sizeof(double);
}
