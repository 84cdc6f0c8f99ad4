/* pkddem: the styles USER-PKDDEM adds to an engine, in the one table that both the LAMMPS plugin
   (pkddem_plugin.cpp) and the LIGGGHTS launcher (src/LIGGGHTS/main.cpp) read: a new style is
   one line here. */
#ifndef PKDDEM_STYLES_H
#define PKDDEM_STYLES_H

#include "compute_wall_pkd_atom.h"
#include "fix_gravity_tree.h"
#include "fix_hsdem.h"
#include "fix_ssdem_state.h"
#include "fix_wall_pkd.h"
#include "pair_ssdem.h"

namespace LAMMPS_NS {

// Calls add.pair<Class>(name, what), add.fix<Class>(...) and add.compute<Class>(...) once for
// each style, `what` a line for the engine's list of styles.
template <class Registry> void add_pkddem_styles(Registry &add)
{
  add.template pair<PairSSDEM>("ssdem", "Schwartz et al. (2012) soft-sphere DEM");
  add.template fix<FixSsdemState>(FixSsdemState::STYLE,
                                  "per-atom state of pair_style ssdem (internal)");
  add.template fix<FixWallPkd>("wall/pkd", "pkdgrav's walls with the ssdem contact law");
  add.template fix<FixHsdem>("hsdem", "hard-sphere event collisions in the drift");
  add.template fix<FixGravityTree>("gravity/tree",
                                   "k-D tree self-gravity with multipoles and Ewald");
  add.template compute<ComputeWallPkdAtom>("wall/pkd/atom",
                                           "per-atom wall contacts and force of a fix wall/pkd");
}

}    // namespace LAMMPS_NS

#endif
