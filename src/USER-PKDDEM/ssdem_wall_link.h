/* pkddem: what pair_style ssdem asks, for its timestep and speed checks, of the wall fixes that
   use its contact law (fix wall/pkd). An interface, as in ssdem_state_link.h: the pair style
   then does not include the wall fix's class, which includes the pair style's (its law and
   materials), and the two do not depend on each other. */
#ifndef LMP_SSDEM_WALL_LINK_H
#define LMP_SSDEM_WALL_LINK_H

#include "core/ssdem_terms.h"

#include <cstddef>
#include <string>

namespace LAMMPS_NS {

class SsdemWallTimestep {
 public:
  // "Fix wall/pkd ID": the command the checks' messages name
  virtual std::string timestep_command() const = 0;
  // "wall 2 (cylinder-finite) of fix wall/pkd ID", for messages; w counts from 0
  virtual std::string describe_wall(std::size_t w) const = 0;
  // particle type t's shortest contact time per sqrt(mass) against these walls (0: none, and
  // nothing for hard walls), the wall that gives it and their material
  virtual double contact_time_factor(int t, std::size_t &wall,
                                     pkddem::SsdemMaterial &material) const = 0;
  // a bound of how fast the walls' surfaces approach a sphere
  virtual double approach_speed_bound() const = 0;

 protected:
  ~SsdemWallTimestep() = default;
};

}    // namespace LAMMPS_NS

#endif
