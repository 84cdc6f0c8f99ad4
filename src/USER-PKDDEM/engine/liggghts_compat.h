/* pkddem: LIGGGHTS 3.8's side of engine_compat.h (LAMMPS's, lammps_compat.h, is beside it),
   which includes it when PKDDEM_LIGGGHTS=1. LIGGGHTS's API is LAMMPS's of about 2013; this
   header gives the shared adapters (src/USER-PKDDEM/pair_ssdem.*, fix_ssdem_state.*, fix_wall_pkd.*,
   fix_gravity_tree.*, fix_hsdem.*) the modern names they use:
   - utils::numeric / inumeric / logical / bounds / sfread / get_potential_file_path /
     getsyserror;
   - FmtError: error->all(FLERR, "... {} ...", args...) with fmt-style "{}" and "{:.6g}" fields,
     for an adapter class that declares `FmtError error{Pointers::error};` (it hides the
     engine's plain Error pointer);
   - pkdcompat::, the engine calls engine_compat.h names for LAMMPS: fixes by ID, made from one
     command line, the fix list, inserted radii, the neighbor request, fix communication, the
     removal of a local atom.
   Engine-free code stays in src/USER-PKDDEM/core; nothing of the physics is here. */
#ifndef PKDDEM_LIGGGHTS_COMPAT_H
#define PKDDEM_LIGGGHTS_COMPAT_H

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "compute.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "pair.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace LAMMPS_NS {
namespace pkdcompat {

// "{}" and "{:SPEC}" fields, SPEC one of .Ng .Ne .Nf (N digits): enough for pkddem's messages.
template <typename T> void format_value(std::ostringstream &out, const std::string &spec, const T &v)
{
  std::ostringstream one;
  if (!spec.empty() && spec[0] == '.') {
    const int digits = std::atoi(spec.c_str() + 1);
    const char kind = spec.back();
    if (kind == 'f') one << std::fixed;
    else if (kind == 'e') one << std::scientific;
    one << std::setprecision(digits);
  }
  one << v;
  out << one.str();
}

inline void format_rest(std::ostringstream &out, const char *fmt)
{
  for (const char *c = fmt; *c; c++) {
    if (c[0] == '{' && c[1] == '}') { out << "{}"; c++; continue; }
    out << *c;
  }
}

template <typename T, typename... Rest>
void format_rest(std::ostringstream &out, const char *fmt, const T &v, const Rest &...rest)
{
  for (const char *c = fmt; *c; c++) {
    if (*c == '{') {
      const char *close = std::strchr(c, '}');
      if (close) {
        std::string spec(c + 1, close);
        if (!spec.empty() && spec[0] == ':') spec.erase(0, 1);
        format_value(out, spec, v);
        format_rest(out, close + 1, rest...);
        return;
      }
    }
    out << *c;
  }
}

template <typename... Args> std::string format(const char *fmt, const Args &...args)
{
  std::ostringstream out;
  format_rest(out, fmt, args...);
  return out.str();
}

// error->one with fmt-style fields; the message also goes to stderr, since Error::one prints
// only on a rank with a screen and the job aborts at once.
template <typename... Args>
[[noreturn]] void error_one(LAMMPS *lmp, const char *file, int line, const char *fmt,
                            const Args &...args)
{
  const std::string message = format(fmt, args...);
  int me = 0;
  MPI_Comm_rank(lmp->world, &me);
  fprintf(stderr, "ERROR on proc %d: %s\n", me, message.c_str());
  fflush(stderr);
  lmp->error->one(file, line, message.c_str());
  std::exit(1);
}

}    // namespace pkdcompat

// error->all(FLERR, "fmt", args...) on the engine's Error. Declared in an adapter class as
//   FmtError error{Pointers::error};
class FmtError {
 public:
  explicit FmtError(Error *&e) : e_(e) {}
  FmtError *operator->() { return this; }
  const FmtError *operator->() const { return this; }
  template <typename... Args>
  [[noreturn]] void all(const char *file, int line, const char *fmt, const Args &...args) const
  {
    e_->all(file, line, pkdcompat::format(fmt, args...).c_str());
    std::exit(1);
  }
  template <typename... Args>
  [[noreturn]] void one(const char *file, int line, const char *fmt, const Args &...args) const
  {
    e_->one(file, line, pkdcompat::format(fmt, args...).c_str());
    std::exit(1);
  }
  template <typename... Args>
  void warning(const char *file, int line, const char *fmt, const Args &...args) const
  {
    e_->warning(file, line, pkdcompat::format(fmt, args...).c_str());
  }
  Error *engine() const { return e_; }

 private:
  Error *&e_;
};

namespace utils {

inline double numeric(const char *file, int line, const std::string &str, bool, LAMMPS *lmp)
{
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(str.c_str(), &end);
  if (str.empty() || *end != '\0' || errno == ERANGE)
    lmp->error->all(file, line, pkdcompat::format("Expected floating point parameter instead of "
                                                  "{} in input script or data file", str).c_str());
  return v;
}

inline int inumeric(const char *file, int line, const std::string &str, bool, LAMMPS *lmp)
{
  char *end = nullptr;
  errno = 0;
  const long v = std::strtol(str.c_str(), &end, 10);
  if (str.empty() || *end != '\0' || errno == ERANGE || v < INT_MIN || v > INT_MAX)
    lmp->error->all(file, line, pkdcompat::format("Expected integer parameter instead of {} in "
                                                  "input script or data file", str).c_str());
  return static_cast<int>(v);
}

inline int logical(const char *file, int line, const std::string &str, bool, LAMMPS *lmp)
{
  if (str == "yes" || str == "on" || str == "true" || str == "1") return 1;
  if (str == "no" || str == "off" || str == "false" || str == "0") return 0;
  lmp->error->all(file, line, pkdcompat::format("Expected boolean parameter instead of {} in "
                                                "input script", str).c_str());
  return 0;
}

// "N", "*", "N*", "*N", "M*N" -> [lo, hi] within [nmin, nmax]
inline void bounds(const char *file, int line, const std::string &str, int nmin, int nmax,
                   int &lo, int &hi, const FmtError &error)
{
  const size_t star = str.find('*');
  auto to_int = [&](const std::string &s, int dflt) {
    if (s.empty()) return dflt;
    char *end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (*end != '\0') error->all(file, line, "Invalid type range {}", str);
    return static_cast<int>(v);
  };
  if (star == std::string::npos) {
    lo = hi = to_int(str, -1);
  } else {
    lo = to_int(str.substr(0, star), nmin);
    hi = to_int(str.substr(star + 1), nmax);
  }
  if (lo < nmin || hi > nmax || lo > hi)
    error->all(file, line, "Numeric index {} is out of bounds ({}-{})", str, nmin, nmax);
}

inline void sfread(const char *file, int line, void *ptr, size_t size, size_t num, FILE *fp,
                   const char *, const FmtError &error)
{
  if (fread(ptr, size, num, fp) != num) error->one(file, line, "Unexpected end of restart file");
}

// The file as named, else in the folder of $LAMMPS_POTENTIALS (as LAMMPS looks it up), or "".
inline std::string get_potential_file_path(const std::string &name)
{
  auto readable = [](const std::string &p) {
    FILE *fp = std::fopen(p.c_str(), "r");
    if (fp) std::fclose(fp);
    return fp != nullptr;
  };
  if (readable(name)) return name;
  const char *dir = std::getenv("LAMMPS_POTENTIALS");
  if (dir && *dir) {
    const std::string base = name.substr(name.find_last_of('/') + 1);
    const std::string p = std::string(dir) + "/" + base;
    if (readable(p)) return p;
  }
  return "";
}

// the text of errno, as LAMMPS's utils::getsyserror
inline std::string getsyserror() { return std::strerror(errno); }

}    // namespace utils

namespace pkdcompat {

// fixes: by ID, all of them, and one made from "ID group style args..."
inline Fix *get_fix_by_id(Modify *modify, const std::string &id)
{
  const int i = modify->find_fix(id.c_str());
  return i < 0 ? nullptr : modify->fix[i];
}
inline void delete_fix(Modify *modify, const std::string &id) { modify->delete_fix(id.c_str()); }
inline std::vector<Fix *> fix_list(Modify *modify)
{
  return std::vector<Fix *>(modify->fix, modify->fix + modify->nfix);
}

inline Fix *add_fix(Modify *modify, const std::string &line)
{
  std::istringstream words(line);
  std::vector<std::string> w;
  for (std::string s; words >> s;) w.push_back(s);
  std::vector<char *> argv;
  for (std::string &s : w) argv.push_back(&s[0]);
  modify->add_fix(static_cast<int>(argv.size()), argv.data());
  return get_fix_by_id(modify, w[0]);
}

// LIGGGHTS has no DUMMY fix to hold a place in the fix list: the fix is appended when made
inline void add_placeholder_fix(Modify *, const std::string &) {}
inline Fix *replace_fix(Modify *modify, const std::string &, const std::string &line)
{
  return add_fix(modify, line);
}

// the largest radius of type t that a fix will insert, or 0: LIGGGHTS's insertion fixes
// (fix insert/*) report it as max_rad(t), others as LAMMPS's do
inline double inserted_radius(Fix *fix, int t)
{
  int itype = t;
  const auto *inserted = static_cast<const double *>(fix->extract("radius", itype));
  return std::max(inserted ? *inserted : 0.0, fix->max_rad(t));
}

// any LIGGGHTS fix's scalar may be added to the potential energy (fix_modify energy yes)
inline void allow_energy_contribution(Fix *) {}

// (LIGGGHTS's Pair has no finitecutflag)
inline void set_finite_cutoff(Pair *) {}

// LIGGGHTS's granular (size-based) lists follow the global newton setting only: with 'newton
// off' a granular list, else a half list with newton off (type-based cutoffs). Never a newton
// list (false): the contact history would need a reverse communication LIGGGHTS 3.8 lacks.
inline bool request_size_list(Neighbor *neighbor, Pair *pair, Force *force, Comm *)
{
  const int irequest = neighbor->request(pair);    // (it may move the array of requests)
  NeighRequest *request = neighbor->requests[irequest];
  if (force->newton_pair == 0) {
    request->half = 0;
    request->gran = 1;
  } else {
    request->newton = 2;
  }
  return false;
}

inline void reverse_comm_variable(Comm *, Fix *) {}    // (no newton lists: never called)

// LIGGGHTS's Output keeps its restart steps private: any step may write one
inline bool restart_written_at(Output *, bigint) { return true; }

inline bool has_compute_style(Modify *modify, const std::string &style)
{
  for (int i = 0; i < modify->ncompute; i++)
    if (style == modify->compute[i]->style) return true;
  return false;
}

// atom callbacks are numbered; the exchange buffer is sized by the largest a fix ever asked
// for; forward_comm_fix sends the fix's comm_forward values per atom
constexpr int ATOM_GROW = 0;
constexpr int ATOM_RESTART = 1;
inline void set_maxexchange(Fix *, Comm *comm, int size)
{
  comm->maxexchange_fix = std::max(comm->maxexchange_fix, size);
}
inline void forward_comm(Comm *comm, Fix *fix, int size)
{
  const int all = fix->comm_forward;
  fix->comm_forward = size;
  comm->forward_comm_fix(fix);
  fix->comm_forward = all;
}

// local atom i removed (fix hsdem's merged atoms): the last local atom moves into its place
// through the atom style's copy, which also copies the arrays of every fix with a grow callback
// (fix property/atom's included); the caller rebuilds the atom map unless its style is
// ATOM_MAP_NONE (0)
constexpr int ATOM_MAP_NONE = 0;
inline void remove_local_atom(LAMMPS *lmp, int i)
{
  Atom *atom = lmp->atom;
  const int last = atom->nlocal - 1;
  if (i != last) atom->avec->copy(last, i, 1);
  atom->nlocal--;
}

}    // namespace pkdcompat
}    // namespace LAMMPS_NS

#endif
