// pkddem: the options, statistics and moment record shared by the gravity tree
// (gravity_tree.h) and its Ewald correction (gravity_ewald.h). Engine-free.
#ifndef PKDDEM_CORE_GRAVITY_TYPES_H
#define PKDDEM_CORE_GRAVITY_TYPES_H

#include "vec3.h"

namespace pkddem {

enum class GravitySoftening { none, plummer, spline };    // spline: exactly Newtonian beyond 2 eps

struct GravityOptions {
  double G = 1.0;
  double theta = 0.5;    // opening angle; 0 = exact direct summation (every cell opened)
  int order = 4;         // multipole order 0..4 (4 = hexadecapole)
  GravitySoftening softening = GravitySoftening::none;
  double eps = 0.0;      // global softening length (ignored when per-particle eps given)
  int bucket = 16;       // max particles per leaf
  bool periodic = false;    // Ewald, all three dimensions
  // Periodic: the tree walks the images within this many boxes per axis ((2R+1)^3 of them) and
  // the Ewald correction adds the rest. Its error falls as (box radius / distance to the first
  // image left out)^5: R = 2 is about 10 times more accurate than R = 1, for a longer walk.
  int ewald_replicas = 1;
  Vec3 box_lo{}, box_len{};    // periodic box
};

struct GravityStats {
  double pp = 0, pc = 0;    // particle-particle and particle-cell interactions summed over targets
  double far = 0;           // those of pc made through the groups' local expansions
  double build_seconds = 0, walk_seconds = 0;
};

// A cell's moments, trivially copyable (39 doubles, sent between MPI ranks as they are).
// moments: the raw moments about `center` in multipole.h's layout (mass, dipole, quadrupole,
// octupole, hexadecapole; 35 doubles). For exported cells center is the cell's centre of mass
// (dipole zero) and radius its B_max; for total_moments, center is the caller's and radius the
// largest distance of a particle from it.
struct GravityCellRecord {
  double center[3];
  double radius;
  double moments[35];
};

}    // namespace pkddem

#endif
