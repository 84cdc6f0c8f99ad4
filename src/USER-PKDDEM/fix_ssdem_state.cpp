/* pkddem: fix PKDDEM/SSDEM/STATE (internal, created by pair_style ssdem). */

#include "fix_ssdem_state.h"

#include "pair_ssdem.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"

#include <algorithm>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;

FixSsdemState::FixSsdemState(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pair(nullptr), store(pkddem::SsdemHistory::size), velocities(nullptr),
    comm_first(0), comm_count(0)
{
  if (narg != 3)
    error->all(FLERR, "Fix {} is internal to pair_style ssdem: takes no arguments", STYLE);
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange_dynamic = 1;
  maxexchange = NCOLUMNS + 1;
  comm_forward = PREDICTED + 6;    // at most the drift and predicted columns
  grow_arrays(atom->nmax);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixSsdemState::~FixSsdemState()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(velocities);
}

int FixSsdemState::setmask()
{
  return PRE_EXCHANGE | MIN_PRE_EXCHANGE | POST_NEIGHBOR | MIN_POST_NEIGHBOR | PRE_FORCE |
      END_OF_STEP | POST_RUN;
}

// Only for the pair style that created this fix, while it is the active one, and only for
// what its terms need: a scene without friction or damping pays for neither.
bool FixSsdemState::keeps_history() const
{
  return pair && force->pair == pair && pair->terms_need_history();
}

bool FixSsdemState::predicts() const
{
  return pair && force->pair == pair && pair->terms_need_prediction();
}

/* ---------------------------------------------------------------------- */

void FixSsdemState::save_history()
{
  if (!keeps_history()) return;
  pair->save_history(store);
  maxexchange = NCOLUMNS + store.max_packed_size(atom->nlocal);
}

// before atoms migrate, the list's slots are copied to the atoms that travel
void FixSsdemState::pre_exchange() { save_history(); }

void FixSsdemState::post_neighbor()
{
  if (keeps_history()) pair->load_history(store);
}

// between runs (write_restart, changes to atoms) the atoms must hold the history
void FixSsdemState::post_run() { save_history(); }

/* ----------------------------------------------------------------------
   velocity prediction. end_of_step records v(t). pre_force, with v = v(t+h/2), takes it as
   the drift velocity and predicts v(t+h) = v(t+h/2) + (h/2) a(t) = 2 v(t+h/2) - v(t).
   Setup: an atom whose velocity is still the one recorded at the end of the last step (a
   run break, or read_restart) gets the last step's drift and predicted velocities back, so
   that the setup forces are the last step's; any other atom (a first run, velocities set
   between runs) takes its velocity as it is for both.
------------------------------------------------------------------------- */

void FixSsdemState::record_end_velocities()
{
  double **v = atom->v, **omega = atom->omega;
  for (int i = 0; i < atom->nlocal; i++) {
    std::copy(v[i], v[i] + 3, velocities[i] + END);
    std::copy(omega[i], omega[i] + 3, velocities[i] + END + 3);
  }
}

void FixSsdemState::setup_pre_force(int)
{
  if (!predicts()) return;
  double **v = atom->v, **omega = atom->omega;
  for (int i = 0; i < atom->nlocal; i++) {
    double *c = velocities[i];
    const bool continues = std::equal(v[i], v[i] + 3, c + END) &&
        std::equal(omega[i], omega[i] + 3, c + END + 3);
    if (!continues) {
      for (int col : {DRIFT, PREDICTED}) {
        std::copy(v[i], v[i] + 3, c + col);
        std::copy(omega[i], omega[i] + 3, c + col + 3);
      }
    }
  }
  comm_first = DRIFT;
  comm_count = PREDICTED + 6;
  comm->forward_comm(this);
}

void FixSsdemState::setup(int)
{
  if (predicts()) record_end_velocities();
}

void FixSsdemState::pre_force(int)
{
  if (!predicts()) return;
  double **v = atom->v, **omega = atom->omega;
  for (int i = 0; i < atom->nlocal; i++) {
    double *c = velocities[i];
    // kept for a later setup only: this step's forces read the drift velocities from atom->v
    std::copy(v[i], v[i] + 3, c + DRIFT);
    std::copy(omega[i], omega[i] + 3, c + DRIFT + 3);
    for (int k = 0; k < 3; k++) {
      c[PREDICTED + k] = 2.0 * v[i][k] - c[END + k];
      c[PREDICTED + 3 + k] = 2.0 * omega[i][k] - c[END + 3 + k];
    }
  }
  comm_first = PREDICTED;
  comm_count = 6;
  comm->forward_comm(this, comm_count);
}

void FixSsdemState::end_of_step()
{
  if (predicts()) record_end_velocities();
}

int FixSsdemState::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const double *c = velocities[list[k]] + comm_first;
    for (int col = 0; col < comm_count; col++) buf[m++] = c[col];
  }
  return m;
}

void FixSsdemState::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    double *c = velocities[i] + comm_first;
    for (int col = 0; col < comm_count; col++) c[col] = buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

double FixSsdemState::memory_usage()
{
  double bytes = static_cast<double>(atom->nmax) * NCOLUMNS * sizeof(double);
  for (int i = 0; i < store.size(); i++) bytes += store.packed_size(i) * sizeof(double);
  return bytes;
}

void FixSsdemState::grow_arrays(int nmax)
{
  store.resize(nmax);
  memory->grow(velocities, nmax, NCOLUMNS, "ssdem:velocities");
}

void FixSsdemState::copy_arrays(int i, int j, int)
{
  store.copy(i, j);
  std::copy(velocities[i], velocities[i] + NCOLUMNS, velocities[j]);
}

// a new atom: no contacts, and no velocity recorded (NaN equals no velocity, so the next
// setup takes the atom's own)
void FixSsdemState::set_arrays(int i)
{
  store.clear(i);
  std::fill(velocities[i], velocities[i] + NCOLUMNS, std::numeric_limits<double>::quiet_NaN());
}

int FixSsdemState::pack_exchange(int i, double *buf)
{
  std::copy(velocities[i], velocities[i] + NCOLUMNS, buf);
  return NCOLUMNS + store.pack(i, buf + NCOLUMNS);
}

int FixSsdemState::unpack_exchange(int nlocal, double *buf)
{
  std::copy(buf, buf + NCOLUMNS, velocities[nlocal]);
  return NCOLUMNS + store.unpack(nlocal, buf + NCOLUMNS);
}

/* restart: velocities and contact history. The first value of each atom's block is the
   block's length, as LAMMPS expects. A restart written in the middle of a run takes the
   slots first (atoms have not moved since the last neighbor build). */

int FixSsdemState::pack_restart(int i, double *buf)
{
  if (keeps_history() && pair->history_is_newer()) save_history();
  const int size = size_restart(i);
  buf[0] = size;
  std::copy(velocities[i], velocities[i] + NCOLUMNS, buf + 1);
  store.pack(i, buf + 1 + NCOLUMNS);
  return size;
}

void FixSsdemState::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const double *block = &extra[nlocal][m + 1];
  std::copy(block, block + NCOLUMNS, velocities[nlocal]);
  store.unpack(nlocal, block + NCOLUMNS);
}

int FixSsdemState::size_restart(int i)
{
  if (keeps_history() && pair->history_is_newer()) save_history();
  return 1 + NCOLUMNS + store.packed_size(i);
}

int FixSsdemState::maxsize_restart()
{
  if (keeps_history() && pair->history_is_newer()) save_history();
  return 1 + NCOLUMNS + store.max_packed_size(atom->nlocal);
}
