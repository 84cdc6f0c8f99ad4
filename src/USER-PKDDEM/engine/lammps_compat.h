/* pkddem: LAMMPS's side of engine_compat.h (the LIGGGHTS side, liggghts_compat.h, is beside
   it): each pkdcompat:: function is the member call it names, in the form of the LAMMPS being
   built against. Releases after 29 Sep 2021 replaced several of these calls; the form these
   headers have is told by PKDDEM_HAS_<API> (1: the newer form, as in the 22 Jul 2025 wheel; 0:
   the older, as in 29 Sep 2021), which cmake/PkddemLammps.cmake finds by compiling a line of
   each against the headers. */
#ifndef PKDDEM_LAMMPS_COMPAT_H
#define PKDDEM_LAMMPS_COMPAT_H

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

// Without CMake's checks (a hand-made build), the newer forms: those of the wheel.
#ifndef PKDDEM_HAS_ADD_REQUEST
#define PKDDEM_HAS_ADD_REQUEST 1
#endif
#ifndef PKDDEM_HAS_GET_FIX_BY_ID
#define PKDDEM_HAS_GET_FIX_BY_ID 1
#endif
#ifndef PKDDEM_HAS_GET_FIX_LIST
#define PKDDEM_HAS_GET_FIX_LIST 1
#endif
#ifndef PKDDEM_HAS_GET_COMPUTE_BY_STYLE
#define PKDDEM_HAS_GET_COMPUTE_BY_STYLE 1
#endif
#ifndef PKDDEM_HAS_COMM_BRICK
#define PKDDEM_HAS_COMM_BRICK 1
#endif
#ifndef PKDDEM_HAS_FORWARD_COMM_OVERLOADS
#define PKDDEM_HAS_FORWARD_COMM_OVERLOADS 1
#endif
#ifndef PKDDEM_HAS_REVERSE_COMM_VARIABLE
#define PKDDEM_HAS_REVERSE_COMM_VARIABLE 1
#endif
#ifndef PKDDEM_HAS_PERATOM_VECTOR
#define PKDDEM_HAS_PERATOM_VECTOR 1
#endif
#ifndef PKDDEM_HAS_UTILS_STRING_NUMERIC
#define PKDDEM_HAS_UTILS_STRING_NUMERIC 1
#endif
#ifndef PKDDEM_HAS_UTILS_LOGICAL
#define PKDDEM_HAS_UTILS_LOGICAL 1
#endif

#if !PKDDEM_HAS_ADD_REQUEST
#include "neigh_request.h"
#endif

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace LAMMPS_NS {
class Force;

// The utils:: conveniences the adapters call that older LAMMPS lacks: numbers from a
// std::string (29 Sep 2021 reads them from a const char * only), and yes/no words.
namespace utils {
#if !PKDDEM_HAS_UTILS_STRING_NUMERIC
inline double numeric(const char *file, int line, const std::string &str, bool do_abort,
                      LAMMPS *lmp)
{
  return numeric(file, line, str.c_str(), do_abort, lmp);
}
inline int inumeric(const char *file, int line, const std::string &str, bool do_abort,
                    LAMMPS *lmp)
{
  return inumeric(file, line, str.c_str(), do_abort, lmp);
}
#endif
#if !PKDDEM_HAS_UTILS_LOGICAL
// 1 for yes/on/true/1, 0 for no/off/false/0, else an error, as the newer utils::logical
inline int logical(const char *file, int line, const std::string &str, bool do_abort,
                   LAMMPS *lmp)
{
  if (str == "yes" || str == "on" || str == "true" || str == "1") return 1;
  if (str == "no" || str == "off" || str == "false" || str == "0") return 0;
  const std::string message =
      "Expected boolean parameter instead of '" + str + "' in input script or data file";
  if (do_abort) lmp->error->one(file, line, message);
  lmp->error->all(file, line, message);
}
#endif
}    // namespace utils

namespace pkdcompat {

// a format string known only at run time (fmt 8 and later ask to say so; 29 Sep 2021 has fmt 7)
#if FMT_VERSION >= 80000
inline auto runtime_format(const std::string &format) { return fmt::runtime(format); }
#else
inline const std::string &runtime_format(const std::string &format) { return format; }
#endif

// fixes: by ID, all of them, a DUMMY fix holding a place in the fix list and its replacement
#if PKDDEM_HAS_GET_FIX_BY_ID
inline Fix *get_fix_by_id(Modify *modify, const std::string &id)
{
  return modify->get_fix_by_id(id);
}
#else
inline Fix *get_fix_by_id(Modify *modify, const std::string &id)
{
  const int i = modify->find_fix(id);
  return i < 0 ? nullptr : modify->fix[i];
}
#endif
inline void delete_fix(Modify *modify, const std::string &id) { modify->delete_fix(id); }
#if PKDDEM_HAS_GET_FIX_LIST
inline const std::vector<Fix *> &fix_list(Modify *modify) { return modify->get_fix_list(); }
#else
inline std::vector<Fix *> fix_list(Modify *modify)
{
  return std::vector<Fix *>(modify->fix, modify->fix + modify->nfix);
}
#endif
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
#if PKDDEM_HAS_COMM_BRICK
  const bool brick = comm->style == Comm::BRICK;
#else
  const bool brick = comm->style == 0;    // (0: brick, 1: tiled)
#endif
  const bool newton = force->newton_pair != 0 && brick;
#if PKDDEM_HAS_ADD_REQUEST
  neighbor->add_request(pair, NeighConst::REQ_SIZE | (newton ? 0 : NeighConst::REQ_NEWTON_OFF));
#else
  // (instance 0: instance_me is protected there; it tells apart only a style used twice in
  // pair hybrid)
  const int irequest = neighbor->request(pair);
  NeighRequest *request = neighbor->requests[irequest];
  request->size = 1;
  if (!newton) request->newton = 2;    // (2: newton off, whatever the pair's setting)
#endif
  return newton;
}

// reverse communication of a fix's data of any size per atom
#if PKDDEM_HAS_REVERSE_COMM_VARIABLE
inline void reverse_comm_variable(Comm *comm, Fix *fix) { comm->reverse_comm_variable(fix); }
#else
inline void reverse_comm_variable(Comm *comm, Fix *fix) { comm->reverse_comm_fix_variable(fix); }
#endif

// whether a restart file is written at the end of this step
inline bool restart_written_at(Output *output, bigint step)
{
  return output->restart_flag && output->next_restart == step;
}

// whether a compute of this style is defined
inline bool has_compute_style(Modify *modify, const std::string &style)
{
#if PKDDEM_HAS_GET_COMPUTE_BY_STYLE
  return !modify->get_compute_by_style("^" + style + "$").empty();
#else
  return modify->find_compute_by_style(style.c_str()) >= 0;    // (the style as named)
#endif
}

// per-atom arrays of a fix: the atom callbacks, the most values one migrating atom sends, and
// forward communication of `size` values per atom (a pair's: its comm_forward values)
constexpr int ATOM_GROW = Atom::GROW;
constexpr int ATOM_RESTART = Atom::RESTART;
inline void set_maxexchange(Fix *fix, Comm *, int size) { fix->maxexchange = size; }
#if PKDDEM_HAS_FORWARD_COMM_OVERLOADS
inline void forward_comm(Comm *comm, Fix *fix, int size) { comm->forward_comm(fix, size); }
inline void forward_comm(Comm *comm, Pair *pair) { comm->forward_comm(pair); }
#else
inline void forward_comm(Comm *comm, Fix *fix, int size) { comm->forward_comm_fix(fix, size); }
inline void forward_comm(Comm *comm, Pair *pair) { comm->forward_comm_pair(pair); }
#endif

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
#if PKDDEM_HAS_PERATOM_VECTOR
    const int nperatom = static_cast<int>(atom->peratom.size());
#else
    const int nperatom = atom->nperatom;
#endif
    for (int k = 0; k < nperatom; k++) {
      const Atom::PerAtom &field = atom->peratom[k];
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

// error->one, whose message a rank without a screen would not print: such a rank writes it to
// stderr. On any rank but 0 the message is then flushed and given a moment to reach the
// launcher before the abort tears the job down (without the wait MPICH lost it in about 1 run
// in 20 under load).
template <typename... Args>
[[noreturn]] void error_one(LAMMPS *lmp, const std::string &file, int line,
                            const std::string &format, Args &&...args)
{
  const std::string message = fmt::format(runtime_format(format), std::forward<Args>(args)...);
  if (!lmp->screen) fprintf(stderr, "ERROR on proc %d: %s\n", lmp->comm->me, message.c_str());
  try {
    lmp->error->one(file, line, message);
  } catch (...) {
    if (lmp->comm->me != 0) {
      if (lmp->screen) fflush(lmp->screen);
      fflush(stdout);
      fflush(stderr);
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    throw;
  }
}

}    // namespace pkdcompat
}    // namespace LAMMPS_NS

#endif
