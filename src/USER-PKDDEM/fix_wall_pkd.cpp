/* pkddem: fix wall/pkd. Geometry, motion and the contact law live in core/; this file maps
   LAMMPS (or LIGGGHTS 3.8: PKDDEM_LIGGGHTS, see engine_compat.h) atoms, commands, migration
   and restart files onto them. */

#include "fix_wall_pkd.h"

#include "pair_ssdem.h"
#include "pkddem_citations.h"

#include "core/keyword_list.h"
#include "core/stl_file.h"
#include "core/wall_tessellation.h"

#include "engine/engine_compat.h"
#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "update.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;
using pkddem::SsdemContact;
using pkddem::SsdemHistory;
using pkddem::SsdemSphere;
using pkddem::Vec3;
using pkddem::WallSpec;

// What may follow "fix ID group wall/pkd": a wall type, stl or file.
static std::vector<std::string> fix_wall_types()
{
  std::vector<std::string> types = pkddem::wall_type_names();
  types.emplace_back("stl");
  types.emplace_back("file");
  return types;
}

// An STL mesh's keywords: its scale and shift, the axis of its spin (orient, through the
// shift), and the walls' motion, material and display keywords; the triangles are its geometry.
static std::vector<std::string> stl_keywords()
{
  std::vector<std::string> valid = {"scale", "origin", "smooth-angle", "orient"};
  for (const pkddem::WallKeyword &k : pkddem::wall_keywords())
    if (k.kind != pkddem::WallKeywordKind::Geometry) valid.emplace_back(k.name);
  return valid;
}

/* ----------------------------------------------------------------------
   fix ID group wall/pkd TYPE geometry... [motion...] [material...] [transparency T]
   fix ID group wall/pkd stl FILE [scale s] [origin x y z] [motion...] [material...]
   fix ID group wall/pkd file WALLS_FILE
   each followed (or interleaved) by the fix's own keyword: [vtk N FILE]
------------------------------------------------------------------------- */

FixWallPkd::FixWallPkd(LAMMPS *lmp, int narg, char **arg) :
    FixPerAtomState(lmp, narg, arg), hard(false), history_size(0), history(nullptr), pair(nullptr),
    totals_summed(false)
{
  pkddem_cite(lmp, cite_pkddem_ssdem);
  pkddem_cite(lmp, cite_pkddem_hsdem);
  if (narg < 4)
    error->all(FLERR, "Fix wall/pkd: expected a wall type; valid wall types: {}",
               pkddem::keyword_list(fix_wall_types()));
  const std::vector<std::string> types = fix_wall_types();
  if (std::find(types.begin(), types.end(), arg[3]) == types.end())
    error->all(FLERR, "Fix wall/pkd: unknown wall type {}; valid wall types: {}", arg[3],
               pkddem::keyword_list(types));
  // the fix's own keywords are taken out before the walls' words are read (an stl or wall
  // file's name stays, whatever it is)
  std::vector<char *> wall_args(arg, arg + 4);
  int k = 4;
  if (narg > 4 && (strcmp(arg[3], "stl") == 0 || strcmp(arg[3], "file") == 0))
    wall_args.push_back(arg[k++]);
  for (; k < narg; k++) {
    if (strcmp(arg[k], "vtk") != 0) {
      wall_args.push_back(arg[k]);
      continue;
    }
    if (k + 2 >= narg) error->all(FLERR, "Fix wall/pkd: vtk needs N (steps) and FILE");
    char *end = nullptr;
    const long every = std::strtol(arg[k + 1], &end, 10);
    if (end == arg[k + 1] || *end != '\0' || every <= 0 || every > 1000000000L)
      error->all(FLERR, "Fix wall/pkd: vtk N must be a positive whole number of steps, not {}",
                 arg[k + 1]);
    vtk_every = static_cast<int>(every);
    vtk_file = arg[k + 2];
    k += 2;
  }
  narg = static_cast<int>(wall_args.size());
  arg = wall_args.data();
  if (strcmp(arg[3], "file") == 0) {
    if (narg != 5) error->all(FLERR, "Fix wall/pkd: file takes one argument, the wall file");
    std::string problem;
    if (!pkddem::read_wall_file(arg[4], walls, problem))
      error->all(FLERR, "Fix wall/pkd: {}", problem);
    walls_from = std::string("wall file ") + arg[4];
  } else {
    parse_inline(narg, arg);
  }

  vector_flag = 1;
  size_vector = kOutputColumns;
  array_flag = 1;
  output_rows = mesh ? 1 : static_cast<int>(walls.size());
  size_array_rows = output_rows;
  size_array_cols = kOutputColumns;
  global_freq = 1;
  extvector = 1;
  extarray = 1;
  create_attribute = 1;
  if (vtk_every > 0) nevery = vtk_every;
  history_size = mesh ? pkddem::kMeshSlotsPerAtom * pkddem::kMeshSlotDoubles
                      : static_cast<int>(walls.size()) * SsdemHistory::size;
  pkdcompat::set_maxexchange(this, comm, history_size);
  rows_local.assign(static_cast<std::size_t>(output_rows) * kOutputColumns, 0.0);
  rows = rows_local;
  std::fill(totals, totals + kOutputColumns, 0.0);

  attach_per_atom(RestartRecords::Yes);
}

FixWallPkd::~FixWallPkd()
{
  memory->destroy(history);
  memory->destroy(atom_out);
}

void FixWallPkd::parse_inline(int narg, char **arg)
{
  std::vector<std::string> words;
  for (int k = 4; k < narg; k++) words.emplace_back(arg[k]);

  if (strcmp(arg[3], "stl") == 0) {
    if (words.empty()) error->all(FLERR, "Fix wall/pkd: stl needs a FILE");
    const std::string path = words[0];
    double scale = 1.0;
    Vec3 shift{};
    double smooth_angle_deg = 30.0;
    std::vector<std::string> rest = {"type", "plane"};
    for (std::size_t k = 1; k < words.size();) {
      if (words[k] == "scale") {
        if (k + 1 >= words.size()) error->all(FLERR, "Fix wall/pkd: stl scale needs a value");
        scale = utils::numeric(FLERR, words[k + 1], false, lmp);
        if (!(scale > 0.0)) error->all(FLERR, "Fix wall/pkd: stl scale must be > 0, not {}",
                                       words[k + 1]);
        k += 2;
      } else if (words[k] == "origin") {
        if (k + 3 >= words.size())
          error->all(FLERR, "Fix wall/pkd: stl origin needs 3 values");
        shift = {utils::numeric(FLERR, words[k + 1], false, lmp),
                 utils::numeric(FLERR, words[k + 2], false, lmp),
                 utils::numeric(FLERR, words[k + 3], false, lmp)};
        k += 4;
      } else if (words[k] == "smooth-angle") {
        if (k + 1 >= words.size())
          error->all(FLERR, "Fix wall/pkd stl: smooth-angle needs a value (degrees)");
        smooth_angle_deg = utils::numeric(FLERR, words[k + 1], false, lmp);
        // above 90 degrees the faces of a right-angled (or sharper) concave corner would merge
        // into one contact, and the sphere would sink through the other face
        if (!(smooth_angle_deg >= 0.0 && smooth_angle_deg < 90.0))
          error->all(FLERR, "Fix wall/pkd stl: smooth-angle must lie in [0, 90) degrees, not {}",
                     words[k + 1]);
        k += 2;
      } else {
        // a wall keyword and its values, for parse_wall
        const std::string &key = words[k];
        const std::vector<std::string> valid = stl_keywords();
        if (std::find(valid.begin(), valid.end(), key) == valid.end())
          error->all(FLERR, "Fix wall/pkd stl: unknown keyword {}; valid keywords: {}; and "
                     "the fix's own: vtk N FILE", key, pkddem::keyword_list(valid));
        const auto &table = pkddem::wall_keywords();
        const auto entry = std::find_if(table.begin(), table.end(), [&](const auto &w) {
          return key == w.name;
        });
        const std::size_t end = std::min(words.size(), k + 1 + entry->values);
        rest.insert(rest.end(), words.begin() + k, words.begin() + end);
        k = end;
      }
    }
    WallSpec common;
    const std::string problem = pkddem::parse_wall(rest, common);
    if (!problem.empty()) error->all(FLERR, "Fix wall/pkd stl: {}", problem);
    std::vector<pkddem::WallGeometry> triangles;
    std::string stl_problem;
    if (!pkddem::read_stl(path, scale, shift, triangles, stl_problem))
      error->all(FLERR, "Fix wall/pkd: {}", stl_problem);
    walls_from = "STL file " + path;
    // soft contacts see one mesh; fix hsdem's hard collisions see the facets as triangles
    std::vector<std::array<Vec3, 3>> corners;
    for (const auto &t : triangles) {
      WallSpec w = common;
      w.geometry = t;
      walls.push_back(w);
      corners.push_back({t.origin, t.origin + t.vertex1, t.origin + t.vertex2});
    }
    mesh = std::make_unique<pkddem::MeshSurface>();
    const std::string mesh_problem = mesh->build(corners);
    if (!mesh_problem.empty()) error->all(FLERR, "Fix wall/pkd: {}: {}", path, mesh_problem);
    mesh->set_smooth_angle(smooth_angle_deg * 3.14159265358979323846 / 180.0);
    mesh_spec = common;
    // the mesh's torque is about its origin shift, which moves with it; it spins about orient
    // through it
    mesh_spec.geometry.origin = shift;
    for (std::size_t v = 0; v < mesh->vertex_count(); v++) {
      const Vec3 r = mesh->vertex(static_cast<int>(v)) - shift;
      const Vec3 off_axis = r - pkddem::dot(r, mesh_spec.geometry.orient) * mesh_spec.geometry.orient;
      mesh_spin_reach = std::max(mesh_spin_reach, pkddem::norm(off_axis));
    }
    return;
  }

  words.insert(words.begin(), {"type", arg[3]});
  WallSpec w;
  const std::string problem = pkddem::parse_wall(words, w);
  if (!problem.empty())
    error->all(FLERR, "Fix wall/pkd: {}{}", problem,
               problem.rfind("unknown wall keyword", 0) == 0 ? "; and the fix's own: vtk N FILE"
                                                             : "");
  walls.push_back(w);
}

// fix hsdem's hard collisions see a mesh's facets as triangle walls of their own, each moved
// by the mesh's motion: a spin would turn each about its own corner, not the mesh about its
// origin
void FixWallPkd::make_hard()
{
  if (mesh && mesh_spec.motion.ang_speed != 0.0)
    error->all(FLERR, "Fix hsdem: walls: fix wall/pkd {} spins an STL mesh (ang-speed {}), which "
               "fix hsdem does not follow: its hard collisions see the facets as triangles of "
               "their own", id, mesh_spec.motion.ang_speed);
  hard = true;
}

std::string FixWallPkd::describe_mesh() const
{
  return "the mesh of " + std::to_string(mesh->facet_count()) + " facets in " + walls_from +
      " of fix wall/pkd " + id;
}

std::string FixWallPkd::describe_wall(std::size_t w) const
{
  if (mesh && !hard) return describe_mesh();
  std::string out =
      "wall " + std::to_string(w + 1) + " (" + pkddem::wall_type_name(walls[w].geometry.type);
  if (!walls_from.empty()) out += " of " + std::to_string(walls.size()) + " in " + walls_from;
  return out + ") of fix wall/pkd " + id;
}

int FixWallPkd::setmask()
{
  return POST_FORCE | (vtk_every > 0 ? END_OF_STEP : 0);
}

/* ---------------------------------------------------------------------- */

void FixWallPkd::init()
{
  // (no post_force_respa: under respa the walls would silently apply no force)
  if (update->whichflag == 1 && strncmp(update->integrate_style, "respa", 5) == 0)
    error->all(FLERR, "Fix wall/pkd does not support run_style respa: use run_style verlet");
  if (hard) return;
  pair = dynamic_cast<PairSSDEM *>(force->pair_match("ssdem", 1));
  if (!pair || force->pair != pair)
    error->all(FLERR, "Fix wall/pkd {} requires pair_style ssdem (walls take its materials): "
               "define pair_style ssdem and its pair_coeff before the run, or, for hard-sphere "
               "walls, list the fix in fix hsdem's walls keyword", id);
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix wall/pkd requires atom style sphere");

  // each wall's material against each particle type: the particle's own, overridden by the
  // values the wall gives
  const int ntypes = atom->ntypes;
  params.assign(walls.size() * (ntypes + 1), pkddem::SsdemParams());
  stiffest_wall.assign(ntypes + 1, 0);
  stiffest_material.assign(ntypes + 1, pkddem::SsdemMaterial());
  wall_speed_bound = 0.0;
  terms = pkddem::SsdemTerms();
  // a mesh's facets share one motion and material: its first stands for all
  const std::size_t soft_walls = mesh ? 1 : walls.size();
  for (std::size_t w = 0; w < soft_walls; w++) {
    const pkddem::SsdemMaterialSpec &given = walls[w].material;
    // read under the hard-sphere rule (the wall could have been one of fix hsdem's): as a soft
    // wall, its en and et obey pair_coeff ssdem's
    std::string key;
    const std::string problem =
        given.restitution_problems(pkddem::RestitutionLaw::SoftSphere, &key);
    if (!problem.empty())
      error->all(FLERR, "Fix wall/pkd: {}: {}; {} is a soft wall (pair_style ssdem)", key,
                 problem, describe_wall(w));
    wall_speed_bound = std::max(wall_speed_bound,
                                mesh ? pkddem::wall_speed_bound(mesh_spec, mesh_spin_reach)
                                     : pkddem::wall_speed_bound(walls[w]));
    for (int t = 1; t <= ntypes; t++) {
      pkddem::SsdemMaterial m = pair->type_material(t);
      given.apply_given(m);
      params[w * (ntypes + 1) + t] = pkddem::SsdemParams(m);
      if (w == 0 || params[w * (ntypes + 1) + t].tau_factor <
                        params[stiffest_wall[t] * (ntypes + 1) + t].tau_factor) {
        stiffest_wall[t] = w;
        stiffest_material[t] = m;
      }
      terms.include(m);
    }
  }
  if (terms.rates()) pair->request_prediction();

  if (mesh) {
    // the search grid's cells are at least the largest sphere's radius (in the mesh's own
    // frame: the mesh only translates, so the grid never needs rebuilding as it moves)
    double rmax_local = 0.0, rmax = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) rmax_local = std::max(rmax_local, atom->radius[i]);
    MPI_Allreduce(&rmax_local, &rmax, 1, MPI_DOUBLE, MPI_MAX, world);
    if (rmax != mesh_grid_reach) {
      mesh->build_grid(rmax);
      mesh_grid_reach = rmax;
    }
  }
}

double FixWallPkd::contact_time_factor(int t, std::size_t &wall,
                                       pkddem::SsdemMaterial &material) const
{
  if (hard || walls.empty() || t >= static_cast<int>(stiffest_wall.size())) return 0.0;
  wall = stiffest_wall[t];
  material = stiffest_material[t];
  return params[wall * stiffest_wall.size() + t].tau_factor;
}

void FixWallPkd::setup(int)
{
  if (vtk_every > 0) write_vtk();
  if (hard) return;
  contacts(false);    // as the pair style: a run's setup does not age contacts
}

void FixWallPkd::post_force(int)
{
  if (hard) return;
  contacts(true);
}

void FixWallPkd::end_of_step()
{
  write_vtk();
}

// The walls where they are at this step: an analytic wall's row number (from 1, as f_ID[i])
// is its triangles' "wall" field; a mesh is wall 1.
void FixWallPkd::write_vtk()
{
  const bigint step = update->ntimestep;
  if (step == vtk_last_step) return;    // (the next run's setup, at the step this one ended)
  vtk_last_step = step;
  if (comm->me != 0) return;
  const double time = pkdcompat::simulation_time(update, step);
  const Vec3 lo = Vec3::load(domain->boxlo), hi = Vec3::load(domain->boxhi);
  pkddem::Tessellation surfaces;
  if (mesh) {
    pkddem::tessellate_mesh(*mesh, pkddem::wall_pose_at(mesh_spec, time), 1, surfaces);
  } else {
    for (std::size_t w = 0; w < walls.size(); w++)
      pkddem::tessellate_wall(walls[w], time, lo, hi, static_cast<int>(w) + 1, surfaces);
  }
  char when[64];
  std::snprintf(when, sizeof when, " at step %lld, time %.17g", static_cast<long long>(step),
                time);
  const std::string path = pkddem::vtk_file_name(vtk_file, static_cast<long long>(step));
  const std::string problem = pkddem::write_vtk_polydata(
      path, std::string("pkddem fix wall/pkd ") + id + " walls" + when, surfaces);
  if (!problem.empty()) error->one(FLERR, "Fix wall/pkd {} vtk: {}", id, problem);
}

void FixWallPkd::request_atom_output()
{
  if (atom_out) return;
  memory->grow(atom_out, std::max(atom->nmax, 1), kAtomColumns, "wall/pkd:atom_out");
  for (int i = 0; i < atom->nmax; i++) std::fill(atom_out[i], atom_out[i] + kAtomColumns, 0.0);
}

// A contact's force and torque on atom i, and what the atom exerts on the wall in its output
// row: the opposite force at the contact point (at lever `arm` from the wall's origin) and
// the couple, and one more contact.
void FixWallPkd::apply_contact(int i, std::size_t row, const SsdemContact &c, const Vec3 &arm)
{
  double **f = atom->f, **torque = atom->torque;
  f[i][0] += c.force.x;
  f[i][1] += c.force.y;
  f[i][2] += c.force.z;
  torque[i][0] += c.torque_p.x;
  torque[i][1] += c.torque_p.y;
  torque[i][2] += c.torque_p.z;
  const Vec3 wall_torque = cross(arm, -c.force) + c.torque_n;
  double *out = &rows_local[row * kOutputColumns];
  out[0] -= c.force.x;
  out[1] -= c.force.y;
  out[2] -= c.force.z;
  out[3] += wall_torque.x;
  out[4] += wall_torque.y;
  out[5] += wall_torque.z;
  out[6] += 1.0;
  if (atom_out) {
    atom_out[i][0] += 1.0;
    atom_out[i][1] += c.force.x;
    atom_out[i][2] += c.force.y;
    atom_out[i][3] += c.force.z;
  }
}

/* ---------------------------------------------------------------------- */

void FixWallPkd::contacts(bool advance)
{
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask, *type = atom->type;
  const int nlocal = atom->nlocal, ntypes1 = atom->ntypes + 1;
  const double dt = update->dt;
  const double time = pkdcompat::simulation_time(update, update->ntimestep);
  const double fatal = pair->overlap_error_fraction();

  std::fill(rows_local.begin(), rows_local.end(), 0.0);
  totals_summed = false;
  if (atom_out)
    for (int i = 0; i < nlocal; i++) std::fill(atom_out[i], atom_out[i] + kAtomColumns, 0.0);
  if (mesh) {
    mesh_contacts(advance);
    return;
  }

  for (std::size_t w = 0; w < walls.size(); w++) {
    const pkddem::WallGeometry now = pkddem::wall_at(walls[w], time);
    const Vec3 spin = pkddem::wall_spin(walls[w]);
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      double *slot = history[i] + w * SsdemHistory::size;
      pkddem::WallContact touch;
      const Vec3 centre = Vec3::load(x[i]);
      if (!pkddem::wall_contact(now, centre, radius[i], touch)) {
        SsdemHistory::clear(slot);
        continue;
      }
      if (touch.overlap > fatal * radius[i])
        pkdcompat::error_one(lmp, FLERR, "Fix wall/pkd: atom {} overlaps {} by {:.3g} of its "
                   "radius ({:.3g}) at step {}, beyond pair_style ssdem's overlap/error {}. If at "
                   "the first step, the atom starts inside the wall: create atoms clear of it; "
                   "otherwise it moved too far in one step: reduce the timestep, or raise kn (the "
                   "wall's own kn keyword, else the atom type's pair_coeff kn)", atom->tag[i],
                   describe_wall(w), touch.overlap / radius[i], touch.overlap,
                   update->ntimestep, fatal);

      // as pair ssdem sees it (at a run's setup, the last step's velocities)
      const SsdemSphere s = pair->sphere_now(i);

      SsdemHistory h = SsdemHistory::unpack(slot);
      SsdemContact c;
      const Vec3 wall_v = pkddem::wall_velocity_at(walls[w], now, touch.point, time);
      pkddem::ssdem_wall_contact_dynamic(terms, params[w * ntypes1 + type[i]], s, touch.normal,
                                         touch.overlap, wall_v, spin, h, dt, advance, c);
      if (advance) h.pack(slot);

      apply_contact(i, w, c, touch.point - now.origin);
    }
  }
}

// An STL mesh: each atom's contacts by the mesh's one-contact-per-surface rule, each with the
// history of its slot (core/mesh_surface.h).
void FixWallPkd::mesh_contacts(bool advance)
{
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask, *type = atom->type;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;
  const double time = pkdcompat::simulation_time(update, update->ntimestep);
  const double fatal = pair->overlap_error_fraction();
  // the mesh's frame is its frame at time 0 (the grid's), moved and turned by its motion
  const pkddem::WallPose pose = pkddem::wall_pose_at(mesh_spec, time);
  const pkddem::WallGeometry now = pkddem::wall_at(mesh_spec, time);
  const Vec3 spin = pkddem::wall_spin(mesh_spec);

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const Vec3 centre = Vec3::load(x[i]);
    mesh->contacts(pose.to_body(centre), radius[i], mesh_found);
    if (!pkddem::assign_mesh_slots(*mesh, mesh_found, history[i], pkddem::kMeshSlotsPerAtom,
                                   mesh_slot_of))
      pkdcompat::error_one(lmp, FLERR, "Fix wall/pkd: atom {} touches {} in {} places at step "
                 "{}, more than the {} contacts one sphere may have with one mesh (a sphere "
                 "far larger than the facets, or deep in a concave pocket)", atom->tag[i],
                 describe_mesh(), mesh_found.size(), update->ntimestep,
                 pkddem::kMeshSlotsPerAtom);
    if (mesh_found.empty()) continue;
    // as pair ssdem sees it (at a run's setup, the last step's velocities)
    const SsdemSphere s = pair->sphere_now(i);
    for (std::size_t k = 0; k < mesh_found.size(); k++) {
      const pkddem::MeshContact &touch = mesh_found[k];
      if (touch.overlap > fatal * radius[i])
        pkdcompat::error_one(lmp, FLERR, "Fix wall/pkd: atom {} overlaps {} by {:.3g} of its "
                   "radius ({:.3g}) at step {}, beyond pair_style ssdem's overlap/error {}. If at "
                   "the first step, the atom starts inside the wall: create atoms clear of it; "
                   "otherwise it moved too far in one step: reduce the timestep, or raise kn (the "
                   "wall's own kn keyword, else the atom type's pair_coeff kn)", atom->tag[i],
                   describe_mesh(), touch.overlap / radius[i], touch.overlap,
                   update->ntimestep, fatal);
      const Vec3 point = pose.from_body(touch.point);
      const Vec3 normal = pose.turn(touch.normal);
      double *slot = history[i] + mesh_slot_of[k] * pkddem::kMeshSlotDoubles + 2;
      SsdemHistory h = SsdemHistory::unpack(slot);
      SsdemContact c;
      const Vec3 wall_v = pkddem::wall_velocity_at(mesh_spec, now, point, time);
      pkddem::ssdem_wall_contact_dynamic(terms, params[type[i]], s, normal, touch.overlap,
                                         wall_v, spin, h, dt, advance, c);
      if (advance) h.pack(slot);

      apply_contact(i, 0, c, point - now.origin);
    }
  }
}

// The step's rows summed over ranks (one reduction for all of them), and the global vector as
// their sum; once per step, when output first asks.
void FixWallPkd::sum_output()
{
  if (totals_summed) return;
  MPI_Allreduce(rows_local.data(), rows.data(), static_cast<int>(rows.size()), MPI_DOUBLE,
                MPI_SUM, world);
  std::fill(totals, totals + kOutputColumns, 0.0);
  for (int w = 0; w < output_rows; w++)
    for (int k = 0; k < kOutputColumns; k++) totals[k] += rows[w * kOutputColumns + k];
  totals_summed = true;
}

double FixWallPkd::compute_vector(int n)
{
  sum_output();
  return totals[n];
}

double FixWallPkd::compute_array(int wall, int column)
{
  sum_output();
  return rows[wall * kOutputColumns + column];
}

/* ---------------------------------------------------------------------- */

double FixWallPkd::memory_usage()
{
  return static_cast<double>(atom->nmax) * (history_size + (atom_out ? kAtomColumns : 0)) *
      sizeof(double);
}

// (the per-atom output is made anew at each step's forces: grown, never sent)
void FixWallPkd::grow_arrays(int nmax)
{
  memory->grow(history, nmax, std::max(history_size, 1), "wall/pkd:history");
  if (atom_out) memory->grow(atom_out, nmax, kAtomColumns, "wall/pkd:atom_out");
}

void FixWallPkd::copy_arrays(int i, int j, int)
{
  std::copy(history[i], history[i] + history_size, history[j]);
  if (atom_out) std::copy(atom_out[i], atom_out[i] + kAtomColumns, atom_out[j]);
}

void FixWallPkd::set_arrays(int i)
{
  std::fill(history[i], history[i] + history_size, 0.0);
  if (atom_out) std::fill(atom_out[i], atom_out[i] + kAtomColumns, 0.0);
}

int FixWallPkd::pack_exchange(int i, double *buf)
{
  std::copy(history[i], history[i] + history_size, buf);
  return history_size;
}

int FixWallPkd::unpack_exchange(int nlocal, double *buf)
{
  std::copy(buf, buf + history_size, history[nlocal]);
  return history_size;
}

// An atom's restart record: its length, RESTART_MARK (so that a later layout of the histories
// is told from this one by the mark, not by a length that another wall count can match;
// records written before the mark start with a spring), then the histories.
int FixWallPkd::pack_restart(int i, double *buf)
{
  buf[0] = history_size + 2;
  buf[1] = PairSSDEM::RESTART_MARK;
  std::copy(history[i], history[i] + history_size, buf + 2);
  return history_size + 2;
}

void FixWallPkd::unpack_restart(int nlocal, int nth)
{
  int count = 0;
  const double *record = restart_record(nlocal, nth, count);
  // (records written before the mark have the same layout, without it)
  const bool marked = count >= 1 && record[0] == PairSSDEM::RESTART_MARK;
  const int stored = marked ? count - 1 : count;
  if (stored == history_size) {
    const double *values = marked ? record + 1 : record;
    std::copy(values, values + history_size, history[nlocal]);
    return;
  }
  if (mesh)
    error->one(FLERR, "Fix wall/pkd {}: the restart file holds {} doubles of wall history per "
               "atom, this fix's mesh has {} ({} contact slots): was it written with another "
               "wall, or by a version that made each STL facet a wall?", id, stored,
               history_size, pkddem::kMeshSlotsPerAtom);
  error->one(FLERR, "Fix wall/pkd {}: the restart file holds history for {} walls, this fix "
             "has {}", id, stored / SsdemHistory::size, walls.size());
}

int FixWallPkd::size_restart(int)
{
  return history_size + 2;
}

int FixWallPkd::maxsize_restart()
{
  return history_size + 2;
}
