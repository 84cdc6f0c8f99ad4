/* pkddem: fix PKDDEM/SSDEM/STATE (internal, created by pair_style ssdem), for LAMMPS and
   LIGGGHTS 3.8 (see the header). */

#include "fix_ssdem_state.h"

#include "core/ssdem_types.h"

#include "pair.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "output.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

FixSsdemState::FixSsdemState(LAMMPS *lmp, int narg, char **arg) :
    FixPerAtomState(lmp, narg, arg), owner(nullptr), store(pkddem::SsdemHistory::size), latest(0),
    drift_every_step(true), drift_kept(false), comm_drift(false)
{
  if (narg != 3)
    error->all(FLERR, "Fix {} is internal to pair_style ssdem: takes no arguments", STYLE);
  restart_global = 1;    // the simulation time (write_restart below)
  create_attribute = 1;
#if !PKDDEM_LIGGGHTS
  maxexchange_dynamic = 1;
  maxexchange = 3 * NV + 1;
#endif
  comm_forward = 2 * NV;    // at most drift and end_before()
  attach_per_atom(RestartRecords::Yes);
}

FixSsdemState::~FixSsdemState()
{
  for (VelocityRecord *r : {&drift, &end_vel[0], &end_vel[1]}) {
    memory->destroy(r->v);
    memory->destroy(r->omega);
  }
}

int FixSsdemState::setmask()
{
#if PKDDEM_LIGGGHTS    // no post_neighbor hook in LIGGGHTS (see the header)
  return PRE_EXCHANGE | MIN_PRE_EXCHANGE | PRE_FORCE | END_OF_STEP | POST_RUN;
#else
  return PRE_EXCHANGE | MIN_PRE_EXCHANGE | POST_NEIGHBOR | MIN_POST_NEIGHBOR | PRE_FORCE |
      END_OF_STEP | POST_RUN;
#endif
}

bool FixSsdemState::owned() const { return owner && force->pair == owner->owner_style(); }

// Only for the pair style that created this fix, while it is the active one, and only for
// what its terms need: a scene without friction or damping pays for neither.
bool FixSsdemState::keeps_history() const
{
  return owned() && owner->terms_need_history();
}

bool FixSsdemState::predicts() const
{
  return owned() && owner->terms_need_prediction();
}

/* ---------------------------------------------------------------------- */

void FixSsdemState::save_history()
{
  if (!keeps_history()) return;
  // a newton list holds each contact with a ghost on one rank only: the ghost's entry goes
  // to its owner (collective: every rank makes the same choice), which then holds both atoms'
  if (owner->save_history(store)) {
    pkdcompat::reverse_comm_variable(comm, this);
    for (int i = owner->listed_nlocal(); i < store.size(); i++) store.clear(i);
  }
  // the most one atom sends when it migrates
  pkdcompat::set_maxexchange(this, comm, 3 * NV + store.max_packed_size(atom->nlocal));
}

// before atoms migrate, the list's slots are copied to the atoms that travel; between runs
// (write_restart, changes to atoms) the atoms must hold the history
#if PKDDEM_LIGGGHTS    // no post_neighbor: a new list follows, into which the pair reloads them
void FixSsdemState::pre_exchange()
{
  save_history();
  list_generation++;
}

void FixSsdemState::post_run()
{
  save_history();
  list_generation++;
}
#else
void FixSsdemState::pre_exchange() { save_history(); }

void FixSsdemState::post_neighbor()
{
  if (keeps_history()) owner->load_history(store);
}

void FixSsdemState::post_run() { save_history(); }

// a newton list's ghost history entries, to their owners (appended to the owners' own)
int FixSsdemState::pack_reverse_comm_size(int n, int first)
{
  int size = 0;
  for (int i = first; i < first + n; i++) size += store.packed_size(i);
  return size;
}

int FixSsdemState::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) m += store.pack(i, buf + m);
  return m;
}

void FixSsdemState::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++) m += store.append(list[k], buf + m);
}
#endif

/* ----------------------------------------------------------------------
   velocity prediction. end_of_step records v(t) as end_latest() (the older record becomes
   end_before()). pre_force, with v = v(t+h/2), keeps it as the drift velocity; the forces
   predict v(t+h) = v(t+h/2) + (h/2) a(t) = 2 v(t+h/2) - v(t) from v and end_latest().
   Setup: an atom whose velocity is still the one recorded at the end of the last step (a
   run break, or read_restart) has the last step's drift velocity and end_before(), from
   which the setup forces are the last step's; any other atom (a first run, velocities set
   between runs, a run stopped before its last step by fix halt or a timeout, where the drift
   velocities were not kept) takes its velocity as it is for both, so that its prediction is
   v itself.
------------------------------------------------------------------------- */

// A record of atoms 0..n-1's velocities: copies of atom->v and atom->omega, whole.
static void copy_velocities(int n, double **v, double **omega, FixSsdemState::VelocityRecord &to)
{
  if (n <= 0) return;
  std::memcpy(to.v[0], v[0], 3 * sizeof(double) * n);
  std::memcpy(to.omega[0], omega[0], 3 * sizeof(double) * n);
}

static void copy_velocity(int i, double **v, double **omega, FixSsdemState::VelocityRecord &to)
{
  std::copy(v[i], v[i] + 3, to.v[i]);
  std::copy(omega[i], omega[i] + 3, to.omega[i]);
}

// into the older record, which becomes the latest
void FixSsdemState::record_end_velocities()
{
  latest = 1 - latest;
  copy_velocities(atom->nlocal, atom->v, atom->omega, end_vel[latest]);
}

void FixSsdemState::setup_pre_force(int)
{
  if (owned()) owner->check_timestep();
  if (!predicts()) return;
  double **v = atom->v, **omega = atom->omega;
  const VelocityRecord &end = end_latest();
  VelocityRecord &before = end_vel[1 - latest];
  for (int i = 0; i < atom->nlocal; i++) {
    const bool continues = !std::isnan(drift.v[i][0]) && std::equal(v[i], v[i] + 3, end.v[i]) &&
        std::equal(omega[i], omega[i] + 3, end.omega[i]);
    if (!continues) {
      copy_velocity(i, v, omega, drift);
      copy_velocity(i, v, omega, before);
    }
  }
  // the last step's drift velocities, or this setup's: the first step that needs none
  // empties them, so that a later setup cannot take them for its last step's
  drift_kept = true;
  comm_drift = true;
  pkdcompat::forward_comm(comm, this, 2 * NV);
}

// the end of the setup: v is this step's end for every atom (for a continuing one it already
// was: no swap, end_before() stays the last step's)
void FixSsdemState::setup(int)
{
  if (predicts()) copy_velocities(atom->nlocal, atom->v, atom->omega, end_vel[latest]);
}

void FixSsdemState::init()
{
  drift_every_step = pkdcompat::has_compute_style(modify, "pair/local");
}

// whether a later setup or single() may repeat this step's forces (the same on every rank)
bool FixSsdemState::drift_needed() const
{
  const bigint step = update->ntimestep;
  return drift_every_step || step == update->laststep ||
      pkdcompat::restart_written_at(output, step);
}

void FixSsdemState::pre_force(int)
{
  // after a re-neighboring, atoms may have been inserted, resized or retyped
  if (neighbor->ago == 0 && owned()) owner->check_timestep();
  if (!predicts()) return;
  // kept for a later setup or single() only: this step's forces read the drift velocities
  // from atom->v
  const int nlocal = atom->nlocal;
  if (drift_needed()) {
    copy_velocities(nlocal, atom->v, atom->omega, drift);
    drift_kept = true;
  } else if (drift_kept) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (nlocal > 0) {
      std::fill(drift.v[0], drift.v[0] + 3 * nlocal, nan);
      std::fill(drift.omega[0], drift.omega[0] + 3 * nlocal, nan);
    }
    drift_kept = false;
  }
  comm_drift = false;
  pkdcompat::forward_comm(comm, this, NV);
}

void FixSsdemState::end_of_step()
{
  if (predicts()) record_end_velocities();
  // a restart file is written after this step: a newton list's history is saved here, on
  // every rank (it communicates), not in the first per-atom query of the file's writer
  if (keeps_history() && owner->has_newton_list() && owner->history_is_newer() &&
      pkdcompat::restart_written_at(output, update->ntimestep))
    save_history();
}

// an atom's NV values of a record, v then omega
static double *pack_velocity(const FixSsdemState::VelocityRecord &r, int i, double *buf)
{
  for (int c = 0; c < 3; c++) buf[c] = r.v[i][c];
  for (int c = 0; c < 3; c++) buf[3 + c] = r.omega[i][c];
  return buf + FixSsdemState::NV;
}

static const double *unpack_velocity(FixSsdemState::VelocityRecord &r, int i, const double *buf)
{
  for (int c = 0; c < 3; c++) r.v[i][c] = buf[c];
  for (int c = 0; c < 3; c++) r.omega[i][c] = buf[3 + c];
  return buf + FixSsdemState::NV;
}

int FixSsdemState::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  double *b = buf;
  for (int k = 0; k < n; k++) {
    const int i = list[k];
    if (comm_drift) {
      b = pack_velocity(drift, i, b);
      b = pack_velocity(end_before(), i, b);
    } else {
      b = pack_velocity(end_latest(), i, b);
    }
  }
  return static_cast<int>(b - buf);
}

void FixSsdemState::unpack_forward_comm(int n, int first, double *buf)
{
  const double *b = buf;
  for (int i = first; i < first + n; i++) {
    if (comm_drift) {
      b = unpack_velocity(drift, i, b);
      b = unpack_velocity(end_vel[1 - latest], i, b);
    } else {
      b = unpack_velocity(end_vel[latest], i, b);
    }
  }
}

/* ---------------------------------------------------------------------- */

double FixSsdemState::memory_usage()
{
  double bytes = static_cast<double>(atom->nmax) * 3 * NV * sizeof(double);
  for (int i = 0; i < store.size(); i++) bytes += store.packed_size(i) * sizeof(double);
  return bytes;
}

void FixSsdemState::grow_arrays(int nmax)
{
  store.resize(nmax);
  grow_record(drift, nmax, "ssdem:drift");
  grow_record(end_vel[0], nmax, "ssdem:end_vel0");
  grow_record(end_vel[1], nmax, "ssdem:end_vel1");
}

void FixSsdemState::grow_record(VelocityRecord &r, int nmax, const char *name)
{
  memory->grow(r.v, nmax, 3, (std::string(name) + "_v").c_str());
  memory->grow(r.omega, nmax, 3, (std::string(name) + "_omega").c_str());
}

void FixSsdemState::copy_arrays(int i, int j, int)
{
  store.copy(i, j);
  for (VelocityRecord *r : {&drift, &end_vel[0], &end_vel[1]}) {
    std::copy(r->v[i], r->v[i] + 3, r->v[j]);
    std::copy(r->omega[i], r->omega[i] + 3, r->omega[j]);
  }
}

// a new atom: no contacts, and no velocity recorded (NaN equals no velocity, so the next
// setup takes the atom's own)
void FixSsdemState::set_arrays(int i)
{
  store.clear(i);
  for (VelocityRecord *r : {&drift, &end_vel[0], &end_vel[1]}) {
    std::fill(r->v[i], r->v[i] + 3, std::numeric_limits<double>::quiet_NaN());
    std::fill(r->omega[i], r->omega[i] + 3, std::numeric_limits<double>::quiet_NaN());
  }
}

// in the order drift, end_before(), end_latest(), whichever array holds which (the role is
// the same on every rank, and a restart starts with latest = 0)
int FixSsdemState::pack_velocities(int i, double *buf) const
{
  for (const VelocityRecord *r : {&drift, &end_before(), &end_latest()})
    buf = pack_velocity(*r, i, buf);
  return 3 * NV;
}

int FixSsdemState::unpack_velocities(int i, const double *buf)
{
  for (VelocityRecord *r : {&drift, &end_vel[1 - latest], &end_vel[latest]})
    buf = unpack_velocity(*r, i, buf);
  return 3 * NV;
}

int FixSsdemState::pack_exchange(int i, double *buf)
{
  const int m = pack_velocities(i, buf);
  return m + store.pack(i, buf + m);
}

int FixSsdemState::unpack_exchange(int nlocal, double *buf)
{
  const int m = unpack_velocities(nlocal, buf);
  return m + store.unpack(nlocal, buf + m);
}

/* restart: velocities and contact history. The first value of each atom's block is the
   block's length, as LAMMPS expects. A restart written in the middle of a run takes the
   slots first (atoms have not moved since the last neighbor build). */

int FixSsdemState::pack_restart(int i, double *buf)
{
  if (keeps_history() && owner->history_is_newer()) save_history();
  const int size = size_restart(i);
  buf[0] = size;
  const int m = pack_velocities(i, buf + 1);
  store.pack(i, buf + 1 + m);
  return size;
}

void FixSsdemState::unpack_restart(int nlocal, int nth)
{
  int count = 0;
  const double *block = restart_record(nlocal, nth, count);
  store.unpack(nlocal, block + unpack_velocities(nlocal, block));
}

int FixSsdemState::size_restart(int i)
{
  if (keeps_history() && owner->history_is_newer()) save_history();
  return 1 + 3 * NV + store.packed_size(i);
}

// Both engines write rank 0's answer into the restart file as the width of every atom's
// record, for all ranks: the largest over the ranks (it is called on every rank).
int FixSsdemState::maxsize_restart()
{
  if (keeps_history() && owner->history_is_newer()) save_history();
  const int mine = 1 + 3 * NV + store.max_packed_size(atom->nlocal);
  int all = mine;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MAX, world);
  return all;
}

// The simulation time, into the restart file and set again from it, for the moving walls
// (fix wall/pkd, fix hsdem): LAMMPS 29 Sep 2021's restart files do not carry it (22 Jul 2025's
// do), so there the time starts again at 0 after read_restart, and the walls would jump back
// to where they were at time 0. Where the engine restored it, this sets the same time.
void FixSsdemState::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const double time = pkdcompat::simulation_time(update, update->ntimestep);
  const int size = sizeof(double);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(&time, sizeof(double), 1, fp);
}

void FixSsdemState::restart(char *buf)
{
  double time;
  std::memcpy(&time, buf, sizeof(double));
  update->atime = time;
  update->atimestep = update->ntimestep;
}
