/* pkddem: fix PKDDEM/SSDEM/STATE (internal, created by pair_style ssdem). */

#include "fix_ssdem_state.h"

#include "pair_ssdem.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"

#include <algorithm>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr int NRATE = 6;    // vx vy vz wx wy wz

FixSsdemState::FixSsdemState(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pair(nullptr), store(pkddem::SsdemHistory::size),
    rate_velocity(nullptr)
{
  if (narg != 3)
    error->all(FLERR, "Fix {} is internal to pair_style ssdem: takes no arguments", STYLE);
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange_dynamic = 1;
  maxexchange = NRATE + 1;
  comm_forward = NRATE;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixSsdemState::~FixSsdemState()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(rate_velocity);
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
  maxexchange = NRATE + store.max_packed_size(atom->nlocal);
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
   velocity prediction: end_of_step records v(t); pre_force, with v = v(t+h/2),
   predicts v(t+h) = v(t+h/2) + (h/2) a(t) = 2 v(t+h/2) - v(t) and sends it to ghosts.
   Setup forces use the velocities as they are, which are full-step ones.
------------------------------------------------------------------------- */

void FixSsdemState::record_end_velocities()
{
  double **v = atom->v, **omega = atom->omega;
  for (int i = 0; i < atom->nlocal; i++) {
    std::copy(v[i], v[i] + 3, rate_velocity[i]);
    std::copy(omega[i], omega[i] + 3, rate_velocity[i] + 3);
  }
}

void FixSsdemState::setup_pre_force(int)
{
  if (!predicts()) return;
  record_end_velocities();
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
    double *r = rate_velocity[i];
    for (int k = 0; k < 3; k++) {
      r[k] = 2.0 * v[i][k] - r[k];
      r[k + 3] = 2.0 * omega[i][k] - r[k + 3];
    }
  }
  comm->forward_comm(this);
}

void FixSsdemState::end_of_step()
{
  if (predicts()) record_end_velocities();
}

int FixSsdemState::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int k = 0; k < n; k++)
    for (int c = 0; c < NRATE; c++) buf[m++] = rate_velocity[list[k]][c];
  return m;
}

void FixSsdemState::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int c = 0; c < NRATE; c++) rate_velocity[i][c] = buf[m++];
}

/* ---------------------------------------------------------------------- */

double FixSsdemState::memory_usage()
{
  double bytes = static_cast<double>(atom->nmax) * NRATE * sizeof(double);
  for (int i = 0; i < store.size(); i++) bytes += store.packed_size(i) * sizeof(double);
  return bytes;
}

void FixSsdemState::grow_arrays(int nmax)
{
  store.resize(nmax);
  memory->grow(rate_velocity, nmax, NRATE, "ssdem:rate_velocity");
}

void FixSsdemState::copy_arrays(int i, int j, int)
{
  store.copy(i, j);
  std::copy(rate_velocity[i], rate_velocity[i] + NRATE, rate_velocity[j]);
}

void FixSsdemState::set_arrays(int i)
{
  store.clear(i);
  double **v = atom->v, **omega = atom->omega;    // a new atom: no acceleration known
  std::copy(v[i], v[i] + 3, rate_velocity[i]);
  std::copy(omega[i], omega[i] + 3, rate_velocity[i] + 3);
}

int FixSsdemState::pack_exchange(int i, double *buf)
{
  std::copy(rate_velocity[i], rate_velocity[i] + NRATE, buf);
  return NRATE + store.pack(i, buf + NRATE);
}

int FixSsdemState::unpack_exchange(int nlocal, double *buf)
{
  std::copy(buf, buf + NRATE, rate_velocity[nlocal]);
  return NRATE + store.unpack(nlocal, buf + NRATE);
}

/* restart: the contact history only (setup records the velocities afresh). The first value of
   each atom's block is the block's length, as LAMMPS expects. A restart written in the middle
   of a run takes the slots first (atoms have not moved since the last neighbor build). */

int FixSsdemState::pack_restart(int i, double *buf)
{
  if (keeps_history() && pair->history_is_newer()) save_history();
  buf[0] = store.packed_size(i) + 1;
  store.pack(i, buf + 1);
  return store.packed_size(i) + 1;
}

void FixSsdemState::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  store.unpack(nlocal, &extra[nlocal][m + 1]);
}

int FixSsdemState::size_restart(int i)
{
  if (keeps_history() && pair->history_is_newer()) save_history();
  return store.packed_size(i) + 1;
}

int FixSsdemState::maxsize_restart()
{
  if (keeps_history() && pair->history_is_newer()) save_history();
  return store.max_packed_size(atom->nlocal) + 1;
}
