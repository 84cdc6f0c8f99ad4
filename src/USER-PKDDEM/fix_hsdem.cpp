/* pkddem: fix hsdem. Prediction, resolution and the event queue live in core/; this file
   maps LAMMPS (or LIGGGHTS 3.8: PKDDEM_LIGGGHTS, see engine_compat.h) atoms, ranks and
   commands onto them. The rank protocol is described in
   docs/fix_hsdem.md and core/hsdem_drift.h. */

#include "fix_hsdem.h"

#include "fix_wall_pkd.h"

#include "pkddem_citations.h"
#include "pkddem_units.h"

#include "core/hsdem_candidates.h"
#include "core/keyword_list.h"
#include "core/ssdem_material.h"

#include "engine/engine_compat.h"
#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;
using pkddem::HardSphere;
using pkddem::HsdemBodyChange;
using pkddem::HsdemDrift;
using pkddem::HsdemEvent;
using pkddem::Vec3;

namespace {

constexpr double INF = std::numeric_limits<double>::infinity();
constexpr int KEY_SIZE = 5;    // t, smaller tag, larger tag, wall, rank

// Lexicographic minimum of event keys: the earliest event over all ranks, ties broken as
// HsdemDrift orders them, then by rank so that exactly one rank executes it.
void earliest_key(void *in, void *inout, int *len, MPI_Datatype *)
{
  auto *a = static_cast<double *>(in);
  auto *b = static_cast<double *>(inout);
  for (int k = 0; k < *len; k += KEY_SIZE)
    if (std::lexicographical_compare(a + k, a + k + KEY_SIZE, b + k, b + k + KEY_SIZE))
      std::copy(a + k, a + k + KEY_SIZE, b + k);
}


// the keywords of fix hsdem, as docs/fix_hsdem.md lists them
const std::array<std::string, 8> KEYWORDS = {"en",      "et",       "outcome", "G",
                                             "overlap", "collapse", "walls",   "log"};

}    // namespace

/* ----------------------------------------------------------------------
   fix ID group hsdem [en E] [et E] [outcome bounce|merge|merge/escape F] [G value]
       [overlap error|repel|adjust|ignore] [collapse N] [walls WALLFIX ...] [log FILE]
------------------------------------------------------------------------- */

FixHsdem::FixHsdem(LAMMPS *lmp, int narg, char **arg) :
    FixPerAtomState(lmp, narg, arg), x_at_neighboring(nullptr), rmax_all(0.0), cutoff_raised(false),
    reach_warned(false), dead(nullptr), any_dead(false), event_log(nullptr)
{
  pkddem_cite(lmp, cite_pkddem_planetesimals);
  pkddem_cite(lmp, cite_pkddem_hsdem);
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag)
    error->all(FLERR, "Fix hsdem requires atom_style sphere");
  bool have_G = pkddem_gravitational_constant(update->unit_style, options.G);
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (std::find(KEYWORDS.begin(), KEYWORDS.end(), key) == KEYWORDS.end())
      error->all(FLERR, "Fix hsdem: unknown keyword {}; valid keywords: {}", key,
                 pkddem::keyword_list(KEYWORDS));
    if (key == "walls") {
      // walls ID [ID ...]: fix wall/pkd IDs, up to the next keyword
      int last = iarg + 1;
      while (last < narg && pkdcompat::get_fix_by_id(modify, arg[last])) {
        Fix *named = pkdcompat::get_fix_by_id(modify, arg[last]);
        auto *wall = dynamic_cast<FixWallPkd *>(named);
        if (!wall || strcmp(named->style, "wall/pkd") != 0)
          error->all(FLERR, "Fix hsdem: walls: fix {} is not a fix wall/pkd", arg[last]);
        wall_fix_ids.emplace_back(arg[last]);
        wall->make_hard();
        last++;
      }
      if (last == iarg + 1)
        error->all(FLERR, "Fix hsdem: walls needs the IDs of fix wall/pkd commands defined "
                   "before fix hsdem{}",
                   iarg + 1 < narg ? std::string(" (no fix ") + arg[iarg + 1] + ")" : std::string());
      iarg = last - 2;
      continue;
    }
    if (iarg + 1 >= narg) error->all(FLERR, "Fix hsdem: keyword {} needs a value", key);
    const std::string value = arg[iarg + 1];
    if (key == "en" || key == "et") {
      // the hard-sphere rule, which its walls' en and et (fix wall/pkd) obey too
      const double e = utils::numeric(FLERR, value, false, lmp);
      const std::string problem =
          pkddem::restitution_problem(key, e, pkddem::RestitutionLaw::HardSphere);
      if (!problem.empty()) error->all(FLERR, "Fix hsdem: {}", problem);
      (key == "en" ? options.e.en : options.e.et) = e;
    } else if (key == "outcome") {
      if (value == "bounce") {
        options.outcome = pkddem::kHsdemBounce;
      } else if (value == "merge") {
        options.outcome = pkddem::kHsdemMerge;
      } else if (value == "merge/escape") {
        if (iarg + 2 >= narg) error->all(FLERR, "Fix hsdem: outcome merge/escape needs F");
        options.outcome = pkddem::kHsdemMergeEscape;
        options.merge_escape_f = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
        if (!(options.merge_escape_f > 0.0))
          error->all(FLERR, "Fix hsdem: merge/escape F must be > 0, not {}", arg[iarg + 2]);
        iarg++;
      } else {
        error->all(FLERR, "Fix hsdem: outcome must be bounce, merge or merge/escape, not {}",
                   value);
      }
    } else if (key == "G") {
      options.G = utils::numeric(FLERR, value, false, lmp);
      if (!(options.G > 0.0)) error->all(FLERR, "Fix hsdem: G must be > 0, not {}", value);
      have_G = true;
    } else if (key == "overlap") {
      if (value == "error") options.overlap = pkddem::kHsdemOverlapError;
      else if (value == "ignore") options.overlap = pkddem::kHsdemOverlapIgnore;
      else if (value == "repel") options.overlap = pkddem::kHsdemOverlapRepel;
      else if (value == "adjust") options.overlap = pkddem::kHsdemOverlapAdjust;
      else
        error->all(FLERR, "Fix hsdem: overlap must be error, ignore, repel or adjust, not {}",
                   value);
    } else if (key == "log") {
      options.record = true;
      if (comm->me == 0) {
        event_log = fopen(value.c_str(), "w");
        if (!event_log)
          error->one(FLERR, "Fix hsdem: cannot open log file {}: {}", value, utils::getsyserror());
        fprintf(event_log, "# fix hsdem %s: one line per collision\n"
                "# step time kind id1 id2-or-wall normal-approach-speed\n"
                "# kind: bounce, merge (id2 merged into id1), wall (the wall's index, from 1)\n", id);
      }
    } else if (key == "collapse") {
      options.max_pair_collisions_per_drift = utils::inumeric(FLERR, value, false, lmp);
      if (options.max_pair_collisions_per_drift < 1)
        error->all(FLERR, "Fix hsdem: collapse must be >= 1, not {}", value);
    } else {
      error->all(FLERR, "Fix hsdem: keyword {} is listed but not read (a bug)", key);
    }
  }
  if (options.outcome == pkddem::kHsdemMergeEscape && !have_G)
    error->all(FLERR, "Fix hsdem: units {} need an explicit G for merge/escape",
               update->unit_style);

  time_integrate = 1;
  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = 1;
  restart_global = 1;
  comm_forward = 6;
  force_reneighbor = 1;
  next_reneighbor = -1;
  std::fill(counts_local, counts_local + 5, 0.0);
  std::fill(counts_restart, counts_restart + 5, 0.0);
  nlocal_body_count = 0;
  MPI_Op_create(&earliest_key, 1, &earliest_op);
  // the per-atom arrays travel with migrating atoms and start cleared in created ones: an atom
  // arriving in a slot whose `dead` flag was left over would be deleted without a merge
  create_attribute = 1;
  pkdcompat::set_maxexchange(this, comm, 3);

  attach_per_atom(RestartRecords::No);
}

FixHsdem::~FixHsdem()
{
  memory->destroy(x_at_neighboring);
  memory->destroy(dead);
  MPI_Op_free(&earliest_op);
  if (event_log) fclose(event_log);
}

int FixHsdem::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE | PRE_EXCHANGE;
}

void FixHsdem::init()
{
  if (!atom->rmass_flag || !atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix hsdem requires atom_style sphere");
  if (domain->triclinic) error->all(FLERR, "Fix hsdem does not support triclinic boxes");
  // (no *_integrate_respa: under respa the fix would silently not move its atoms)
  if (update->whichflag == 1 && strncmp(update->integrate_style, "respa", 5) == 0)
    error->all(FLERR, "Fix hsdem does not support run_style respa: use run_style verlet");
  if (!(neighbor->skin > 0.0)) error->all(FLERR, "Fix hsdem needs a neighbor skin > 0 "
                                            "(it predicts collisions within the skin): give "
                                            "'neighbor SKIN bin', SKIN at least twice an atom's "
                                            "motion in one step");
  wall_fixes.clear();
  for (const auto &wall_id : wall_fix_ids) {
    auto *wall = dynamic_cast<FixWallPkd *>(pkdcompat::get_fix_by_id(modify, wall_id));
    if (!wall) error->all(FLERR, "Fix hsdem: wall fix {} no longer exists", wall_id);
    wall_fixes.push_back(wall);
  }

  // Ghosts must hold every atom that can reach a local one within a drift: contact distance
  // plus both atoms' motion since the last re-neighboring (skin/2 each) and within the drift
  // (skin/2 each). Without a pair style LAMMPS would ghost only the skin. Merged bodies grow:
  // follow_largest_radius raises it during the run.
  double rmax_local = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) rmax_local = std::max(rmax_local, atom->radius[i]);
  MPI_Allreduce(&rmax_local, &rmax_all, 1, MPI_DOUBLE, MPI_MAX, world);
  const double needed = 2.0 * rmax_all + 2.0 * neighbor->skin;
  if (comm->cutghostuser < needed) comm->cutghostuser = needed;
  cutoff_raised = false;
  reach_warned = false;
  // a body that grows within a drift is searched again against all it can reach
  options.candidate_margin = neighbor->skin;
}

void FixHsdem::setup(int)
{
  // atoms read from a restart or created since the last run start afresh
  for (int i = 0; i < atom->nlocal; i++) dead[i] = 0;
}

void FixHsdem::copy_arrays(int i, int j, int)
{
  for (int d = 0; d < 3; d++) x_at_neighboring[j][d] = x_at_neighboring[i][d];
  dead[j] = dead[i];
}

void FixHsdem::grow_arrays(int nmax)
{
  memory->grow(x_at_neighboring, nmax, 3, "hsdem:x_at_neighboring");
  memory->grow(dead, nmax, "hsdem:dead");
}

void FixHsdem::set_arrays(int i)
{
  for (int d = 0; d < 3; d++) x_at_neighboring[i][d] = atom->x[i][d];
  dead[i] = 0;
}

// Atoms migrate in the exchange after pre_exchange has deleted the dead ones: an arriving atom
// is alive, whatever its new slot held.
int FixHsdem::pack_exchange(int i, double *buf)
{
  for (int d = 0; d < 3; d++) buf[d] = x_at_neighboring[i][d];
  return 3;
}

int FixHsdem::unpack_exchange(int nlocal, double *buf)
{
  for (int d = 0; d < 3; d++) x_at_neighboring[nlocal][d] = buf[d];
  dead[nlocal] = 0;
  return 3;
}

double FixHsdem::memory_usage()
{
  return static_cast<double>(atom->nmax) * (3 * sizeof(double) + sizeof(int));
}

void FixHsdem::kick()
{
  const double dtf = 0.5 * update->dt * force->ftm2v;
  double **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  const double *rmass = atom->rmass, *radius = atom->radius;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double dtfm = dtf / rmass[i];
    const double dtirotate = dtf / (pkddem::kHsdemInertiaFactor * rmass[i] * radius[i] * radius[i]);
    for (int d = 0; d < 3; d++) {
      v[i][d] += dtfm * f[i][d];
      omega[i][d] += dtirotate * torque[i][d];
    }
  }
}

void FixHsdem::initial_integrate(int)
{
  kick();
  pkdcompat::forward_comm(comm, this, comm_forward);    // ghosts: the kicked v and omega
  drift(update->dt);
}

void FixHsdem::final_integrate()
{
  kick();
}

int FixHsdem::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  double **v = atom->v, **omega = atom->omega;
  for (int k = 0; k < n; k++) {
    const int i = list[k];
    for (int d = 0; d < 3; d++) buf[m++] = v[i][d];
    for (int d = 0; d < 3; d++) buf[m++] = omega[i][d];
  }
  return m;
}

void FixHsdem::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  double **v = atom->v, **omega = atom->omega;
  for (int i = first; i < first + n; i++) {
    for (int d = 0; d < 3; d++) v[i][d] = buf[m++];
    for (int d = 0; d < 3; d++) omega[i][d] = buf[m++];
  }
}

// Whether a local atom may have a ghost copy on some rank (or a periodic image here): within
// the ghost cutoff, plus what it moved since the ghosts were made, of a face that borders one.
bool FixHsdem::shared_local(int i, double margin) const
{
  const double *x = atom->x[i];
  const int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic};
  for (int d = 0; d < 3; d++) {
    if (x[d] - domain->sublo[d] < margin && (periodic[d] || domain->sublo[d] > domain->boxlo[d]))
      return true;
    if (domain->subhi[d] - x[d] < margin && (periodic[d] || domain->subhi[d] < domain->boxhi[d]))
      return true;
  }
  return false;
}

void FixHsdem::check_skin(double dt)
{
  // Every atom must stay within skin/2 of where it was at the last re-neighboring for the whole
  // drift, so that ghosts and candidate pairs hold every possible contact.
  // With them, the atoms the drift cannot handle: minus the lowest ID of an atom whose radius
  // is not > 0 (a collision's spin change divides by I = 2/5 m R^2), and of one whose
  // position or velocity is not finite (NaN slips through every comparison below).
  double **x = atom->x, **v = atom->v;
  const double *radius = atom->radius;
  const tagint *tag = atom->tag;
  const double none = -std::numeric_limits<double>::max();
  // displacement since neighboring + drift, drift alone, the two IDs (negated)
  double worst[4] = {0.0, 0.0, none, none};
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double since = pkddem::norm(Vec3::load(x[i]) - Vec3::load(x_at_neighboring[i]));
    const double step = pkddem::norm(Vec3::load(v[i])) * dt;
    worst[0] = std::max(worst[0], since + step);
    worst[1] = std::max(worst[1], step);
    if (!(radius[i] > 0.0 && std::isfinite(radius[i])))
      worst[2] = std::max(worst[2], -static_cast<double>(tag[i]));
    if (!std::isfinite(since + step)) worst[3] = std::max(worst[3], -static_cast<double>(tag[i]));
  }
  double all[4];
  MPI_Allreduce(worst, all, 4, MPI_DOUBLE, MPI_MAX, world);
  if (all[2] > none)
    error->all(FLERR, "Fix hsdem {}: atom {:.0f} has a radius that is not > 0 at step {}: hard "
               "spheres need radius > 0 (set its diameter)", id, -all[2], update->ntimestep);
  if (all[3] > none)
    error->all(FLERR, "Fix hsdem {}: atom {:.0f} has a position or velocity that is not finite "
               "(nan or inf) at step {}", id, -all[3], update->ntimestep);
  const double half_skin = 0.5 * neighbor->skin;
  if (all[1] > half_skin)
    error->all(FLERR, "Fix hsdem: an atom moves {:.6g} in one step; the neighbor skin must be "
               "at least {:.6g} (2 x the step's largest displacement), or the timestep smaller",
               all[1], 2.0 * all[1]);
  if (all[0] > half_skin)
    error->all(FLERR, "Fix hsdem: an atom would be {:.6g} from where the neighbor lists were "
               "built (skin/2 = {:.6g}); use 'neigh_modify delay 0 every 1 check yes' or a "
               "skin of at least {:.6g}", all[0], half_skin, 2.0 * all[0]);
}

void FixHsdem::drift(double dt)
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  double **x = atom->x, **v = atom->v, **omega = atom->omega;
  const int *mask = atom->mask;
  if (neighbor->ago == 0)
    for (int i = 0; i < nlocal; i++)
      for (int d = 0; d < 3; d++) x_at_neighboring[i][d] = x[i][d];
  check_skin(dt);

  // bodies: the group's local atoms, then its ghosts
  atom_of_body.clear();
  body_of_atom.assign(nall, -1);
  std::vector<HardSphere> bodies;
  std::vector<int64_t> tags;
  std::vector<char> shared;
  const double margin = std::max({comm->cutghost[0], comm->cutghost[1], comm->cutghost[2]}) +
      neighbor->skin;
  for (int i = 0; i < nall; i++) {
    if (i == nlocal) nlocal_body_count = static_cast<int>(bodies.size());
    if (!(mask[i] & groupbit)) continue;
    body_of_atom[i] = static_cast<int>(bodies.size());
    atom_of_body.push_back(i);
    bodies.push_back({Vec3::load(x[i]), Vec3::load(v[i]), Vec3::load(omega[i]), atom->rmass[i],
                      atom->radius[i]});
    tags.push_back(atom->tag[i]);
    shared.push_back(i >= nlocal || shared_local(i, margin));
  }
  if (nall == nlocal) nlocal_body_count = static_cast<int>(bodies.size());
  // Pairs that can touch within the drift: every atom moves at most skin/2 (checked), so pairs
  // closer than r_i + r_j + skin, at least one of them local.
  std::vector<std::pair<int, int>> pairs;
  pkddem::hsdem_candidate_pairs(bodies, nlocal_body_count, neighbor->skin, pairs);

  walls.clear();
  for (auto *wall : wall_fixes)
    walls.insert(walls.end(), wall->wall_specs().begin(), wall->wall_specs().end());
  // the drift spans the step that has just begun: from t(n-1) to t(n)
  const double t_start = pkdcompat::simulation_time(update, update->ntimestep - 1);

  HsdemDrift engine(options);
  const bool started = engine.begin(dt, std::move(bodies), std::move(tags), std::move(shared),
                                    pairs, walls.empty() ? nullptr : &walls, t_start);
  int failed_here = started ? 0 : 1, failed_anywhere = 0;
  MPI_Allreduce(&failed_here, &failed_anywhere, 1, MPI_INT, MPI_MAX, world);
  if (failed_anywhere) {
    if (!started) {
      const auto &o = engine.overlaps().front();
      if (o.j < 0)
        pkdcompat::error_one(lmp, FLERR, "Fix hsdem {}: atom {} overlaps {} by {:.6g} at step {}; "
                   "with overlap error (the default) the run stops: create the atoms clear of "
                   "the wall, or add overlap repel, adjust or ignore to fix hsdem to go on", id,
                   o.tag_i, describe_wall(o.wall), o.depth, update->ntimestep);
      pkdcompat::error_one(lmp, FLERR, "Fix hsdem {}: atoms {} and {} overlap by {:.6g} at step {}; "
                 "with overlap error (the default) the run stops: create the atoms apart, or "
                 "add overlap repel, adjust or ignore to fix hsdem to go on", id, o.tag_i,
                 o.tag_j, o.depth, update->ntimestep);
    }
    error->all(FLERR, "Fix hsdem {}: atoms overlap at step {} (see the other rank's error)", id,
               update->ntimestep);
  }

  run_events(engine);

  // write back local atoms
  const auto &final_state = engine.finish();
  const auto &gone = engine.dead();
  double shortfall = 0.0;    // of the bodies that grew here
  for (int k = 0; k < nlocal_body_count; k++) {
    const int i = atom_of_body[k];
    if (gone[k]) {
      dead[i] = 1;
      any_dead = true;
      continue;
    }
    const HardSphere &b = final_state[k];
    if (b.r > atom->radius[i]) shortfall = std::max(shortfall, reach_shortfall(i, b.x, b.r));
    b.x.store(x[i]);
    b.v.store(v[i]);
    b.w.store(omega[i]);
    atom->rmass[i] = b.m;
    atom->radius[i] = b.r;
  }
  if (options.record) write_log(engine, t_start);
  const auto c = engine.counts();
  // an overlap is seen by every rank that holds both bodies (and twice across a periodic face):
  // count it where its lower-tag body is a local atom
  long overlaps_here = 0;
  for (const auto &o : engine.overlaps())
    if (o.i < nlocal_body_count) ++overlaps_here;
  const double step_counts[5] = {static_cast<double>(c.collisions),
                                 static_cast<double>(c.wall_collisions),
                                 static_cast<double>(c.merges), static_cast<double>(overlaps_here),
                                 static_cast<double>(c.collapse_events)};
  for (int k = 0; k < 5; k++) counts_local[k] += step_counts[k];

  // re-neighbor now if the next drift could leave the skin, or atoms merged away; and follow
  // the largest radius: one collective for all (the largest reach, 1 where an atom is to be
  // deleted, the largest radius, the largest shortfall of a grown body's reach)
  double local[4] = {0.0, any_dead ? 1.0 : 0.0, 0.0, shortfall}, all[4];
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double since = pkddem::norm(Vec3::load(x[i]) - Vec3::load(x_at_neighboring[i]));
    local[0] = std::max(local[0], since + 2.0 * pkddem::norm(Vec3::load(v[i])) * dt);
    local[2] = std::max(local[2], atom->radius[i]);
  }
  MPI_Allreduce(local, all, 4, MPI_DOUBLE, MPI_MAX, world);
  if (all[0] > 0.5 * neighbor->skin || all[1] > 0.0) next_reneighbor = update->ntimestep;
  follow_largest_radius(all[2], all[3]);
}

// How far the reach of local atom i, grown in this step to radius r at x, passes the atoms
// that can see it, or 0. Anything that could have met it later in this step was, at the last
// re-neighboring, within r + R_max + skin of x (contact, and skin/2 of motion each). Beyond a
// face that borders another rank or a periodic image, this rank holds the atoms within the
// ghost cutoff; the ranks across hold atom i too (so they see it meet their own atoms) when it
// was within the ghost cutoff of that face, as far as their sub-domain goes (taken as wide as
// this one).
double FixHsdem::reach_shortfall(int i, const Vec3 &x, double r) const
{
  const double reach = r + std::max(rmax_all, r) + neighbor->skin;
  const double at[3] = {x.x, x.y, x.z};
  const int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic};
  double shortfall = 0.0;
  for (int d = 0; d < 3; d++) {
    const double lo = domain->sublo[d], hi = domain->subhi[d], width = hi - lo;
    const double cut = comm->cutghost[d], was = x_at_neighboring[i][d];
    if (periodic[d] || lo > domain->boxlo[d]) {
      const double past = (lo - cut) - (at[d] - reach);
      if (past > 0.0 && (was > lo + cut || at[d] - reach < lo - width))
        shortfall = std::max(shortfall, past);
    }
    if (periodic[d] || hi < domain->boxhi[d]) {
      const double past = (at[d] + reach) - (hi + cut);
      if (past > 0.0 && (was < hi - cut || at[d] + reach > hi + width))
        shortfall = std::max(shortfall, past);
    }
  }
  return shortfall;
}

// Merged bodies grow past the ghost cutoff set at init: raise it (comm->cutghostuser) as soon
// as the largest body needs more, with a re-neighboring at the end of this step, so that from
// the next step on every rank holds every atom a grown body can reach. Nothing is done while
// nothing grows.
void FixHsdem::follow_largest_radius(double rmax, double shortfall)
{
  rmax_all = rmax;
  const double needed = 2.0 * rmax + 2.0 * neighbor->skin;
  if (needed > comm->cutghostuser) {
    comm->cutghostuser = needed;
    cutoff_raised = true;    // comm->setup() in pre_exchange, at this re-neighboring
    next_reneighbor = update->ntimestep;
  }
  if (shortfall > 0.0 && !reach_warned) {
    reach_warned = true;
    if (comm->me == 0)
      error->warning(FLERR, "Fix hsdem {}: a body that grew by merging at step {} reaches {:.6g} "
                     "past the ghost atoms; a collision with an atom beyond them later in that "
                     "step may have been missed (met as an overlap at the next step). The ghost "
                     "cutoff follows the largest body from the next step on; 'comm_modify cutoff "
                     "{:.6g}' covers such growth within a step too (warned once a run)", id,
                     update->ntimestep, shortfall,
                     std::max({comm->cutghost[0], comm->cutghost[1], comm->cutghost[2]}) +
                         shortfall);
  }
}

// The rank protocol: boundary events (those touching atoms that other ranks also hold) are
// executed one at a time in the global event order, by the one rank that holds the earliest;
// between them, each rank processes its interior events that come before it.
void FixHsdem::run_events(HsdemDrift &engine)
{
  std::vector<double> message;
  for (;;) {
    HsdemEvent mine{INF, -1, -1, -1};
    double key[KEY_SIZE] = {INF, 0, 0, 0, static_cast<double>(comm->me)};
    if (engine.next_event(true, mine)) event_key(engine, mine, key);
    double earliest[KEY_SIZE];
    MPI_Allreduce(key, earliest, KEY_SIZE, MPI_DOUBLE, earliest_op, world);

    int unsettled = 0;
    if (earliest[0] == INF) {
      unsettled = engine.process_interior_before(INF) ? 1 : 0;
    } else {
      unsettled = engine.process_interior_before(earliest[0], static_cast<int64_t>(earliest[1]),
                                                 static_cast<int64_t>(earliest[2]),
                                                 static_cast<int>(earliest[3])) ? 1 : 0;
      // an interior event may have moved a body of this rank's own boundary event
      HsdemEvent again{INF, -1, -1, -1};
      double key_again[KEY_SIZE] = {INF, 0, 0, 0, static_cast<double>(comm->me)};
      if (engine.next_event(true, again)) event_key(engine, again, key_again);
      if (!std::equal(key, key + KEY_SIZE, key_again)) unsettled = 1;
    }
    int unsettled_anywhere = 0;
    MPI_Allreduce(&unsettled, &unsettled_anywhere, 1, MPI_INT, MPI_MAX, world);
    if (unsettled_anywhere) continue;
    if (earliest[0] == INF) break;

    const int winner = static_cast<int>(earliest[KEY_SIZE - 1]);
    message.clear();
    if (comm->me == winner) pack_event(engine, mine, message);
    int size = static_cast<int>(message.size());
    MPI_Bcast(&size, 1, MPI_INT, winner, world);
    message.resize(size);
    MPI_Bcast(message.data(), size, MPI_DOUBLE, winner, world);
    apply_event(engine, message);
  }
  if (engine.failed()) pkdcompat::error_one(lmp, FLERR, "Fix hsdem {}: {}", id, engine.error());
}

std::string FixHsdem::describe_wall(int wall) const
{
  // the drift's walls are the wall fixes' walls in the order of the walls keyword
  for (const FixWallPkd *fix : wall_fixes) {
    const int n = static_cast<int>(fix->wall_specs().size());
    if (wall < n) return fix->describe_wall(wall);
    wall -= n;
  }
  return "a wall";
}

void FixHsdem::event_key(const HsdemDrift &engine, const HsdemEvent &ev, double *key) const
{
  const int64_t ti = engine.tag(ev.i);
  const int64_t tj = ev.j >= 0 ? engine.tag(ev.j) : ti;
  key[0] = ev.t;
  key[1] = static_cast<double>(std::min(ti, tj));
  key[2] = static_cast<double>(std::max(ti, tj));
  key[3] = static_cast<double>(ev.wall);
  key[4] = static_cast<double>(comm->me);
}

// Executes the event here and describes what changed for every rank.
void FixHsdem::pack_event(HsdemDrift &engine, const HsdemEvent &ev, std::vector<double> &out)
{
  for (const auto &change : engine.execute_and_describe(ev, executed_here)) {
    out.resize(out.size() + HsdemBodyChange::kSize);
    change.pack(out.data() + out.size() - HsdemBodyChange::kSize);
  }
}

// Every copy of a changed atom on this rank (ghosts, periodic images) takes the new state.
void FixHsdem::apply_event(HsdemDrift &engine, const std::vector<double> &message)
{
  for (std::size_t at = 0; at + HsdemBodyChange::kSize <= message.size();
       at += HsdemBodyChange::kSize) {
    const HsdemBodyChange change = HsdemBodyChange::unpack(&message[at]);
    for (int i = atom->map(static_cast<tagint>(change.tag)); i >= 0; i = atom->sametag[i]) {
      const int k = body_of_atom[i];
      if (k < 0) continue;
      if (std::find(executed_here.begin(), executed_here.end(), k) != executed_here.end())
        continue;
      if (change.dead) {
        engine.kill_body(k);
        continue;
      }
      const HardSphere s = engine.changed_state(k, change);
      engine.set_body(k, s, change.t,
                      nearest_copy(engine, static_cast<tagint>(change.partner_tag), s.x));
    }
  }
  executed_here.clear();
}

// The copy of atom `tag` nearest to x here (the partner across a periodic face), or -1.
int FixHsdem::nearest_copy(const HsdemDrift &engine, tagint tag, const Vec3 &x) const
{
  if (tag < 0) return -1;
  int best = -1;
  double best_d2 = INF;
  for (int i = atom->map(tag); i >= 0; i = atom->sametag[i]) {
    const int k = body_of_atom[i];
    if (k < 0) continue;
    const double d2 = pkddem::norm2(engine.body(k).x - x);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = k;
    }
  }
  return best;
}

// Atoms merged away in this step leave before the exchange of this (forced) re-neighboring.
void FixHsdem::pre_exchange()
{
  if (cutoff_raised) {
    // the ghost cutoff grew (follow_largest_radius): the exchange and borders of this
    // re-neighboring use it (as the integrator does itself when the box changes)
    comm->setup();
    if (neighbor->style) neighbor->setup_bins();
    cutoff_raised = false;
  }
  int removed_local = 0;
  if (any_dead) {
    // backwards, so the atom moved into a freed place has been looked at already
    const int nlocal_before = atom->nlocal;
    for (int i = nlocal_before - 1; i >= 0; i--)
      if (dead[i]) {
        pkdcompat::remove_local_atom(lmp, i);
        removed_local++;
      }
    // the freed slots too: atoms that arrive in the exchange or are created land there
    for (int i = 0; i < nlocal_before; i++) dead[i] = 0;
    any_dead = false;
  }
  bigint removed_here = removed_local, removed = 0;
  MPI_Allreduce(&removed_here, &removed, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (removed == 0) return;
  atom->natoms -= removed;
  if (atom->map_style != pkdcompat::ATOM_MAP_NONE) {
    atom->nghost = 0;
    atom->map_init();
    atom->map_set();
  }
}

// 1 collisions, 2 wall collisions, 3 merges, 4 overlaps found, 5 collapse events: totals since
// the fix was defined (carried through restart files).
double FixHsdem::compute_vector(int n)
{
  double all = 0.0;
  MPI_Allreduce(&counts_local[n], &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all + counts_restart[n];
}

void FixHsdem::write_restart(FILE *fp)
{
  double totals[5];
  MPI_Allreduce(counts_local, totals, 5, MPI_DOUBLE, MPI_SUM, world);
  for (int k = 0; k < 5; k++) totals[k] += counts_restart[k];
  if (comm->me == 0) {
    const int size = 5 * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(totals, sizeof(double), 5, fp);
  }
}

void FixHsdem::restart(char *buf)
{
  const auto *totals = reinterpret_cast<const double *>(buf);
  for (int k = 0; k < 5; k++) {
    counts_restart[k] = totals[k];
    counts_local[k] = 0.0;
  }
}

// This step's collisions from every rank, in time order, one line each (rank 0 writes).
void FixHsdem::write_log(const HsdemDrift &engine, double t_start)
{
  constexpr int FIELDS = 6;
  std::vector<double> mine;
  for (const auto &r : engine.records()) {
    const double row[FIELDS] = {r.t, static_cast<double>(r.tag_i), static_cast<double>(r.tag_j),
                                static_cast<double>(r.wall), static_cast<double>(r.kind), r.speed};
    mine.insert(mine.end(), row, row + FIELDS);
  }
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(comm->nprocs), offsets(comm->nprocs, 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  for (int p = 1; p < comm->nprocs; p++) offsets[p] = offsets[p - 1] + counts[p - 1];
  std::vector<double> all(comm->me == 0 ? offsets.back() + counts.back() : 0);
  MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(),
              MPI_DOUBLE, 0, world);
  if (comm->me != 0 || !event_log) return;
  const int n = static_cast<int>(all.size()) / FIELDS;
  std::vector<int> order(n);
  for (int k = 0; k < n; k++) order[k] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::lexicographical_compare(&all[FIELDS * a], &all[FIELDS * a] + 4, &all[FIELDS * b],
                                        &all[FIELDS * b] + 4);
  });
  static const char *kinds[] = {"bounce", "merge", "wall"};
  for (int k : order) {
    const double *r = &all[FIELDS * k];
    const int kind = static_cast<int>(r[4]);
    fprintf(event_log, "%ld %.17g %s %ld %ld %.9g\n", static_cast<long>(update->ntimestep),
            t_start + r[0], kinds[kind], static_cast<long>(r[1]),
            kind == 2 ? static_cast<long>(r[3]) + 1 : static_cast<long>(r[2]), r[5]);
  }
  fflush(event_log);
}
