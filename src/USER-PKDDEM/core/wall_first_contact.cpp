#include "wall_first_contact.h"

namespace pkddem {

double wall_first_contact(const WallSpec &wall, double t0, const Vec3 &x0, const Vec3 &v,
                          double radius, double horizon, double tolerance)
{
  // bound of how fast the gap can close: the sphere's speed and the wall's
  const double closing = norm(v) + wall_speed_bound(wall);
  double t = 0.0;
  while (t <= horizon) {
    const double gap = wall_distance(wall_at(wall, t0 + t), x0 + t * v) - radius;
    if (gap <= tolerance) return t;
    if (closing <= 0.0) return -1.0;
    t += gap / closing;
  }
  return -1.0;
}

}    // namespace pkddem
