/* pkddem: how pair_style ssdem and its per-atom state fix (PKDDEM/SSDEM/STATE) talk to each
   other: each sees the other through one of these small interfaces, so that neither includes
   the other's class. The pair creates the fix and hands it its owner at init. */
#ifndef LMP_SSDEM_STATE_LINK_H
#define LMP_SSDEM_STATE_LINK_H

#include "lmptype.h"

#include "core/contact_history_store.h"

namespace LAMMPS_NS {

class Pair;

// What the state fix asks of the pair style whose state it keeps: what its terms need, the
// exchange of the contact history between the neighbor list's slots and the per-atom store
// (around neighbor builds, atom migration and restarts), and the timestep checks.
class SsdemStateOwner {
 public:
  virtual Pair *owner_style() = 0;    // the pair style: it counts only while force->pair
  virtual bool terms_need_history() const = 0;
  virtual bool terms_need_prediction() const = 0;
  virtual void load_history(pkddem::ContactHistoryStore &) = 0;
  // true when it also wrote ghosts' entries (a newton list), which the caller must send to
  // their owners; atoms from listed_nlocal() on have no entries of their own
  virtual bool save_history(pkddem::ContactHistoryStore &) = 0;
  virtual int listed_nlocal() const = 0;
  virtual bool has_newton_list() const = 0;
  virtual bool history_is_newer() const = 0;
  virtual void check_timestep() = 0;

 protected:
  ~SsdemStateOwner() = default;
};

// What the pair style reads of its state fix: the per-atom contact history, and the velocity
// records from which S12's predicted velocities are made.
class SsdemStateKeeper {
 public:
  static constexpr const char *STYLE = "PKDDEM/SSDEM/STATE";
  struct VelocityRecord {
    double **v = nullptr, **omega = nullptr;
  };
  virtual void set_owner(SsdemStateOwner *) = 0;
  virtual pkddem::ContactHistoryStore &history_store() = 0;
  // the velocities of the last force evaluation, and of the ends of the last two steps
  virtual const VelocityRecord &drift_velocities() const = 0;
  virtual const VelocityRecord &end_latest() const = 0;
  virtual const VelocityRecord &end_before() const = 0;
  // counts neighbor-list builds where the engine has no post_neighbor hook (LIGGGHTS)
  virtual bigint list_builds() const = 0;

 protected:
  ~SsdemStateKeeper() = default;
};

}    // namespace LAMMPS_NS

#endif
