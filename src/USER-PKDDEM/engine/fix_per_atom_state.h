/* pkddem: the base of pkddem's fixes that keep per-atom arrays (fix wall/pkd's contact
   histories, pair ssdem's state fix, fix hsdem's and fix gravity/tree's per-atom values). It
   registers the arrays with the atoms once the derived constructor has made them, so that they
   grow, migrate and (where the fix writes records) go into restart files with the atoms; it
   unregisters them; and it finds an atom's record of this fix in a restart file. Both engines. */
#ifndef PKDDEM_FIX_PER_ATOM_STATE_H
#define PKDDEM_FIX_PER_ATOM_STATE_H

#include "engine_compat.h"

#include "atom.h"
#include "fix.h"

namespace LAMMPS_NS {

class FixPerAtomState : public Fix {
 public:
  FixPerAtomState(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {}
  ~FixPerAtomState() override
  {
    if (!attached_) return;
    atom->delete_callback(id, pkdcompat::ATOM_GROW);
    if (restart_records_) atom->delete_callback(id, pkdcompat::ATOM_RESTART);
  }

 protected:
  enum class RestartRecords { No, Yes };

  // The last step of a derived constructor: sizes its arrays (its grow_arrays), sets every
  // atom's (its set_arrays) and registers them. The atoms are set here, once: LIGGGHTS would
  // set them again at the next run's setup, after that setup's forces, and so erase what the
  // fix already holds (or read from a restart file), so it is told the fix is not new.
  void attach_per_atom(RestartRecords records)
  {
    restart_records_ = records == RestartRecords::Yes;
    if (restart_records_) restart_peratom = 1;
#if PKDDEM_LIGGGHTS
    just_created = 0;
#endif
    grow_arrays(atom->nmax);
    for (int i = 0; i < atom->nmax; i++) set_arrays(i);
    atom->add_callback(pkdcompat::ATOM_GROW);
    if (restart_records_) atom->add_callback(pkdcompat::ATOM_RESTART);
    attached_ = true;
  }

  // Atom nlocal's record of this fix, the nth per-atom record in the restart file: the values
  // after the length the engine keeps first, and how many there are.
  const double *restart_record(int nlocal, int nth, int &count) const
  {
    const double *records = atom->extra[nlocal];
    int m = 0;
    for (int k = 0; k < nth; k++) m += static_cast<int>(records[m]);
    count = static_cast<int>(records[m]) - 1;
    return records + m + 1;
  }

 private:
  bool attached_ = false, restart_records_ = false;
};

}    // namespace LAMMPS_NS

#endif
