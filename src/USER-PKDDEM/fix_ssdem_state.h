/* pkddem: internal fix holding pair_style ssdem's per-atom state, so that it travels with the
   atoms through neighbor rebuilds, migration between ranks and restart files:
   - the contact history (core/contact_history_store.h);
   - the velocities of the last force evaluation and of the ends of the last two steps, from which
     S12's predicted velocities at the force's time are made for the dashpots, and with which
     a new run's setup (after a run break or read_restart) repeats the last step's forces;
   - in restart files, the simulation time (which LAMMPS 29 Sep 2021 does not keep there).
   For LAMMPS and LIGGGHTS 3.8 (PKDDEM_LIGGGHTS, see engine_compat.h). */
#ifndef LMP_FIX_SSDEM_STATE_H
#define LMP_FIX_SSDEM_STATE_H

#include "engine/engine_compat.h"
#include "engine/fix_per_atom_state.h"
#include "fix.h"
#include "ssdem_state_link.h"

#include "core/contact_history_store.h"

namespace LAMMPS_NS {

class FixSsdemState : public FixPerAtomState, public SsdemStateKeeper {
 public:
  // Per-atom velocity records (v and omega), for owned and ghost atoms:
  // `drift`, the drift velocities the last force evaluation used, and the velocities at the
  // end of the last two steps, end_latest() and end_before(). A force evaluation predicts
  // v(t+h) = 2 v(t+h/2) - v(t) from the drift velocity v(t+h/2) (atom->v) and end_latest();
  // a run's setup repeats the last evaluation from drift and end_before(). The two end
  // records swap roles at each step's end: one copy per step, none for the prediction.
  // `drift` is only kept at the steps whose forces a later setup or single() may repeat (a
  // run's last step, steps that write restart files, every step while a compute pair/local
  // exists); after any other force evaluation it holds NaN, and a setup then starts the
  // prediction afresh.
  // A record (VelocityRecord, ssdem_state_link.h) is laid out as atom->v and atom->omega, and
  // copied from them whole; an atom sends and stores its NV values v then omega.
  static constexpr int NV = 6;

  FixSsdemState(class LAMMPS *, int, char **);
  ~FixSsdemState() override;
  static Fix *creator(LAMMPS *lmp, int narg, char **arg)
  {
    return new FixSsdemState(lmp, narg, arg);
  }
  int setmask() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void pre_exchange() override;
  void min_pre_exchange() override { pre_exchange(); }
#if PKDDEM_LIGGGHTS
  // LIGGGHTS has no post_neighbor hook: this fix counts neighbor-list builds at the
  // pre_exchange that precedes each (and one more at each run's end), and the pair style
  // reloads its slots when the count moves (slots filled under an older count are stale, and
  // the store is the record). Its fix communication has older names, and pack_comm returns
  // the values per atom, not in all.
  void setup_pre_exchange() override { pre_exchange(); }
  void min_setup_pre_exchange() override { pre_exchange(); }
  bigint list_generation = 0;
  int pack_comm(int n, int *list, double *buf, int pbc_flag, int *pbc) override
  {
    pack_forward_comm(n, list, buf, pbc_flag, pbc);
    return comm_drift ? 2 * NV : NV;
  }
  void unpack_comm(int n, int first, double *buf) override { unpack_forward_comm(n, first, buf); }
  int pack_forward_comm(int, int *, double *, int, int *);
  void unpack_forward_comm(int, int, double *);
  FmtError error{Pointers::error};
#else
  void setup_post_neighbor() override { post_neighbor(); }
  void post_neighbor() override;
  void min_post_neighbor() override { post_neighbor(); }
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  // a newton list's ghost history entries, to their owners
  int pack_reverse_comm_size(int, int) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
#endif
  void init() override;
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
  void write_restart(FILE *) override;
  void restart(char *) override;

  // SsdemStateKeeper: for the pair style that owns this fix
  void set_owner(SsdemStateOwner *o) override { owner = o; }
  pkddem::ContactHistoryStore &history_store() override { return store; }
  const VelocityRecord &drift_velocities() const override { return drift; }
  const VelocityRecord &end_latest() const override { return end_vel[latest]; }
  const VelocityRecord &end_before() const override { return end_vel[1 - latest]; }
#if PKDDEM_LIGGGHTS
  bigint list_builds() const override { return list_generation; }
#else
  bigint list_builds() const override { return -1; }    // (LAMMPS's: neighbor->ncalls)
#endif

 private:
  SsdemStateOwner *owner;    // set by the pair style that owns this fix
  // per atom: partner IDs and SsdemHistory (ghosts hold entries only while a newton list sends
  // them to their owners)
  pkddem::ContactHistoryStore store;
  VelocityRecord drift;
  bool owned() const;    // the owner is the active pair style
  bool keeps_history() const;
  bool predicts() const;
  void save_history();
  void record_end_velocities();
  int pack_velocities(int, double *) const;
  int unpack_velocities(int, const double *);
  bool drift_needed() const;
  VelocityRecord end_vel[2];
  int latest;         // which of end_vel is the last step's end (the same on every rank)
  bool drift_every_step;    // a compute pair/local may call single() after any step
  bool drift_kept;          // drift holds the last force evaluation's velocities (else NaN)
  bool comm_drift;    // forward_comm() sends drift and end_before(), else end_latest() only
  void grow_record(VelocityRecord &, int nmax, const char *name);
};

}    // namespace LAMMPS_NS

#endif
