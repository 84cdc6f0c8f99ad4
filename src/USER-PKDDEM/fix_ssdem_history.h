/* pkddem: internal fix that keeps pair_style ssdem's contact history with the atoms:
   through neighbor rebuilds, migration between ranks, and restart files. */
#ifndef LMP_FIX_SSDEM_HISTORY_H
#define LMP_FIX_SSDEM_HISTORY_H

#include "fix.h"

#include "core/contact_history_store.h"

namespace LAMMPS_NS {

class PairSSDEM;

class FixSsdemHistory : public Fix {
 public:
  static constexpr const char *STYLE = "PKDDEM/SSDEM/HISTORY";

  FixSsdemHistory(class LAMMPS *, int, char **);
  ~FixSsdemHistory() override;
  int setmask() override;
  void setup_post_neighbor() override { post_neighbor(); }
  void pre_exchange() override;
  void min_pre_exchange() override { pre_exchange(); }
  void post_neighbor() override;
  void min_post_neighbor() override { post_neighbor(); }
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

  PairSSDEM *pair;                      // set by the pair style that owns this fix
  pkddem::ContactHistoryStore store;    // per local atom: partner IDs and SsdemHistory

 private:
  bool active() const;
  void save();
};

}    // namespace LAMMPS_NS

#endif
