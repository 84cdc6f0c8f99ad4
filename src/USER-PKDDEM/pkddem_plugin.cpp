/* pkddem: registers the USER-PKDDEM styles with a running LAMMPS (plugin load, or
   LAMMPS_PLUGIN_PATH). The wheel does not ship lammpsplugin.h, so its C interface is
   declared here from the LAMMPS documentation of the plugin command. */

#include "compute_wall_pkd_atom.h"
#include "fix_gravity_tree.h"
#include "fix_hsdem.h"
#include "fix_ssdem_state.h"
#include "fix_wall_pkd.h"
#include "pair_ssdem.h"

#include "lammps.h"
#include "version_pkddem.h"

namespace {

using PairCreator = void *(*) (void *);
using FixCreator = void *(*) (void *, int, char **);
using ComputeCreator = void *(*) (void *, int, char **);

struct PluginInfo {
  const char *version;    // LAMMPS version the plugin was built against
  const char *style;      // "pair", "fix", ...
  const char *name;
  const char *info;
  const char *author;
  union {
    PairCreator pair;
    FixCreator fix;
    ComputeCreator compute;
  } creator;
  void *handle;
};

using RegisterFunction = void (*)(PluginInfo *, void *);

void *create_pair_ssdem(void *lmp)
{
  return new LAMMPS_NS::PairSSDEM(static_cast<LAMMPS_NS::LAMMPS *>(lmp));
}

void *create_fix_wall_pkd(void *lmp, int narg, char **arg)
{
  return new LAMMPS_NS::FixWallPkd(static_cast<LAMMPS_NS::LAMMPS *>(lmp), narg, arg);
}

void *create_fix_hsdem(void *lmp, int narg, char **arg)
{
  return new LAMMPS_NS::FixHsdem(static_cast<LAMMPS_NS::LAMMPS *>(lmp), narg, arg);
}

void *create_fix_gravity_tree(void *lmp, int narg, char **arg)
{
  return new LAMMPS_NS::FixGravityTree(static_cast<LAMMPS_NS::LAMMPS *>(lmp), narg, arg);
}

void *create_fix_ssdem_state(void *lmp, int narg, char **arg)
{
  return new LAMMPS_NS::FixSsdemState(static_cast<LAMMPS_NS::LAMMPS *>(lmp), narg, arg);
}

void *create_compute_wall_pkd_atom(void *lmp, int narg, char **arg)
{
  return new LAMMPS_NS::ComputeWallPkdAtom(static_cast<LAMMPS_NS::LAMMPS *>(lmp), narg, arg);
}

}    // namespace

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto register_style = reinterpret_cast<RegisterFunction>(regfunc);
  PluginInfo plugin{};
  plugin.version = PKDDEM_LAMMPS_VERSION;
  plugin.author = "pkddem developers";
  plugin.handle = handle;

  plugin.style = "pair";
  plugin.name = "ssdem";
  plugin.info = "pkddem " PKDDEM_VERSION ": Schwartz et al. (2012) soft-sphere DEM";
  plugin.creator.pair = &create_pair_ssdem;
  register_style(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = LAMMPS_NS::FixSsdemState::STYLE;
  plugin.info = "pkddem " PKDDEM_VERSION ": per-atom state of pair_style ssdem (internal)";
  plugin.creator.fix = &create_fix_ssdem_state;
  register_style(&plugin, lmp);

  plugin.name = "wall/pkd";
  plugin.info = "pkddem " PKDDEM_VERSION ": pkdgrav's walls with the ssdem contact law";
  plugin.creator.fix = &create_fix_wall_pkd;
  register_style(&plugin, lmp);

  plugin.name = "hsdem";
  plugin.info = "pkddem " PKDDEM_VERSION ": hard-sphere event collisions in the drift";
  plugin.creator.fix = &create_fix_hsdem;
  register_style(&plugin, lmp);

  plugin.name = "gravity/tree";
  plugin.info = "pkddem " PKDDEM_VERSION ": k-D tree self-gravity with multipoles and Ewald";
  plugin.creator.fix = &create_fix_gravity_tree;
  register_style(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "wall/pkd/atom";
  plugin.info = "pkddem " PKDDEM_VERSION ": per-atom wall contacts and force of a fix wall/pkd";
  plugin.creator.compute = &create_compute_wall_pkd_atom;
  register_style(&plugin, lmp);
}
