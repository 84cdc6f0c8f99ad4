/* pkddem: registers the USER-PKDDEM styles (pkddem_styles.h) with a running LAMMPS (plugin
   load, or LAMMPS_PLUGIN_PATH). The wheel does not ship lammpsplugin.h, so its C interface is
   declared here from the LAMMPS documentation of the plugin command. */

#include "pkddem_styles.h"

#include "lammps.h"
#include "version_pkddem.h"

#include <list>
#include <string>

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

class PluginRegistry {
 public:
  PluginRegistry(void *lmp, void *handle, RegisterFunction register_style) :
      lmp_(lmp), register_style_(register_style)
  {
    plugin_.version = PKDDEM_LAMMPS_VERSION;
    plugin_.author = "pkddem developers";
    plugin_.handle = handle;
  }

  template <class Style> void pair(const char *name, const char *what)
  {
    plugin_.creator.pair = [](void *lmp) -> void * {
      return new Style(static_cast<LAMMPS_NS::LAMMPS *>(lmp));
    };
    add("pair", name, what);
  }
  template <class Style> void fix(const char *name, const char *what)
  {
    plugin_.creator.fix = [](void *lmp, int narg, char **arg) -> void * {
      return new Style(static_cast<LAMMPS_NS::LAMMPS *>(lmp), narg, arg);
    };
    add("fix", name, what);
  }
  template <class Style> void compute(const char *name, const char *what)
  {
    plugin_.creator.compute = [](void *lmp, int narg, char **arg) -> void * {
      return new Style(static_cast<LAMMPS_NS::LAMMPS *>(lmp), narg, arg);
    };
    add("compute", name, what);
  }

 private:
  void add(const char *style, const char *name, const char *what)
  {
    // LAMMPS keeps the pointers: the lines live as long as the plugin
    static std::list<std::string> infos;
    infos.push_back(std::string("pkddem ") + PKDDEM_VERSION + ": " + what);
    plugin_.style = style;
    plugin_.name = name;
    plugin_.info = infos.back().c_str();
    register_style_(&plugin_, lmp_);
  }

  void *lmp_;
  RegisterFunction register_style_;
  PluginInfo plugin_{};
};

}    // namespace

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  PluginRegistry registry(lmp, handle, reinterpret_cast<RegisterFunction>(regfunc));
  LAMMPS_NS::add_pkddem_styles(registry);
}
