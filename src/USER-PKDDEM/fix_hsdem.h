/* pkddem: fix hsdem, hard-sphere event collisions in the leapfrog drift. The LAMMPS and
   LIGGGHTS 3.8 adapter around core/hard_sphere.h and core/hsdem_drift.h: kicks, gathers local
   and ghost spheres, runs the event-driven drift with the ranks kept in step (see
   docs/fix_hsdem.md), and writes the result back (LIGGGHTS's differences: engine_compat.h and
   the `#if PKDDEM_LIGGGHTS` block). */
#ifndef LMP_FIX_HSDEM_H
#define LMP_FIX_HSDEM_H

#include "engine/engine_compat.h"
#include "engine/fix_per_atom_state.h"
#include "fix.h"

#include "core/hsdem_drift.h"

#include <mpi.h>

#include <cstdio>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixHsdem : public FixPerAtomState {
 public:
  FixHsdem(class LAMMPS *, int, char **);
  ~FixHsdem() override;
  static Fix *creator(LAMMPS *lmp, int narg, char **arg) { return new FixHsdem(lmp, narg, arg); }
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void pre_exchange() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
#if PKDDEM_LIGGGHTS
  // LIGGGHTS's fix communication has older names, and pack_comm returns the values per atom;
  // no fmt-style error messages in LIGGGHTS 3.8's Error (FmtError, liggghts_compat.h)
  int pack_comm(int n, int *list, double *buf, int pbc_flag, int *pbc) override
  {
    pack_forward_comm(n, list, buf, pbc_flag, pbc);
    return comm_forward;
  }
  void unpack_comm(int n, int first, double *buf) override { unpack_forward_comm(n, first, buf); }
  int pack_forward_comm(int, int *, double *, int, int *);
  void unpack_forward_comm(int, int, double *);
  FmtError error{Pointers::error};
#else
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
#endif
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  double memory_usage() override;

 private:
  pkddem::HsdemDrift::Options options;
  MPI_Op earliest_op;    // the earliest event over ranks (lexicographic key)
  std::vector<std::string> wall_fix_ids;
  std::vector<class FixWallPkd *> wall_fixes;
  std::vector<pkddem::WallSpec> walls;    // all the wall fixes' walls, in order

  double **x_at_neighboring;    // per atom: position at the last re-neighboring
  // The ghost cutoff follows the largest body (merges grow them): rmax_all is the group's
  // largest radius at the end of the last step; cutoff_raised asks pre_exchange to set up the
  // communication again for the raised comm->cutghostuser; reach_warned: the warning of a
  // body that outgrew the ghosts within a step was given in this run.
  double rmax_all;
  bool cutoff_raised, reach_warned;
  int *dead;                    // per atom: merged away in this step, deleted in pre_exchange
  bool any_dead;

  // collisions, wall collisions, merges, overlaps, collapse events: this rank's since the fix
  // was defined, and the totals read from a restart file
  double counts_local[5], counts_restart[5];

  // this step's bodies: group atoms, local then ghost
  std::vector<int> atom_of_body;
  std::vector<int> body_of_atom;    // -1 where the atom is no body
  int nlocal_body_count;
  std::vector<int> executed_here;    // bodies the last event changed on this rank

  void kick();
  void check_skin(double dt);
  void drift(double dt);
  bool shared_local(int i, double margin) const;
  double reach_shortfall(int i, const pkddem::Vec3 &x, double r) const;
  void follow_largest_radius(double rmax, double shortfall);
  void run_events(pkddem::HsdemDrift &engine);
  // "wall 2 (disk) of fix wall/pkd ID" for a drift's wall index
  std::string describe_wall(int wall) const;
  void event_key(const pkddem::HsdemDrift &engine, const pkddem::HsdemEvent &ev,
                 double *key) const;
  void pack_event(pkddem::HsdemDrift &engine, const pkddem::HsdemEvent &ev,
                  std::vector<double> &out);
  void apply_event(pkddem::HsdemDrift &engine, const std::vector<double> &message);
  int nearest_copy(const pkddem::HsdemDrift &engine, tagint tag, const pkddem::Vec3 &x) const;
  void write_log(const pkddem::HsdemDrift &engine, double t_start);
  FILE *event_log;    // rank 0's per-event log (keyword log), or null
};

}    // namespace LAMMPS_NS

#endif
