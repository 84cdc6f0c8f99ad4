/* pkddem: pair_style ssdem. The contact law lives in core/ssdem_contact.h; this file maps
   LAMMPS (or LIGGGHTS 3.8: PKDDEM_LIGGGHTS, see engine_compat.h) atoms, neighbor lists,
   commands and restart files onto it. */

#include "pair_ssdem.h"
#include "ssdem_wall_link.h"

#include "pkddem_citations.h"

#include "core/keyword_list.h"
#include "core/ssdem_batch.h"
#include "core/ssdem_material.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using pkddem::SsdemContact;
using pkddem::SsdemHistory;
using pkddem::SsdemMaterial;
using pkddem::SsdemParams;
using pkddem::SsdemSphere;
using pkddem::Vec3;

static constexpr int NSINGLE = 12;

// the contiguous storage behind a per-atom array of LAMMPS (null where the rank has no atoms)
template <class T> static T *flat(T *const *array) { return array ? array[0] : nullptr; }

/* ---------------------------------------------------------------------- */

PairSSDEM::PairSSDEM(LAMMPS *lmp) :
    Pair(lmp), overlap_warn(0.03), overlap_error(0.5), check_flag(1), fix_rigid(nullptr),
    contact_mass(nullptr), batch(std::make_unique<pkddem::SsdemBatch>()), fix_state(nullptr),
    slots_built_at(-1), history_dirty(false), overlap_warnings(0), worst_warned_overlap(0.0)
{
  pkddem_cite(lmp, cite_pkddem_ssdem);
  single_enable = 1;
  restartinfo = 1;
  pkdcompat::set_finite_cutoff(this);
  no_virial_fdotr_compute = 1;    // forces go to owned atoms only: tally pairwise
  single_extra = NSINGLE;
  svector = new double[NSINGLE];

  // A placeholder now, so that the state fix takes this place in the fix list: its
  // pre_exchange must run before any fix defined later (fix pour, fix evaporate) adds or
  // removes atoms while the neighbor list is still valid. The fix itself is made at the first
  // init: after read_restart, which creates this style before it reads the atoms, only a fix
  // made then receives the per-atom state stored in the restart file. (LIGGGHTS has no
  // placeholder fix: there the state fix is appended to the fix list at the first init.)
  pkdcompat::add_placeholder_fix(modify, std::string(STATE_FIX_ID) + "_PLACEHOLDER");
}

PairSSDEM::~PairSSDEM()
{
  delete[] svector;
  for (const std::string &id : {std::string(STATE_FIX_ID), std::string(STATE_FIX_ID) + "_PLACEHOLDER"})
    if (pkdcompat::get_fix_by_id(modify, id)) pkdcompat::delete_fix(modify, id);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

/* ---------------------------------------------------------------------- */

void PairSSDEM::allocate()
{
  allocated = 1;
  const int n = ntypes1 = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
  material.assign(n * n, SsdemMaterial());
  params.assign(n * n, SsdemParams());
  maxrad.assign(n, 0.0);
}

/* ---------------------------------------------------------------------- */

// pair_style ssdem's keywords, each with one value
static const std::vector<std::string> &style_keywords()
{
  static const std::vector<std::string> keywords = {"overlap/warn", "overlap/error", "check"};
  return keywords;
}

// pair_coeff ssdem's keywords: a material from a file, then the material's own values and
// flags (limit_damping)
static std::vector<std::string> coeff_keywords()
{
  std::vector<std::string> keywords = {"material"};
  for (const pkddem::SsdemKeyword &k : pkddem::ssdem_keywords()) keywords.emplace_back(k.name);
  return keywords;
}

void PairSSDEM::settings(int narg, char **arg)
{
  for (int iarg = 0; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    const auto &valid = style_keywords();
    if (std::find(valid.begin(), valid.end(), key) == valid.end())
      error->all(FLERR, "Pair style ssdem: unknown keyword {}; valid keywords: {}", key,
                 pkddem::keyword_list(valid));
    if (iarg + 1 >= narg)
      error->all(FLERR, "Pair style ssdem: keyword {} needs a value", key);
    const std::string value = arg[iarg + 1];
    if (key == "overlap/warn" || key == "overlap/error") {
      const double frac = utils::numeric(FLERR, value, false, lmp);
      if (frac <= 0.0 || frac > 1.0)
        error->all(FLERR, "Pair style ssdem: {} must lie in (0,1], not {}", key, value);
      (key == "overlap/warn" ? overlap_warn : overlap_error) = frac;
    } else {    // check
      check_flag = utils::logical(FLERR, value, false, lmp);
    }
  }
  if (overlap_warn > overlap_error)
    error->all(FLERR, "Pair style ssdem: overlap/warn {} exceeds overlap/error {}", overlap_warn,
               overlap_error);
}

/* ----------------------------------------------------------------------
   pair_coeff I J [material FILE NAME] [kn V] [kt V] [en V] [et V] [mus V] [mur V] [mut V]
              [limit_damping]
------------------------------------------------------------------------- */

void PairSSDEM::coeff(int narg, char **arg)
{
  if (narg < 3) error->all(FLERR, "Pair_coeff ssdem: expected I J followed by kn VALUE ... "
                           "or material FILE NAME");
  if (!allocated) allocate();

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  pkddem::SsdemMaterialSpec spec;
  std::string material_name, material_path;    // of the material keyword, if given
  std::string first_keyword;                   // the first value keyword written
  for (int iarg = 2; iarg < narg;) {
    const std::string key = arg[iarg];
    if (key == "material") {
      if (iarg + 2 >= narg)
        error->all(FLERR, "Pair_coeff ssdem: material needs a FILE and a NAME");
      // the file's values are the start and later keywords override them, so a keyword
      // written before material would be silently lost: refuse it
      if (!first_keyword.empty())
        error->all(FLERR, "Pair_coeff ssdem: keyword {} comes before material; put material "
                   "FILE NAME first, then the keywords that override its values "
                   "(pair_coeff {} {} material {} {} {} ...)", first_keyword, arg[0], arg[1],
                   arg[iarg + 1], arg[iarg + 2], first_keyword);
      if (!material_name.empty())
        error->all(FLERR, "Pair_coeff ssdem: material given twice ({} and {}); give one, then "
                   "keywords to change its values", material_name, arg[iarg + 2]);
      const std::string path = pkdcompat::potential_file_path(arg[iarg + 1]);
      if (path.empty()) {
        // as pkdcompat::potential_file_path looks: the path, then its file name in the folder
        const char *folder = getenv("LAMMPS_POTENTIALS");
        const std::string given = arg[iarg + 1];
        const std::string file_name = given.substr(given.find_last_of('/') + 1);
        error->all(FLERR, "Pair_coeff ssdem: cannot open material file {}: looked for {} "
                   "from the working directory, then for {} in $LAMMPS_POTENTIALS ({}); give "
                   "the file's path, or set LAMMPS_POTENTIALS to its folder (. bin/pkddem-env "
                   "sets it to pkddem's potentials/)", given, given, file_name,
                   folder ? folder : "not set");
      }
      pkddem::SsdemMaterialFile file;
      std::string problem;
      if (!pkddem::read_material_file(path, update->unit_style, file, problem))
        error->all(FLERR, "Pair_coeff ssdem: {}", problem);
      auto found = file.materials.find(arg[iarg + 2]);
      if (found == file.materials.end()) {
        std::string names;
        for (const auto &entry : file.materials) names += (names.empty() ? "" : ", ") + entry.first;
        error->all(FLERR, "Pair_coeff ssdem: no material {} in {}; it has: {}", arg[iarg + 2],
                   path, names);
      }
      if (file.stiffness_factor != 1.0 && comm->me == 0)
        error->warning(FLERR, "Pair_coeff ssdem: converting kn and kt of material {} from units "
                       "{} (file {}) to units {}", arg[iarg + 2], file.units, path,
                       update->unit_style);
      spec = found->second;
      spec.m.kn *= file.stiffness_factor;
      spec.m.kt *= file.stiffness_factor;
      material_name = arg[iarg + 2];
      material_path = path;
      iarg += 3;
    } else if (spec.is_keyword(key)) {
      if (iarg + 1 >= narg) error->all(FLERR, "Pair_coeff ssdem: keyword {} needs a value", key);
      const double value = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      const std::string problem = spec.set(key, value);
      if (!problem.empty()) error->all(FLERR, "Pair_coeff ssdem: {}", problem);
      if (first_keyword.empty()) first_keyword = key;
      iarg += 2;
    } else if (spec.is_flag(key)) {    // (limit_damping: a flag, as in pair granular)
      spec.set_flag(key);
      if (first_keyword.empty()) first_keyword = key;
      iarg += 1;
    } else {
      error->all(FLERR, "Pair_coeff ssdem: unknown keyword {}; valid keywords: {}", key,
                 pkddem::keyword_list(coeff_keywords()));
    }
  }
  if (!spec.has_kn) {
    if (!material_name.empty())
      error->all(FLERR, "Pair_coeff ssdem: material {} in {} gives no kn (a stiffness depends "
                 "on the scene, not only on the material): add kn VALUE after it, e.g. S12's "
                 "kn = m (v_max / x_max)^2 for grains of mass m, speed v_max and overlap x_max "
                 "(about 1% of the radius)", material_name, material_path);
    error->all(FLERR, "Pair_coeff ssdem: kn is required: give kn VALUE, or material FILE NAME");
  }
  const std::string problem = spec.finish();
  if (!problem.empty()) error->all(FLERR, "Pair_coeff ssdem: {}", problem);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      material_of(i, j) = material_of(j, i) = spec.m;
      setflag[i][j] = 1;
      count++;
    }
  }
  if (count == 0) error->all(FLERR, "Pair_coeff ssdem: types {} {} select no type pair", arg[0],
                             arg[1]);
}

/* ---------------------------------------------------------------------- */

void PairSSDEM::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Pair style ssdem requires atom style sphere (per-atom radius, mass, "
               "omega and torque)");
  if (force->pair != this)
    error->all(FLERR, "Pair style ssdem cannot be a sub-style of pair_style hybrid");
  // its velocity predictions and contact ages assume one force evaluation per step of dt
  if (update->whichflag == 1 && strncmp(update->integrate_style, "respa", 5) == 0)
    error->all(FLERR, "Pair style ssdem does not support run_style respa: use run_style verlet");
  // pair_modify options that would otherwise be ignored without a word
  if (mix_flag != GEOMETRIC)
    error->all(FLERR, "Pair style ssdem mixes unset type pairs by geometric means only: remove "
               "pair_modify mix {}", mix_flag == ARITHMETIC ? "arithmetic" : "sixthpower");
  if (tail_flag)
    error->all(FLERR, "Pair style ssdem has no tail correction (contact forces have no tail): "
               "remove pair_modify tail yes");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "Pair style ssdem requires ghost atoms to carry velocities: add "
               "'comm_modify vel yes'");

  // resolve every type pair: given, or mixed from I,I and J,J
  const int ntypes = atom->ntypes;
  terms = pkddem::SsdemTerms();
  prediction_requested = false;
  for (int i = 1; i <= ntypes; i++) {
    for (int j = i; j <= ntypes; j++) {
      if (!setflag[i][j]) {
        if (!setflag[i][i] || !setflag[j][j])
          error->all(FLERR, "Pair style ssdem: no pair_coeff for types {} {}, and they cannot "
                     "be mixed without pair_coeff {} {} and {} {}", i, j, i, i, j, j);
        material_of(i, j) = material_of(j, i) = pkddem::mix(material_of(i, i), material_of(j, j));
      }
      const SsdemMaterial &m = material_of(i, j);
      params[i * ntypes1 + j] = params[j * ntypes1 + i] = SsdemParams(m);
      terms.include(m);
    }
  }

  // per type: largest radius (neighbor cutoffs)
  std::vector<double> local_rad(ntypes + 1, 0.0);
  for (int i = 0; i < atom->nlocal; i++)
    local_rad[atom->type[i]] = std::max(local_rad[atom->type[i]], atom->radius[i]);
  // atoms still to come: fixes that insert them (fix pour, fix deposit) report their radius
  for (Fix *ifix : pkdcompat::fix_list(modify))
    for (int t = 1; t <= ntypes; t++)
      local_rad[t] = std::max(local_rad[t], pkdcompat::inserted_radius(ifix, t));
  MPI_Allreduce(local_rad.data(), maxrad.data(), ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
  const double rad_all = *std::max_element(maxrad.begin(), maxrad.end());
  for (int t = 1; t <= ntypes; t++)
    if (maxrad[t] == 0.0) maxrad[t] = rad_all;    // no atoms of type t yet

  // the timestep check runs at the setup (after every fix's init: walls have their
  // materials then) and after each re-neighboring; a new run checks everything anew
  checked_mass.assign(ntypes + 1, std::numeric_limits<double>::max());
  checked_dt = 0.0;
  timestep_warned.clear();
  speed_warned = false;

  if (!fix_state) {
    fix_state = dynamic_cast<SsdemStateKeeper *>(
        pkdcompat::replace_fix(modify, std::string(STATE_FIX_ID) + "_PLACEHOLDER",
                               std::string(STATE_FIX_ID) + " all " + SsdemStateKeeper::STYLE));
    fix_state->set_owner(this);
  }

  fix_rigid = nullptr;
#if !PKDDEM_LIGGGHTS    // (rigid-body masses: LAMMPS only, for now)
  for (Fix *ifix : pkdcompat::fix_list(modify))
    if (ifix->rigid_flag) fix_rigid = ifix;
  if (fix_rigid) comm_forward = 1;
#endif
  contact_mass = atom->rmass;

  // With newton on, a contact of an owned atom and a ghost is computed on one of their two
  // ranks, whose ghost forces LAMMPS sends back; the state fix then sends the ghost's share
  // of the contact history to its owner at each re-neighboring. With newton off (and with
  // comm_style tiled, engine_compat.h), each rank computes every contact of its owned atoms.
  newton_list = pkdcompat::request_size_list(neighbor, this, force, comm);
  slots_built_at = -1;
  overlap_warnings = 0;
  worst_warned_overlap = overlap_warn / 1.25;

  // which build of the block loop runs (they agree bit for bit; docs/pair_ssdem.md), once
  if (!build_reported && comm->me == 0) {
    const std::string msg = std::string("Pair style ssdem: contact blocks run the ") +
        pkddem::ssdem_batch_build() + " build\n";
    if (screen) fputs(msg.c_str(), screen);
    if (logfile) fputs(msg.c_str(), logfile);
  }
  build_reported = true;
}

/* ---------------------------------------------------------------------- */

double PairSSDEM::init_one(int i, int j)
{
  return maxrad[i] + maxrad[j];
}

/* ----------------------------------------------------------------------
   S12's timestep and speed rules, for the spheres as they are now: at the setup and after
   each re-neighboring (fix pour or deposit inserting, fix adapt resizing, create_atoms between
   runs, set type). A type pair's contact time tau is the damped linear oscillator's for its
   kn and en and the reduced mass of its two lightest spheres; a sphere against a fix
   wall/pkd with its own kn or en has its own mass. h > tau/5 is an error, h > tau/20 a
   warning. The fastest sphere (and wall) moving more than SPEED_STEP_FRACTION of the smallest
   radius in one step is a warning, once per run.
------------------------------------------------------------------------- */

static constexpr double SPEED_STEP_FRACTION = 0.1;

void PairSSDEM::check_timestep()
{
  const int ntypes = atom->ntypes;
  const double big = std::numeric_limits<double>::max();
  // one MIN reduction: per type the lightest sphere, then the smallest radius, minus the
  // largest speed squared, and the lowest ID of an atom whose velocity or spin is not finite
  // (NaN passes every min and comparison here, and LAMMPS itself finds it only once it
  // reaches the positions; this part runs with 'check no' too)
  const int n = ntypes + 4;
  check_local.assign(n, big);
  check_global.resize(n);
  const double *rmass = atom->rmass, *radius = atom->radius;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  double **v = atom->v, **omega = atom->omega;
  double rmin = big, minus_v2 = 0.0, not_finite = big;
  for (int i = 0; i < atom->nlocal; i++) {
    check_local[type[i]] = std::min(check_local[type[i]], rmass[i]);
    rmin = std::min(rmin, radius[i]);
    minus_v2 = std::min(minus_v2, -(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]));
    bool finite = true;
    for (int d = 0; d < 3; d++) finite &= std::isfinite(v[i][d]) & std::isfinite(omega[i][d]);
    if (!finite) not_finite = std::min(not_finite, static_cast<double>(tag[i]));
  }
  check_local[ntypes + 1] = rmin;
  check_local[ntypes + 2] = minus_v2;
  check_local[ntypes + 3] = not_finite;
  MPI_Allreduce(check_local.data(), check_global.data(), n, MPI_DOUBLE, MPI_MIN, world);
  if (check_global[ntypes + 3] < big)
    error->all(FLERR, "Pair style ssdem: atom {:.0f} has a velocity or spin that is not finite "
               "(nan or inf) at step {}", check_global[ntypes + 3], update->ntimestep);
  if (!check_flag) return;
  const double *lightest = check_global.data();
  const double dt = update->dt;

  std::vector<const SsdemWallTimestep *> walls;    // fix wall/pkd's: walls with this law
  for (Fix *ifix : pkdcompat::fix_list(modify))
    if (auto *wall = dynamic_cast<const SsdemWallTimestep *>(ifix)) walls.push_back(wall);

  // only what may have got worse: a type with lighter spheres than checked, or a new timestep
  const bool new_dt = dt != checked_dt;
  auto changed = [&](int t) {
    return lightest[t] < big && (new_dt || lightest[t] < checked_mass[t]);
  };
  bool any_changed = false;
  for (int t = 1; t <= ntypes; t++) any_changed |= changed(t);
  if (any_changed) {
    const std::string when =
        update->setupflag ? std::string() : " at step " + std::to_string(update->ntimestep);
    // who: the command; what: the type pair or wall; whose: what the mass is
    auto judge = [&](const std::string &who, const std::string &what, double tau, double kn,
                     double en, const std::string &whose, double mass) {
      if (dt > tau / 5.0)
        error->all(FLERR, "{}: timestep {:.6g} exceeds tau/5 = {:.6g} for {}{} (contact time "
                   "tau = {:.6g} for kn {:.6g}, en {:.6g} and {} {:.6g}); use a timestep of at "
                   "most tau/50 = {:.6g} (S12's recommendation), or pair_style ssdem 'check no' "
                   "to skip this check", who, dt, tau / 5.0, what, when, tau, kn, en, whose,
                   mass, tau / 50.0);
      if (dt > tau / 20.0 && timestep_warned.insert(who + what).second && comm->me == 0)
        error->warning(FLERR, "{}: timestep {:.6g} exceeds tau/20 = {:.6g} for {}{} (contact "
                       "time tau = {:.6g} for kn {:.6g}, en {:.6g} and {} {:.6g}); tau/50 = "
                       "{:.6g} is safe", who, dt, tau / 20.0, what, when, tau, kn, en, whose,
                       mass, tau / 50.0);
    };
    for (int i = 1; i <= ntypes; i++) {
      for (int j = i; j <= ntypes; j++) {
        if (!(changed(i) || changed(j)) || lightest[i] == big || lightest[j] == big) continue;
        const double mu = pkddem::reduced_mass(lightest[i], lightest[j]);
        const SsdemMaterial &m = material_of(i, j);
        judge("Pair style ssdem", "types " + std::to_string(i) + " " + std::to_string(j),
              params_of(i, j).tau_factor * std::sqrt(mu), m.kn, m.en,
              "the reduced mass of their lightest spheres", mu);
      }
    }
    for (const SsdemWallTimestep *wall : walls) {
      for (int t = 1; t <= ntypes; t++) {
        std::size_t w = 0;
        SsdemMaterial m;
        const double factor = changed(t) ? wall->contact_time_factor(t, w, m) : 0.0;
        if (factor <= 0.0) continue;
        judge(wall->timestep_command(),
              "atom type " + std::to_string(t) + " against " + wall->describe_wall(w),
              factor * std::sqrt(lightest[t]), m.kn, m.en, "the type's lightest sphere's mass",
              lightest[t]);
      }
    }
    for (int t = 1; t <= ntypes; t++) checked_mass[t] = std::min(checked_mass[t], lightest[t]);
    checked_dt = dt;
  }

  // the speed rule (S12: keep (v_max + v_wall) h << the smallest radius): a contact starts at
  // most that deep, and its first force step is as long
  const double v_max = std::sqrt(std::max(0.0, -check_global[ntypes + 2]));
  const double s_min = check_global[ntypes + 1];
  double v_wall = 0.0;
  for (const SsdemWallTimestep *wall : walls)
    v_wall = std::max(v_wall, wall->approach_speed_bound());
  const double travel = (v_max + v_wall) * dt;
  if (!speed_warned && s_min < big && travel > SPEED_STEP_FRACTION * s_min) {
    speed_warned = true;
    if (comm->me == 0)
      error->warning(FLERR, "Pair style ssdem: the fastest sphere moves at v_max = {:.6g} "
                     "(walls at up to v_wall = {:.6g}) at step {}: (v_max + v_wall) h = {:.6g} in "
                     "a timestep h = {:.6g} is more than {} of the smallest radius s_min = {:.6g}, "
                     "so contacts begin deep within one step (S12: keep (v_max + v_wall) h << "
                     "s_min); use a timestep of at most {:.6g} (a hundredth of s_min per step), "
                     "or slow the fastest spheres (warned once per run)", v_max, v_wall,
                     update->ntimestep, travel, dt, SPEED_STEP_FRACTION, s_min,
                     0.01 * s_min / (v_max + v_wall));
  }
}

/* ---------------------------------------------------------------------- */

// Where the contact law reads each atom's state: flat pointers into LAMMPS's per-atom arrays
// and the state fix's. Rates: with the end-of-step velocities from which the dashpots' and
// rolling/twisting's velocities are predicted. A force evaluation reads v and the latest
// end-of-step record; one that repeats the last step's (a run's setup, single() between
// steps) reads the drift velocities it used (drift) and the record before (before).
template <bool Rates>
pkddem::SsdemSphereArrays PairSSDEM::sphere_arrays(bool drift, bool before) const
{
  pkddem::SsdemSphereArrays a;
  a.v = flat(atom->v);
  a.omega = flat(atom->omega);
  if (Rates) {
    const SsdemStateKeeper::VelocityRecord &end =
        before ? fix_state->end_before() : fix_state->end_latest();
    a.v_end = flat(end.v);
    a.omega_end = flat(end.omega);
    if (drift) {
      a.v = flat(fix_state->drift_velocities().v);
      a.omega = flat(fix_state->drift_velocities().omega);
    }
  }
  a.radius = atom->radius;
  a.mass = contact_mass;
  return a;
}

// After each re-neighboring (atoms have moved between ranks and been sorted): the mass each
// owned atom collides with, from its rigid body, sent to the ghosts.
void PairSSDEM::update_rigid_masses()
{
  contact_mass = atom->rmass;
#if !PKDDEM_LIGGGHTS
  if (!fix_rigid) return;
  const int nall = atom->nlocal + atom->nghost;
  if (neighbor->ago == 0 || static_cast<int>(mass_rigid.size()) < nall) {
    mass_rigid.resize(atom->nmax);
    int dim = 0;
    const auto *body = static_cast<const int *>(fix_rigid->extract("body", dim));
    const auto *mass_body = static_cast<const double *>(fix_rigid->extract("masstotal", dim));
    for (int i = 0; i < atom->nlocal; i++)
      mass_rigid[i] = (body && mass_body && body[i] >= 0) ? mass_body[body[i]] : atom->rmass[i];
    pkdcompat::forward_comm(comm, this);
  }
  contact_mass = mass_rigid.data();
#endif
}

#if !PKDDEM_LIGGGHTS
int PairSSDEM::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  for (int k = 0; k < n; k++) buf[k] = mass_rigid[list[k]];
  return n;
}

void PairSSDEM::unpack_forward_comm(int n, int first, double *buf)
{
  for (int k = 0; k < n; k++) mass_rigid[first + k] = buf[k];
}
#endif

// Atom i's state from the given velocity records (sphere_arrays), position included.
SsdemSphere PairSSDEM::sphere_from(int i, bool drift, bool before) const
{
  SsdemSphere s = terms_need_prediction()
      ? sphere_arrays<true>(drift, before).sphere<true>(i)
      : sphere_arrays<false>(false, false).sphere<false>(i);
  s.x = Vec3::load(atom->x[i]);
  return s;
}

// The state of atom i at this force evaluation, for fix wall/pkd's contacts.
SsdemSphere PairSSDEM::sphere_now(int i) const
{
  return sphere_from(i, update->setupflag, update->setupflag);
}

// The state the last force evaluation saw, for single() between steps: by then an owned
// atom's velocity is already v(t), so its drift velocity comes from the state fix; a ghost's is
// still the one communicated before the forces. Both predict from the record before the latest.
SsdemSphere PairSSDEM::sphere(int i) const
{
  return sphere_from(i, update->setupflag || i < atom->nlocal, true);
}

/* ---------------------------------------------------------------------- */

// the neighbor list's generation, which the slots must match (inline: called per step)
#if PKDDEM_LIGGGHTS    // no post_neighbor hook in LIGGGHTS: the state fix counts list builds
inline bigint PairSSDEM::list_generation() const
{
  return fix_state ? fix_state->list_builds() : -2;
}
#else
inline bigint PairSSDEM::list_generation() const { return neighbor->ncalls; }
#endif

void PairSSDEM::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  update_rigid_masses();
  // the adapter's loop depends only on whether the terms keep a history and read predicted
  // velocities; the law's variant is the batch's choice (ssdem_batch_eval reads terms)
  pkddem::ssdem_dispatch<4>(terms.history() | terms.rates() << 1, [&](auto choice) {
    constexpr int kChoice = decltype(choice)::value;
    eval<(kChoice & 1) != 0, (kChoice & 2) != 0>();
  });
}

// The contact loop in two passes per block of pairs: the neighbor list is scanned for pairs
// that overlap, which are listed in a batch (core/ssdem_batch.h); the batch's law runs on all
// of them at once, vectorised (flush_batch), and its forces and torques are added to the atoms.
template <bool kHistory, bool kRates> void PairSSDEM::eval()
{
  if (kHistory && slots_built_at != list_generation())
    load_history(fix_state->history_store());

  const pkddem::SsdemNeighborList neighbors = neighbor_list();
  pkddem::SsdemScanArrays arrays;
  arrays.x = flat(atom->x);
  arrays.radius = atom->radius;
  arrays.type = atom->type;
  arrays.type_row = ntypes1;
  if (ntypes1 == 2) arrays.one_param = ntypes1 + 1;    // one type: every pair is (1, 1)
  arrays.id64 = ids64();
  arrays.id32 = ids32();
  if (kHistory) contact_slots.feed(arrays);

  const bool advance = !update->setupflag;    // as stock LAMMPS: setup does not age contacts
  BatchSink sink{this, sphere_arrays<kRates>(!advance, !advance), advance};
  pkddem::ssdem_batch_scan(neighbors, arrays, *batch, &BatchSink::flush<kHistory>, &sink);
  if (kHistory && advance) history_dirty = true;
}

template <bool History>
void PairSSDEM::flush_batch(const pkddem::SsdemSphereArrays &spheres, bool advance)
{
  pkddem::SsdemBatch &b = *batch;
  if (b.size == 0) return;
  pkddem::SsdemHistory *slots = contact_slots.slots();
  pkddem::ssdem_batch_eval(terms, b, spheres, params.data(), slots, update->dt, advance);

  double *f = flat(atom->f);
  double *torque = flat(atom->torque);
  const int nlocal = atom->nlocal;
  for (int k = 0; k < b.size; k++) {
    // the pair in the law's order (ssdem_batch_eval): p is the list's owned i or its j
    const int p = b.first[k], n = b.second[k];
    if (History && advance) slots[b.slot[k]] = b.history(k);
    const double rmin = std::min(spheres.radius[p], spheres.radius[n]);
    if (b.overlap[k] > overlap_warn * rmin) overlap_alarm(p, n, b.overlap[k], rmin);

    // each atom gets its share where owned, or with a newton list (LAMMPS adds a ghost's
    // forces to its owner's); rows by a widened index, so that x, y, z share one address
    const Vec3 force = b.force_on_first(k);
    if (newton_list || p < nlocal) {
      double *fp = f + 3 * std::ptrdiff_t(p), *tp = torque + 3 * std::ptrdiff_t(p);
      (Vec3::load(fp) + force).store(fp);
      (Vec3::load(tp) + b.torque_on_first(k)).store(tp);
    }
    if (newton_list || n < nlocal) {
      double *fn = f + 3 * std::ptrdiff_t(n), *tn = torque + 3 * std::ptrdiff_t(n);
      (Vec3::load(fn) - force).store(fn);
      (Vec3::load(tn) + b.torque_on_second(k)).store(tn);
    }
    if (evflag)
      ev_tally_xyz(p, n, nlocal, newton_list, b.energy[k], 0.0, force.x, force.y, force.z,
                   -b.rho[0][k], -b.rho[1][k], -b.rho[2][k]);
  }
  b.size = 0;
}

/* ---------------------------------------------------------------------- */

void PairSSDEM::overlap_alarm(int i, int j, double overlap, double radius) const
{
  const double frac = overlap / radius;
  // kinetic overlaps scale as kn^-1/2: this kn would bring this one down to overlap/warn
  const double ratio = frac / overlap_warn;
  const SsdemParams &p = params_of(atom->type[i], atom->type[j]);
  const double kn_safe = p.kn * ratio * ratio;
  if (frac > overlap_error) {
    // the likely cause: a step too long for this contact, else a spring too soft for the
    // speed that reaches this overlap against kn (x = v sqrt(mu / kn), undamped)
    const double mu = pkddem::reduced_mass(contact_mass_of(i), contact_mass_of(j));
    const double tau = p.tau_factor * std::sqrt(mu);
    const double dt = update->dt;
    if (dt > tau / 5.0)
      pkdcompat::error_one(lmp, FLERR,
                           "Pair style ssdem: atoms {} and {} overlap by {:.3g} of the smaller "
                           "radius, beyond overlap/error {}: the timestep {:.3g} is too large "
                           "for their contact, above tau/5 (contact time tau = {:.3g} of kn "
                           "{:.3g} and their reduced mass {:.3g}); use a timestep of at most "
                           "tau/50 = {:.3g}",
                           atom->tag[i], atom->tag[j], frac, overlap_error, dt, tau, p.kn, mu,
                           tau / 50.0);
    pkdcompat::error_one(lmp, FLERR,
                         "Pair style ssdem: atoms {} and {} overlap by {:.3g} of the smaller "
                         "radius, beyond overlap/error {}: kn {:.3g} is too soft for their "
                         "approach speed, at least {:.3g} (the speed that reaches this overlap "
                         "against kn, reduced mass {:.3g}); raise kn to about {:.3g} (S12's "
                         "kn = mu (v / x)^2 for that speed and x = overlap/warn {} of the "
                         "radius), or lower the speeds",
                         atom->tag[i], atom->tag[j], frac, overlap_error, p.kn,
                         overlap * std::sqrt(p.kn / mu), mu, kn_safe, overlap_warn);
  }
  // warn on each new worst overlap (25% steps), a handful of times per run and rank
  if (frac > 1.25 * worst_warned_overlap && overlap_warnings < 10) {
    worst_warned_overlap = frac;
    overlap_warnings++;
    error->warning(FLERR, "Pair style ssdem: atoms {} and {} overlap by {:.3g} of the smaller "
                   "radius, beyond overlap/warn {}; kn of about {:.3g} would keep it below{}",
                   atom->tag[i], atom->tag[j], frac, overlap_warn, kn_safe,
                   overlap_warnings == 10 ? " (further overlap warnings on this rank suppressed)"
                                          : "");
  }
}

/* ----------------------------------------------------------------------
   history: neighbor-list slots <-> per-atom store (canonical order: lower ID is p,
   so both atoms of a pair keep identical values)
------------------------------------------------------------------------- */

// The list as the core reads it (LAMMPS's layout).
pkddem::SsdemNeighborList PairSSDEM::neighbor_list() const
{
  pkddem::SsdemNeighborList neighbors;
  neighbors.inum = list->inum;
  neighbors.ilist = list->ilist;
  neighbors.numneigh = list->numneigh;
  neighbors.firstneigh = list->firstneigh;
  neighbors.index_mask = NEIGHMASK;
  return neighbors;
}

// The atoms' IDs in the width of tagint (the other is nullptr).
static_assert(sizeof(tagint) == 4 || sizeof(tagint) == 8, "IDs of 32 or 64 bits");
const std::int64_t *PairSSDEM::ids64() const
{
  return sizeof(tagint) == 8 ? reinterpret_cast<const std::int64_t *>(atom->tag) : nullptr;
}

const std::int32_t *PairSSDEM::ids32() const
{
  return sizeof(tagint) == 4 ? reinterpret_cast<const std::int32_t *>(atom->tag) : nullptr;
}

void PairSSDEM::load_history(pkddem::ContactHistoryStore &store)
{
  contact_slots.load(neighbor_list(), atom->nlocal, ids64(), ids32(), store);
  nlocal_listed = atom->nlocal;
  nall_listed = atom->nlocal + atom->nghost;
  slots_built_at = list_generation();
}

bool PairSSDEM::save_history(pkddem::ContactHistoryStore &store)
{
  // slots of an older list than the current one: the store is already the only record
  if (slots_built_at != list_generation()) return false;
  history_dirty = false;
  // (the atom counts of the list's build: a fix may have added atoms since)
  const int nlocal = nlocal_listed;
  const bool newton = newton_list;
  contact_slots.save(neighbor_list(), newton ? nall_listed : nlocal, ids64(), ids32(), store,
                     [&](int j) { return newton || j < nlocal; });
  return newton_list;
}

const SsdemHistory *PairSSDEM::history_of(int i, int j) const
{
  if (slots_built_at != list_generation()) return nullptr;
  return contact_slots.find(neighbor_list(), i, j);
}

/* ----------------------------------------------------------------------
   one contact, for compute pair/local: fforce = normal force / r, and
   svector = fn, |ft|, ft(3), torque on i (3), torque on j (3), overlap
------------------------------------------------------------------------- */

double PairSSDEM::single(int i, int j, int itype, int jtype, double rsq, double, double,
                         double &fforce)
{
  std::fill(svector, svector + NSINGLE, 0.0);
  fforce = 0.0;
  const double radsum = atom->radius[i] + atom->radius[j];
  if (rsq >= radsum * radsum) return 0.0;

  const SsdemHistory *stored = terms.history() ? history_of(i, j) : nullptr;
  SsdemHistory history = stored ? *stored : SsdemHistory();
  const bool i_is_p = atom->tag[i] < atom->tag[j];
  SsdemContact c;
  if (!pkddem::ssdem_contact_dynamic(terms, params_of(itype, jtype), sphere(i_is_p ? i : j),
                                     sphere(i_is_p ? j : i), history, update->dt, false, c))
    return 0.0;

  const double sign = i_is_p ? 1.0 : -1.0;
  const Vec3 ft = sign * c.tangential_force;
  const Vec3 &ti = i_is_p ? c.torque_p : c.torque_n;
  const Vec3 &tj = i_is_p ? c.torque_n : c.torque_p;
  fforce = c.normal_force / std::sqrt(rsq);
  svector[0] = c.normal_force;
  svector[1] = norm(ft);
  ft.store(svector + 2);
  ti.store(svector + 5);
  tj.store(svector + 8);
  svector[11] = c.overlap;
  return c.energy;
}

/* ---------------------------------------------------------------------- */

// The restart section's layout. Format 2 starts with RESTART_MARK (a value overlap/warn cannot
// have), then the format, the settings, and per type pair the seven values of the material
// keywords (pkddem::ssdem_keywords(): kn kt en et mus mur mut) and its flag (limit_damping, an
// int); format 1, without the mark (files written before limit_damping), starts with
// overlap/warn and has the seven values only. A term with keywords of its own changes the
// record: it needs a new format (and this reader keeps reading the old ones).
static constexpr int RESTART_FORMAT = 2;
static constexpr std::size_t RESTART_VALUES = 7, RESTART_FLAGS = 1;
static_assert(pkddem::SsdemLawTerms::kValues == RESTART_VALUES &&
                  pkddem::SsdemLawTerms::kFlags == RESTART_FLAGS,
              "the material's keywords changed: give the restart records a new RESTART_FORMAT");

// The material keywords' values and flags, in the registry's order.
static std::vector<double SsdemMaterial::*> restart_values()
{
  std::vector<double SsdemMaterial::*> fields;
  for (const pkddem::SsdemKeyword &k : pkddem::ssdem_keywords())
    if (k.value) fields.push_back(k.value);
  return fields;
}

static std::vector<bool SsdemMaterial::*> restart_flags()
{
  std::vector<bool SsdemMaterial::*> fields;
  for (const pkddem::SsdemKeyword &k : pkddem::ssdem_keywords())
    if (k.flag) fields.push_back(k.flag);
  return fields;
}

void PairSSDEM::write_restart(FILE *fp)
{
  const auto value_fields = restart_values();
  const auto flag_fields = restart_flags();
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++) {
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (!setflag[i][j]) continue;
      const SsdemMaterial &m = material_of(i, j);
      double values[RESTART_VALUES];
      for (std::size_t k = 0; k < RESTART_VALUES; k++) values[k] = m.*value_fields[k];
      int flags[RESTART_FLAGS];
      for (std::size_t k = 0; k < RESTART_FLAGS; k++) flags[k] = m.*flag_fields[k] ? 1 : 0;
      fwrite(values, sizeof(double), RESTART_VALUES, fp);
      fwrite(flags, sizeof(int), RESTART_FLAGS, fp);
    }
  }
}

void PairSSDEM::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  const auto value_fields = restart_values();
  const auto flag_fields = restart_flags();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++) {
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (setflag[i][j]) {
        double values[RESTART_VALUES];
        int flags[RESTART_FLAGS] = {};    // (format 1 has none: off)
        if (me == 0) {
          utils::sfread(FLERR, values, sizeof(double), RESTART_VALUES, fp, nullptr, error);
          if (restart_format >= 2)
            utils::sfread(FLERR, flags, sizeof(int), RESTART_FLAGS, fp, nullptr, error);
        }
        MPI_Bcast(values, RESTART_VALUES, MPI_DOUBLE, 0, world);
        MPI_Bcast(flags, RESTART_FLAGS, MPI_INT, 0, world);
        SsdemMaterial &m = material_of(i, j);
        for (std::size_t k = 0; k < RESTART_VALUES; k++) m.*value_fields[k] = values[k];
        for (std::size_t k = 0; k < RESTART_FLAGS; k++) m.*flag_fields[k] = flags[k] != 0;
        material_of(j, i) = m;
      }
    }
  }
}

void PairSSDEM::write_restart_settings(FILE *fp)
{
  fwrite(&RESTART_MARK, sizeof(double), 1, fp);
  fwrite(&RESTART_FORMAT, sizeof(int), 1, fp);
  fwrite(&overlap_warn, sizeof(double), 1, fp);
  fwrite(&overlap_error, sizeof(double), 1, fp);
  fwrite(&check_flag, sizeof(int), 1, fp);
}

void PairSSDEM::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    // format 2's mark, or format 1's overlap/warn
    double first = 0.0;
    utils::sfread(FLERR, &first, sizeof(double), 1, fp, nullptr, error);
    restart_format = 1;
    if (first == RESTART_MARK) {
      utils::sfread(FLERR, &restart_format, sizeof(int), 1, fp, nullptr, error);
      if (restart_format != RESTART_FORMAT)
        error->one(FLERR, "Pair style ssdem: the restart file's coefficients are in format {}; "
                   "this build reads formats 1 and {} (write it again with this build, or give "
                   "pair_style and pair_coeff after read_restart)", restart_format,
                   RESTART_FORMAT);
      utils::sfread(FLERR, &overlap_warn, sizeof(double), 1, fp, nullptr, error);
    } else {
      overlap_warn = first;
    }
    utils::sfread(FLERR, &overlap_error, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &check_flag, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&overlap_warn, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&overlap_error, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&check_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&restart_format, 1, MPI_INT, 0, world);
}

/* ---------------------------------------------------------------------- */

double PairSSDEM::memory_usage()
{
  return Pair::memory_usage() + contact_slots.memory_bytes();
}
