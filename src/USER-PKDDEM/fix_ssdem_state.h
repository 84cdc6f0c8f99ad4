/* pkddem: internal fix holding pair_style ssdem's per-atom state, so that it travels with the
   atoms through neighbor rebuilds, migration between ranks and restart files:
   - the contact history (core/contact_history_store.h);
   - the velocities of the last force evaluation and of the end of the last step, from which
     S12's predicted velocities at the force's time are made for the dashpots, and with which
     a new run's setup (after a run break or read_restart) repeats the last step's forces. */
#ifndef LMP_FIX_SSDEM_STATE_H
#define LMP_FIX_SSDEM_STATE_H

#include "fix.h"

#include "core/contact_history_store.h"

namespace LAMMPS_NS {

class PairSSDEM;

class FixSsdemState : public Fix {
 public:
  static constexpr const char *STYLE = "PKDDEM/SSDEM/STATE";

  // Per-atom velocity records (v then omega, 6 values each), for owned and ghost atoms:
  // `drift`, the drift velocities v(t-h/2) the last force evaluation used; `predicted`, its
  // predictions of v(t); `end_step`, v(t) as the step ended. Separate arrays, so that the
  // contact loop, which reads only `predicted`, streams through 48 bytes per atom.
  static constexpr int NV = 6;

  FixSsdemState(class LAMMPS *, int, char **);
  ~FixSsdemState() override;
  int setmask() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void setup_post_neighbor() override { post_neighbor(); }
  void pre_exchange() override;
  void min_pre_exchange() override { pre_exchange(); }
  void post_neighbor() override;
  void min_post_neighbor() override { post_neighbor(); }
  void pre_force(int) override;
  void end_of_step() override;
  void post_run() override;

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
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;

  PairSSDEM *pair;                      // set by the pair style that owns this fix
  pkddem::ContactHistoryStore store;    // per local atom: partner IDs and SsdemHistory
  double **drift, **predicted, **end_step;

 private:
  bool keeps_history() const;
  bool predicts() const;
  void save_history();
  void record_end_velocities();
  int pack_velocities(int, double *) const;
  int unpack_velocities(int, const double *);
  bool comm_drift;    // forward_comm() sends drift and predicted, else predicted only
  static void copy_velocity(const double *v, const double *omega, double *to);
};

}    // namespace LAMMPS_NS

#endif
