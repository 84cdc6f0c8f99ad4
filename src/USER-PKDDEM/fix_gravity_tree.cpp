/* pkddem: fix gravity/tree. The tree, multipoles, walk and Ewald sums live in
   core/gravity_tree.h, the locally essential trees and their wire format in
   core/gravity_essential_tree.h; this file maps LAMMPS atoms, ranks and commands onto them and
   moves the core's buffers between ranks. */

#include "fix_gravity_tree.h"

#include "pkddem_citations.h"
#include "pkddem_units.h"

#include "core/keyword_list.h"

#include "engine/engine_compat.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "update.h"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;
using pkddem::GravityCellRecord;
using pkddem::GravityExport;
using pkddem::GravitySoftening;
using pkddem::Vec3;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// the keywords of fix gravity/tree, as docs/fix_gravity_tree.md lists them
const std::array<std::string, 8> KEYWORDS = {"G",         "theta",  "order",    "softening",
                                             "eps",       "bucket", "periodic", "replicas"};

}    // namespace

/* ----------------------------------------------------------------------
   fix ID group gravity/tree [G value] [theta value] [order 0-4]
       [softening none|plummer|spline] [eps value|radius] [bucket N] [periodic ewald]
       [replicas R]
------------------------------------------------------------------------- */

FixGravityTree::FixGravityTree(LAMMPS *lmp, int narg, char **arg) :
    FixPerAtomState(lmp, narg, arg), eps_from_radius(false), potential_energy(nullptr), energy_local(0.0),
    energy(0.0), energy_summed(false), stats_summed(false)
{
  pkddem_cite(lmp, cite_pkddem_pkdgrav);
  pkddem_cite(lmp, cite_pkddem_pkdgrav3);
  bool have_G = pkddem_gravitational_constant(update->unit_style, options.G);
  bool have_eps = false;
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (std::find(KEYWORDS.begin(), KEYWORDS.end(), key) == KEYWORDS.end())
      error->all(FLERR, "Fix gravity/tree: unknown keyword {}; valid keywords: {}", key,
                 pkddem::keyword_list(KEYWORDS));
    if (iarg + 1 >= narg) error->all(FLERR, "Fix gravity/tree: keyword {} needs a value", key);
    const std::string value = arg[iarg + 1];
    if (key == "G") {
      options.G = utils::numeric(FLERR, value, false, lmp);
      if (!(options.G > 0.0)) error->all(FLERR, "Fix gravity/tree: G must be > 0, not {}", value);
      have_G = true;
    } else if (key == "theta") {
      options.theta = utils::numeric(FLERR, value, false, lmp);
      if (!(options.theta >= 0.0) || options.theta > 1.5)
        error->all(FLERR, "Fix gravity/tree: theta must be in [0, 1.5], not {}", value);
    } else if (key == "order") {
      options.order = utils::inumeric(FLERR, value, false, lmp);
      if (options.order < 0 || options.order > 4)
        error->all(FLERR, "Fix gravity/tree: order must be 0 to 4 (4 = hexadecapole), not {}",
                   value);
    } else if (key == "softening") {
      if (value == "none") options.softening = GravitySoftening::none;
      else if (value == "plummer") options.softening = GravitySoftening::plummer;
      else if (value == "spline") options.softening = GravitySoftening::spline;
      else
        error->all(FLERR, "Fix gravity/tree: softening must be none, plummer or spline, not {}",
                   value);
    } else if (key == "eps") {
      have_eps = true;
      if (value == "radius") {
        eps_from_radius = true;
      } else {
        options.eps = utils::numeric(FLERR, value, false, lmp);
        if (!(options.eps >= 0.0))
          error->all(FLERR, "Fix gravity/tree: eps must be >= 0 or 'radius', not {}", value);
      }
    } else if (key == "bucket") {
      options.bucket = utils::inumeric(FLERR, value, false, lmp);
      if (options.bucket < 1 || options.bucket > 256)
        error->all(FLERR, "Fix gravity/tree: bucket must be 1 to 256, not {}", value);
    } else if (key == "replicas") {
      options.ewald_replicas = utils::inumeric(FLERR, value, false, lmp);
      if (options.ewald_replicas < 1 || options.ewald_replicas > 4)
        error->all(FLERR, "Fix gravity/tree: replicas must be 1 to 4, not {}", value);
    } else if (key == "periodic") {
      if (value != "ewald")
        error->all(FLERR, "Fix gravity/tree: periodic takes 'ewald', not {}", value);
      options.periodic = true;
    } else {
      error->all(FLERR, "Fix gravity/tree: keyword {} is listed but not read (a bug)", key);
    }
  }
  if (!have_G)
    error->all(FLERR, "Fix gravity/tree: units {} need an explicit G value", update->unit_style);
  if (options.softening == GravitySoftening::none && have_eps && (eps_from_radius || options.eps > 0.0))
    error->all(FLERR, "Fix gravity/tree: eps needs softening plummer or spline");
  if (options.softening != GravitySoftening::none && !have_eps)
    error->all(FLERR, "Fix gravity/tree: softening {} needs eps (a length, or radius)",
               options.softening == GravitySoftening::plummer ? "plummer" : "spline");
  if (eps_from_radius && !atom->radius_flag)
    error->all(FLERR, "Fix gravity/tree: eps radius needs per-atom radii (atom_style sphere)");
  if (domain->triclinic) error->all(FLERR, "Fix gravity/tree does not support triclinic boxes");
  const int periodic_dims = domain->xperiodic + domain->yperiodic + domain->zperiodic;
  if (options.periodic && periodic_dims != 3)
    error->all(FLERR, "Fix gravity/tree: periodic ewald needs a box periodic in x, y and z");
  if (!options.periodic && periodic_dims > 0)
    error->all(FLERR, "Fix gravity/tree: a periodic box needs 'periodic ewald' (open-boundary "
               "gravity would see a jump at the box faces)");

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 6;
  global_freq = 1;
  extscalar = 1;
  extvector = 0;
  pkdcompat::allow_energy_contribution(this);
  peratom_flag = 1;
  size_peratom_cols = 0;
  peratom_freq = 1;
  dynamic_group_allow = 1;
  std::fill(counts_local, counts_local + 4, 0.0);
  std::fill(counts, counts + 3, 0.0);
  std::fill(seconds_local, seconds_local + 3, 0.0);
  std::fill(seconds, seconds + 3, 0.0);

  attach_per_atom(RestartRecords::No);
}

FixGravityTree::~FixGravityTree()
{
  memory->destroy(potential_energy);
}

int FixGravityTree::setmask()
{
  return POST_FORCE | MIN_POST_FORCE;
}

void FixGravityTree::init()
{
  // (no post_force_respa: under respa the fix would silently apply no force)
  if (update->whichflag == 1 && strncmp(update->integrate_style, "respa", 5) == 0)
    error->all(FLERR, "Fix gravity/tree does not support run_style respa: use run_style "
               "verlet");
  if (!atom->rmass_flag && !atom->mass_setflag)
    error->all(FLERR, "Fix gravity/tree needs atom masses");
  if (options.periodic) {
    options.box_lo = Vec3::load(domain->boxlo);
    options.box_len = {domain->xprd, domain->yprd, domain->zprd};
  }
}

void FixGravityTree::setup(int vflag)
{
  post_force(vflag);
}

void FixGravityTree::min_setup(int vflag)
{
  post_force(vflag);
}

void FixGravityTree::min_post_force(int vflag)
{
  post_force(vflag);
}

void FixGravityTree::grow_arrays(int nmax)
{
  memory->grow(potential_energy, nmax, "gravity/tree:potential_energy");
  vector_atom = potential_energy;
}

// The group's atoms as flat arrays for the tree (wrapped into the box when periodic, since
// atoms may stray up to half the skin outside it between re-neighborings).
void FixGravityTree::gather()
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  double **x = atom->x;
  members.clear();
  x_local.clear();
  m_local.clear();
  eps_local.clear();
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    members.push_back(i);
    for (int d = 0; d < 3; d++) {
      double xd = x[i][d];
      if (options.periodic) {
        const double lo = domain->boxlo[d], len = domain->prd[d];
        xd -= std::floor((xd - lo) / len) * len;
        if (xd >= lo + len) xd -= len;    // floor rounding at the upper face
      }
      x_local.push_back(xd);
    }
    m_local.push_back(atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]]);
    if (eps_from_radius) eps_local.push_back(atom->radius[i]);
  }
}

// Locally essential trees (Salmon & Warren): every rank learns the target box of every other
// rank's group atoms and sends it the part of its own tree that box needs, in the core's wire
// format (core/gravity_essential_tree.h).
void FixGravityTree::exchange_essential_trees(const pkddem::GravityTree &tree,
                                              std::vector<GravityExport> &received)
{
  const int nprocs = comm->nprocs;
  received.clear();
  if (nprocs == 1) return;

  constexpr int BOX = pkddem::kGravityTargetBoxDoubles;
  double box[BOX];
  pkddem::gravity_target_box_pack(
      pkddem::gravity_target_box(static_cast<int>(members.size()), x_local.data(),
                                 eps_from_radius ? eps_local.data() : nullptr, options.eps),
      box);
  std::vector<double> boxes(BOX * nprocs);
  MPI_Allgather(box, BOX, MPI_DOUBLE, boxes.data(), BOX, MPI_DOUBLE, world);

  std::vector<int> send_counts(nprocs, 0), send_offsets(nprocs, 0);
  std::vector<double> send;
  GravityExport piece;
  for (int p = 0; p < nprocs; p++) {
    send_offsets[p] = static_cast<int>(send.size());
    const pkddem::GravityTargetBox target = pkddem::gravity_target_box_unpack(&boxes[BOX * p]);
    if (p == comm->me || !target.has_targets || members.empty()) continue;
    piece.clear();
    tree.export_for(target.lo, target.hi, piece, target.eps_max);
    pkddem::gravity_export_pack(piece, send);
    const std::string too_large = pkddem::gravity_export_size_problem(
        send.size(), p, piece.nodes.size(), piece.particles.size(),
        static_cast<std::size_t>(std::numeric_limits<int>::max()));
    if (!too_large.empty()) error->one(FLERR, "Fix gravity/tree {}: {}", id, too_large);
    send_counts[p] = static_cast<int>(send.size()) - send_offsets[p];
  }

  std::vector<int> recv_counts(nprocs), recv_offsets(nprocs, 0);
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, world);
  for (int p = 1; p < nprocs; p++) recv_offsets[p] = recv_offsets[p - 1] + recv_counts[p - 1];
  std::vector<double> recv(recv_offsets[nprocs - 1] + recv_counts[nprocs - 1]);
  MPI_Alltoallv(send.data(), send_counts.data(), send_offsets.data(), MPI_DOUBLE, recv.data(),
                recv_counts.data(), recv_offsets.data(), MPI_DOUBLE, world);

  for (int p = 0; p < nprocs; p++) {
    if (recv_counts[p] == 0) continue;
    if (!pkddem::gravity_export_unpack(&recv[recv_offsets[p]],
                                       static_cast<std::size_t>(recv_counts[p]),
                                       received.emplace_back()))
      error->one(FLERR, "Fix gravity/tree: malformed locally essential tree from rank {}", p);
  }
}

void FixGravityTree::post_force(int)
{
  gather();
  const int n = static_cast<int>(members.size());

  auto start = std::chrono::steady_clock::now();
  pkddem::GravityTree tree(options);
  tree.build(n, x_local.data(), m_local.data(), eps_from_radius ? eps_local.data() : nullptr);
  const double build_seconds = seconds_since(start);
  // (atoms at one point are owned by one rank: its tree holds both)
  int same_a = -1, same_b = -1;
  if (tree.coincident_unsoftened(same_a, same_b))
    error->one(FLERR, "Fix gravity/tree {}: atoms {} and {} are at the same position ({}, {}, "
               "{}) at step {}, unsoftened: their force is infinite; move them apart, or give "
               "softening plummer or spline with eps > 0", id, atom->tag[members[same_a]],
               atom->tag[members[same_b]], x_local[3 * same_a], x_local[3 * same_a + 1],
               x_local[3 * same_a + 2], update->ntimestep);

  start = std::chrono::steady_clock::now();
  std::vector<GravityExport> received;
  exchange_essential_trees(tree, received);
  GravityCellRecord global_moments{};
  if (options.periodic) {
    const Vec3 center = options.box_lo + 0.5 * options.box_len;
    const GravityCellRecord mine = tree.total_moments(center);
    global_moments = mine;
    MPI_Allreduce(mine.moments, global_moments.moments, sizeof(mine.moments) / sizeof(double),
                  MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(&mine.radius, &global_moments.radius, 1, MPI_DOUBLE, MPI_MAX, world);
  }
  const double exchange_seconds = seconds_since(start);

  std::vector<const GravityExport *> imported;
  for (const auto &piece : received) imported.push_back(&piece);
  acc.assign(3 * n, 0.0);
  phi.assign(n, 0.0);
  pkddem::GravityStats tree_stats;
  tree.evaluate(imported, options.periodic ? &global_moments : nullptr, acc.data(), phi.data(),
                &tree_stats);

  double **f = atom->f;
  for (int i = 0; i < atom->nlocal; i++) potential_energy[i] = 0.0;
  energy_local = 0.0;
  for (int k = 0; k < n; k++) {
    const int i = members[k];
    const double m = m_local[k];
    f[i][0] += m * acc[3 * k];
    f[i][1] += m * acc[3 * k + 1];
    f[i][2] += m * acc[3 * k + 2];
    potential_energy[i] = 0.5 * m * phi[k];
    energy_local += potential_energy[i];
  }
  counts_local[0] = tree_stats.pp;
  counts_local[1] = tree_stats.pc;
  counts_local[2] = n;
  counts_local[3] = tree_stats.far;
  seconds_local[0] = build_seconds;
  seconds_local[1] = tree_stats.walk_seconds;
  seconds_local[2] = exchange_seconds;
  energy_summed = stats_summed = false;
}

double FixGravityTree::compute_scalar()
{
  if (!energy_summed) {
    MPI_Allreduce(&energy_local, &energy, 1, MPI_DOUBLE, MPI_SUM, world);
    energy_summed = true;
  }
  return energy;
}

// 1, 2: particle-particle and particle-cell interactions per atom; 3-5: seconds of tree build,
// walk and rank exchange in the last evaluation (the slowest rank's).
double FixGravityTree::compute_vector(int n)
{
  if (!stats_summed) {
    MPI_Allreduce(counts_local, counts, 4, MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(seconds_local, seconds, 3, MPI_DOUBLE, MPI_MAX, world);
    stats_summed = true;
  }
  const double atoms = counts[2];
  if (n < 2) return atoms > 0.0 ? counts[n] / atoms : 0.0;
  if (n == 5) return atoms > 0.0 ? counts[3] / atoms : 0.0;
  return seconds[n - 2];
}

double FixGravityTree::memory_usage()
{
  return static_cast<double>(atom->nmax) * sizeof(double) +
      static_cast<double>(x_local.capacity() + m_local.capacity() + eps_local.capacity() +
                          acc.capacity() + phi.capacity()) * sizeof(double);
}
