/* pkddem: the engine API that pair_ssdem, fix_ssdem_state, fix_wall_pkd, fix_gravity_tree,
   fix_hsdem and compute_wall_pkd_atom use where LAMMPS versions and LIGGGHTS 3.8 differ, under
   one set of names (LAMMPS_NS::pkdcompat). The two engines' sides are side by side in this
   folder: lammps_compat.h, and liggghts_compat.h for a build with PKDDEM_LIGGGHTS=1
   (src/LIGGGHTS/CMakeLists.txt). What no function can hide is in `#if PKDDEM_LIGGGHTS` blocks
   of the adapters themselves. Below: what both engines share. */
#ifndef PKDDEM_ENGINE_COMPAT_H
#define PKDDEM_ENGINE_COMPAT_H

#ifndef PKDDEM_LIGGGHTS
#define PKDDEM_LIGGGHTS 0
#endif

#if PKDDEM_LIGGGHTS
#include "liggghts_compat.h"
#else
#include "lammps_compat.h"
#endif

#include "update.h"
#include <cstdio>
#include <cstdlib>
#include <string>
namespace LAMMPS_NS {
namespace pkdcompat {

// a potential (material) file: as named, else its file name in the folder $LAMMPS_POTENTIALS,
// or "" if neither is readable. The engine's own lookup does both, except where a distribution
// fixed the folder (Debian's LAMMPS looks in /usr/share/lammps/potentials only): then the
// folder of $LAMMPS_POTENTIALS is looked in here.
inline std::string potential_file_path(const std::string &name)
{
  const std::string found = utils::get_potential_file_path(name);
  if (!found.empty()) return found;
  const char *folder = std::getenv("LAMMPS_POTENTIALS");
  if (!folder || !*folder) return "";
  const std::string path = std::string(folder) + "/" + name.substr(name.find_last_of('/') + 1);
  FILE *fp = std::fopen(path.c_str(), "r");
  if (!fp) return "";
  std::fclose(fp);
  return path;
}

// the simulation time at step `step`: LAMMPS keeps it as atime at step atimestep (reset when
// the timestep changes), so walls moving in time keep moving smoothly across a `timestep` change
inline double simulation_time(const Update *update, bigint step)
{
  return update->atime + static_cast<double>(step - update->atimestep) * update->dt;
}

}    // namespace pkdcompat
}    // namespace LAMMPS_NS

#endif
