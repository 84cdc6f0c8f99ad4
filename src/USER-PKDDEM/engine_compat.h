/* pkddem: the engine API that pair_ssdem, fix_ssdem_state, fix_wall_pkd, fix_gravity_tree and
   fix_hsdem use where LAMMPS 22Jul2025 and LIGGGHTS 3.8 differ, under one set of names
   (LAMMPS_NS::pkdcompat). For LAMMPS each is the member call it names; a build with
   PKDDEM_LIGGGHTS=1 (src/LIGGGHTS/CMakeLists.txt) takes them, and the modern conveniences
   LIGGGHTS lacks (utils::, fmt-style errors), from src/LIGGGHTS/liggghts_compat.h. What no
   function can hide is in `#if PKDDEM_LIGGGHTS` blocks of the adapters themselves. */
#ifndef PKDDEM_ENGINE_COMPAT_H
#define PKDDEM_ENGINE_COMPAT_H

#ifndef PKDDEM_LIGGGHTS
#define PKDDEM_LIGGGHTS 0
#endif

#if PKDDEM_LIGGGHTS
#include "liggghts_compat.h"
#else

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "lammps.h"
#include "fix.h"
#include "modify.h"
#include "neighbor.h"
#include "output.h"
#include "pair.h"
#include "utils.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace LAMMPS_NS {
class Force;

namespace pkdcompat {

// fixes: by ID, all of them, a DUMMY fix holding a place in the fix list and its replacement
inline Fix *get_fix_by_id(Modify *modify, const std::string &id)
{
  return modify->get_fix_by_id(id);
}
inline void delete_fix(Modify *modify, const std::string &id) { modify->delete_fix(id); }
inline const std::vector<Fix *> &fix_list(Modify *modify) { return modify->get_fix_list(); }
inline void add_placeholder_fix(Modify *modify, const std::string &id)
{
  modify->add_fix(id + " all DUMMY");
}
inline Fix *replace_fix(Modify *modify, const std::string &placeholder, const std::string &line)
{
  return modify->replace_fix(placeholder, line);
}

// the largest radius of type t that a fix will insert (fix pour, fix deposit), or 0
inline double inserted_radius(Fix *fix, int t)
{
  int itype = t;
  const auto *inserted = static_cast<const double *>(fix->extract("radius", itype));
  return inserted ? *inserted : 0.0;
}

// the fix's global scalar may be added to the potential energy (fix_modify energy yes)
inline void allow_energy_contribution(Fix *fix) { fix->energy_global_flag = 1; }

// the pair's cutoff depends on the atoms' finite sizes
inline void set_finite_cutoff(Pair *pair) { pair->finitecutflag = 1; }

// a size-based (granular) neighbor list; true if it is a newton list (a pair of an owned atom
// and a ghost is listed on one of the two ranks only): with newton on, unless the
// communication is tiled (CommTiled has no variable-size reverse communication, which sends
// a ghost's contact history to its owner), where the list is a newton-off one
inline bool request_size_list(Neighbor *neighbor, Pair *pair, Force *force, Comm *comm)
{
  const bool newton = force->newton_pair != 0 && comm->style == Comm::BRICK;
  neighbor->add_request(pair, NeighConst::REQ_SIZE | (newton ? 0 : NeighConst::REQ_NEWTON_OFF));
  return newton;
}

// reverse communication of a fix's data of any size per atom
inline void reverse_comm_variable(Comm *comm, Fix *fix) { comm->reverse_comm_variable(fix); }

// whether a restart file is written at the end of this step
inline bool restart_written_at(Output *output, bigint step)
{
  return output->restart_flag && output->next_restart == step;
}

// whether a compute of this style is defined
inline bool has_compute_style(Modify *modify, const std::string &style)
{
  return !modify->get_compute_by_style("^" + style + "$").empty();
}

// per-atom arrays of a fix: the atom callbacks, the most values one migrating atom sends, and
// forward communication of `size` values per atom
constexpr int ATOM_GROW = Atom::GROW;
constexpr int ATOM_RESTART = Atom::RESTART;
inline void set_maxexchange(Fix *fix, Comm *, int size) { fix->maxexchange = size; }
inline void forward_comm(Comm *comm, Fix *fix, int size) { comm->forward_comm(fix, size); }

// local atom i removed (fix hsdem's merged atoms): the last local atom moves into its place,
// every per-atom array the atom style registers, the custom ones of fix property/atom, and
// those of fixes; the caller rebuilds the atom map unless its style is ATOM_MAP_NONE
constexpr int ATOM_MAP_NONE = Atom::MAP_NONE;
namespace detail {
template <typename T> void move_row(const Atom::PerAtom &field, int from, int to)
{
  if (field.cols == 0) {
    T *a = *static_cast<T **>(field.address);
    if (a) a[to] = a[from];
  } else {
    T **a = *static_cast<T ***>(field.address);
    if (a) std::copy(a[from], a[from] + field.cols, a[to]);
  }
}
}    // namespace detail
inline void remove_local_atom(LAMMPS *lmp, int i)
{
  Atom *atom = lmp->atom;
  const int last = atom->nlocal - 1;
  if (i != last) {
    for (const auto &field : atom->peratom) {
      if (field.cols < 0) continue;    // variable length (topology): not in sphere styles
      if (field.datatype == Atom::DOUBLE) detail::move_row<double>(field, last, i);
      else if (field.datatype == Atom::INT) detail::move_row<int>(field, last, i);
      else if (field.datatype == Atom::BIGINT) detail::move_row<bigint>(field, last, i);
    }
    for (int k = 0; k < atom->nivector; k++)
      if (atom->ivector[k]) atom->ivector[k][i] = atom->ivector[k][last];
    for (int k = 0; k < atom->ndvector; k++)
      if (atom->dvector[k]) atom->dvector[k][i] = atom->dvector[k][last];
    for (int k = 0; k < atom->niarray; k++)
      if (atom->iarray[k])
        std::copy(atom->iarray[k][last], atom->iarray[k][last] + atom->icols[k], atom->iarray[k][i]);
    for (int k = 0; k < atom->ndarray; k++)
      if (atom->darray[k])
        std::copy(atom->darray[k][last], atom->darray[k][last] + atom->dcols[k], atom->darray[k][i]);
    for (int k = 0; k < atom->nextra_grow; k++)
      lmp->modify->fix[atom->extra_grow[k]]->copy_arrays(last, i, 1);
  }
  atom->nlocal--;
}

// error->one, whose message LAMMPS prints only on a rank with a screen (rank 0): a rank without
// one writes it to stderr first, so that it is not lost when the job aborts.
template <typename... Args>
[[noreturn]] void error_one(LAMMPS *lmp, const std::string &file, int line,
                            const std::string &format, Args &&...args)
{
  const std::string message = fmt::format(fmt::runtime(format), std::forward<Args>(args)...);
  if (!lmp->screen) {
    fprintf(stderr, "ERROR on proc %d: %s\n", lmp->comm->me, message.c_str());
    fflush(stderr);
  }
  lmp->error->one(file, line, message);
}

}    // namespace pkdcompat
}    // namespace LAMMPS_NS

#endif
#endif
