// pkddem: when a hard sphere in straight flight first touches a moving wall (fix hsdem's wall
// events). Engine-free.
#ifndef PKDDEM_CORE_WALL_FIRST_CONTACT_H
#define PKDDEM_CORE_WALL_FIRST_CONTACT_H

#include "wall_motion.h"

namespace pkddem {

// The earliest time in [0, horizon] after t0 at which a sphere at x0 moving with constant
// velocity v first touches the wall as it moves, or -1 if it does not. Conservative
// advancement: each step is the gap over a bound of the closing speed, so the time returned is
// never past the true first contact, and the gap there is below `tolerance`. 0 if they already
// touch.
double wall_first_contact(const WallSpec &wall, double t0, const Vec3 &x0, const Vec3 &v,
                          double radius, double horizon, double tolerance);

}    // namespace pkddem

#endif
