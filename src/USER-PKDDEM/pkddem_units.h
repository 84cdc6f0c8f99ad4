/* pkddem: constants of the styles that depend on the LAMMPS unit style. */
#ifndef LMP_PKDDEM_UNITS_H
#define LMP_PKDDEM_UNITS_H

#include <cstring>

namespace LAMMPS_NS {

// The gravitational constant (CODATA 2018) in the unit styles where it is a plain number;
// false for the others, where a deck must give G.
inline bool pkddem_gravitational_constant(const char *unit_style, double &G)
{
  if (strcmp(unit_style, "si") == 0) G = 6.67430e-11;
  else if (strcmp(unit_style, "cgs") == 0) G = 6.67430e-8;
  else if (strcmp(unit_style, "lj") == 0) G = 1.0;
  else return false;
  return true;
}

}    // namespace LAMMPS_NS

#endif
