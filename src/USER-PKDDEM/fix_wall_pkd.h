/* pkddem: fix wall/pkd, pkdgrav's walls with pair_style ssdem's contact law. The LAMMPS and
   LIGGGHTS 3.8 adapter around core/wall_geometry.h, core/wall_spec.h and ssdem_wall_contact()
   (LIGGGHTS's differences: engine_compat.h and the `#if PKDDEM_LIGGGHTS` blocks). */
#ifndef LMP_FIX_WALL_PKD_H
#define LMP_FIX_WALL_PKD_H

#include "engine/engine_compat.h"
#include "engine/fix_per_atom_state.h"
#include "fix.h"
#include "ssdem_wall_link.h"

#include "core/mesh_surface.h"
#include "core/ssdem_contact.h"
#include "core/wall_motion.h"

#include <memory>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class PairSSDEM;

class FixWallPkd : public FixPerAtomState, public SsdemWallTimestep {
 public:
  FixWallPkd(class LAMMPS *, int, char **);
  ~FixWallPkd() override;
  static Fix *creator(LAMMPS *lmp, int narg, char **arg) { return new FixWallPkd(lmp, narg, arg); }
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void end_of_step() override;
  double compute_vector(int) override;
  double compute_array(int, int) override;

  // fix hsdem collides its spheres with these walls as hard surfaces: the wall then applies no
  // soft-contact forces and needs no pair style.
  void make_hard();
  const std::vector<pkddem::WallSpec> &wall_specs() const { return walls; }
  // SsdemWallTimestep: for pair ssdem's timestep and speed checks (and describe_wall for
  // messages of fix hsdem's and this fix's own)
  std::string timestep_command() const override { return std::string("Fix wall/pkd ") + id; }
  std::string describe_wall(std::size_t w) const override;
  double contact_time_factor(int t, std::size_t &wall,
                             pkddem::SsdemMaterial &material) const override;
  double approach_speed_bound() const override { return hard ? 0.0 : wall_speed_bound; }
  // compute wall/pkd/atom asks at its init: from then on each step keeps, per local atom, its
  // number of contacts with these walls and the force they exert on it (a scene without the
  // compute keeps nothing)
  static constexpr int kAtomColumns = 4;
  void request_atom_output();
  double **atom_output() const { return atom_out; }

  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
#if PKDDEM_LIGGGHTS
  // no fmt-style error messages in LIGGGHTS 3.8's Error (FmtError, liggghts_compat.h)
  FmtError error{Pointers::error};
#endif

 private:
  std::vector<pkddem::WallSpec> walls;    // an STL file's facets as triangle walls for fix hsdem
  // an STL file as one mesh wall (soft contacts): its facets, its motion and material
  std::unique_ptr<pkddem::MeshSurface> mesh;
  pkddem::WallSpec mesh_spec;
  double mesh_spin_reach = 0.0;    // the mesh's farthest vertex from its spin axis
  double mesh_grid_reach = -1.0;    // the sphere radius the mesh's search grid was sized for
  std::vector<pkddem::MeshContact> mesh_found;
  std::vector<int> mesh_slot_of;
  std::string walls_from;    // "STL file F" or "wall file F", or "" for one wall given inline
  bool hard;    // used by fix hsdem (see make_hard)
  // doubles per atom: one SsdemHistory per wall, or for a mesh kMeshSlotsPerAtom contact slots
  int history_size;
  double **history;    // per atom, history_size

  PairSSDEM *pair;
  pkddem::SsdemTerms terms;
  std::vector<pkddem::SsdemParams> params;    // [wall * (ntypes + 1) + type]
  std::vector<std::size_t> stiffest_wall;     // per type: the wall of shortest contact time
  std::vector<pkddem::SsdemMaterial> stiffest_material;    // per type: with that wall
  double wall_speed_bound = 0.0;

  // per wall (an STL mesh is one), kOutputColumns values: the force and torque (about the
  // wall's origin) the particles exert on it, and the number of contacts; summed over ranks
  // when first asked for in a step (rows), and over the walls (totals, the global vector)
  static constexpr int kOutputColumns = 7;
  int output_rows;
  std::vector<double> rows_local, rows;
  double totals[kOutputColumns];
  bool totals_summed;
  void sum_output();
  double **atom_out = nullptr;    // per atom, kAtomColumns, once requested

  // vtk N FILE: the walls as triangles every N steps (and at setup), rank 0 writing
  int vtk_every = 0;
  std::string vtk_file;
  bigint vtk_last_step = -1;
  void write_vtk();

  void parse_inline(int narg, char **arg);
  void contacts(bool advance);
  void mesh_contacts(bool advance);
  void apply_contact(int i, std::size_t row, const pkddem::SsdemContact &c,
                     const pkddem::Vec3 &arm);
  std::string describe_mesh() const;
};

}    // namespace LAMMPS_NS

#endif
