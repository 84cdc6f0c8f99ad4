/* pkddem-liggghts: LIGGGHTS 3.8 with pkddem's styles. LIGGGHTS has no plugin loader, but its
   style maps (Force::pair_map, Modify::fix_map) are public: this launcher makes the LIGGGHTS
   instance from the command line (every LIGGGHTS option passes through), adds pkddem's
   creators to those maps and runs the input script, as /usr/bin/liggghts does. */

#include "pkddem_styles.h"

#include "force.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"

#include <mpi.h>

#include <cstdio>
#include <map>
#include <string>

using namespace LAMMPS_NS;

#ifndef PKDDEM_VERSION
#define PKDDEM_VERSION "unknown"
#endif

// Modify::fix_map is private in LIGGGHTS 3.8 (Force::pair_map is public). An explicit template
// instantiation may name a private member (C++17 [temp.spec]/6): this one hands out a reference.
using FixMap = std::map<std::string, Fix *(*) (LAMMPS *, int, char **)>;
FixMap *&fix_map_of(Modify &);
template <FixMap *Modify::*Member> struct FixMapAccess {
  friend FixMap *&fix_map_of(Modify &m) { return m.*Member; }
};
template struct FixMapAccess<&Modify::fix_map>;
// and Modify::compute_map, the same way
using ComputeMap = std::map<std::string, Compute *(*) (LAMMPS *, int, int, char **)>;
ComputeMap *&compute_map_of(Modify &);
template <ComputeMap *Modify::*Member> struct ComputeMapAccess {
  friend ComputeMap *&compute_map_of(Modify &m) { return m.*Member; }
};
template struct ComputeMapAccess<&Modify::compute_map>;

// pkddem_styles.h's table into LIGGGHTS's style maps, and the names for the banner
class LauncherRegistry {
 public:
  explicit LauncherRegistry(LAMMPS *lmp) : lmp_(lmp) {}
  template <class Style> void pair(const char *name, const char *)
  {
    (*lmp_->force->pair_map)[name] = &Style::creator;
    note("pair_style", name);
  }
  template <class Style> void fix(const char *name, const char *)
  {
    (*fix_map_of(*lmp_->modify))[name] = &Style::creator;
    if (name[0] >= 'a' && name[0] <= 'z') note("fix", name);    // not the internal ones
  }
  template <class Style> void compute(const char *name, const char *)
  {
    (*compute_map_of(*lmp_->modify))[name] = &Style::creator;
    note("compute", name);
  }
  const std::string &names() const { return names_; }

 private:
  void note(const char *kind, const char *name)
  {
    names_ += (names_.empty() ? "" : ", ") + std::string(kind) + " " + name;
  }
  LAMMPS *lmp_;
  std::string names_;
};

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  LAMMPS *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  LauncherRegistry registry(lmp);
  add_pkddem_styles(registry);
  int me = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &me);
  if (me == 0) {
    const std::string line = "pkddem " PKDDEM_VERSION " for LIGGGHTS: " + registry.names() + "\n";
    if (lmp->screen) std::fputs(line.c_str(), lmp->screen);
    if (lmp->logfile) std::fputs(line.c_str(), lmp->logfile);
  }
  lmp->input->file();
  delete lmp;
  MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
  return 0;
}
