/* pkddem: fix PKDDEM/SSDEM/HISTORY (internal, created by pair_style ssdem). */

#include "fix_ssdem_history.h"

#include "pair_ssdem.h"

#include "atom.h"
#include "error.h"
#include "force.h"

#include <algorithm>

using namespace LAMMPS_NS;
using namespace FixConst;

FixSsdemHistory::FixSsdemHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pair(nullptr), store(pkddem::SsdemHistory::size)
{
  if (narg != 3) error->all(FLERR, "Fix {} is internal to pair_style ssdem: takes no arguments",
                            STYLE);
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange_dynamic = 1;
  maxexchange = 1;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixSsdemHistory::~FixSsdemHistory()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
}

int FixSsdemHistory::setmask()
{
  return PRE_EXCHANGE | MIN_PRE_EXCHANGE | POST_NEIGHBOR | MIN_POST_NEIGHBOR | POST_RUN;
}

// Only while the pair style that created this fix is the active one and keeps history.
bool FixSsdemHistory::active() const
{
  return pair && force->pair == pair && pair->terms_need_history();
}

void FixSsdemHistory::save()
{
  if (!active()) return;
  pair->save_history(store);
  maxexchange = store.max_packed_size(atom->nlocal);
}

// before atoms migrate, the list's slots are copied to the atoms that travel
void FixSsdemHistory::pre_exchange() { save(); }

void FixSsdemHistory::post_neighbor()
{
  if (active()) pair->load_history(store);
}

// between runs (write_restart, changes to atoms) the atoms must hold the history
void FixSsdemHistory::post_run() { save(); }

/* ---------------------------------------------------------------------- */

double FixSsdemHistory::memory_usage()
{
  double bytes = 0.0;
  for (int i = 0; i < store.size(); i++) bytes += store.packed_size(i) * sizeof(double);
  return bytes;
}

void FixSsdemHistory::grow_arrays(int nmax) { store.resize(nmax); }

void FixSsdemHistory::copy_arrays(int i, int j, int) { store.copy(i, j); }

void FixSsdemHistory::set_arrays(int i) { store.clear(i); }

int FixSsdemHistory::pack_exchange(int i, double *buf) { return store.pack(i, buf); }

int FixSsdemHistory::unpack_exchange(int nlocal, double *buf) { return store.unpack(nlocal, buf); }

/* restart: the first value of each atom's block is the block's length, as LAMMPS expects.
   A restart written in the middle of a run takes the slots first (atoms have not moved). */

int FixSsdemHistory::pack_restart(int i, double *buf)
{
  if (active() && pair->history_is_newer()) save();
  buf[0] = store.packed_size(i) + 1;
  store.pack(i, buf + 1);
  return store.packed_size(i) + 1;
}

void FixSsdemHistory::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  store.unpack(nlocal, &extra[nlocal][m + 1]);
}

int FixSsdemHistory::size_restart(int i)
{
  if (active() && pair->history_is_newer()) save();
  return store.packed_size(i) + 1;
}

int FixSsdemHistory::maxsize_restart()
{
  if (active() && pair->history_is_newer()) save();
  return store.max_packed_size(atom->nlocal) + 1;
}
