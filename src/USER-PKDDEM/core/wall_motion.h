// pkddem: where a moving wall is at a time (its translation, oscillation and spin, as
// WallMotion gives them), how fast its material moves, and a rigid set of walls' pose.
// Engine-free; used by fix wall/pkd, fix hsdem and the viewers' tessellation.
#ifndef PKDDEM_CORE_WALL_MOTION_H
#define PKDDEM_CORE_WALL_MOTION_H

#include "wall_spec.h"

namespace pkddem {

// The wall's geometry at time t (origin moved; a rectangle's or triangle's edges turned about
// orient by ang_speed t; the other shapes are symmetric about orient and do not change).
WallGeometry wall_at(const WallSpec &wall, double t);

// Velocity of the wall's material at `point` (on the wall at time t).
Vec3 wall_velocity_at(const WallSpec &wall, const WallGeometry &now, const Vec3 &point, double t);

// A bound of how fast the wall's surface moves anywhere: its translation and oscillation and,
// for the shapes that rotation moves (rectangle, triangle), their farthest vertex's rotation.
double wall_speed_bound(const WallSpec &wall);
// The same for a surface whose farthest point from the spin axis is spin_reach away (a mesh).
double wall_speed_bound(const WallSpec &wall, double spin_reach);

// Where a rigid set of walls (an STL mesh) is at time t: its frame at time 0 turned by
// ang_speed t about orient through its origin (the pivot), and the pivot moved as wall_at
// moves a wall's origin. Points and directions between that frame and the deck's now; with no
// spin, a shift only (the same arithmetic as without a pose).
struct WallPose {
  Vec3 pivot0{}, pivot{}, axis{0.0, 0.0, 1.0};
  double angle = 0.0;
  Vec3 to_body(const Vec3 &x) const
  {
    return angle == 0.0 ? x - (pivot - pivot0) : pivot0 + rotate_about(x - pivot, axis, -angle);
  }
  Vec3 from_body(const Vec3 &x0) const
  {
    return angle == 0.0 ? x0 + (pivot - pivot0) : pivot + rotate_about(x0 - pivot0, axis, angle);
  }
  Vec3 turn(const Vec3 &direction) const
  {
    return angle == 0.0 ? direction : rotate_about(direction, axis, angle);
  }
};
WallPose wall_pose_at(const WallSpec &wall, double t);

// The wall's spin vector.
inline Vec3 wall_spin(const WallSpec &wall) { return wall.motion.ang_speed * wall.geometry.orient; }

}    // namespace pkddem

#endif
