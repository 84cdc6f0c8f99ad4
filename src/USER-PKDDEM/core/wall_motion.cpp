#include "wall_motion.h"

#include <cmath>

namespace pkddem {

namespace {

constexpr double kPi = 3.14159265358979323846;

}    // namespace

bool WallMotion::moves() const
{
  return !is_zero(velocity) || osc_ampl != 0.0 || ang_speed != 0.0;
}

WallGeometry wall_at(const WallSpec &wall, double t)
{
  WallGeometry g = wall.geometry;
  const WallMotion &m = wall.motion;
  g.origin += t * m.velocity;
  if (m.osc_ampl != 0.0)
    g.origin += (m.osc_ampl * (std::sin(2.0 * kPi * m.osc_freq * t + m.osc_phase) -
                               std::sin(m.osc_phase))) * m.osc_vec;
  if (m.ang_speed != 0.0 && turns_with_spin(g.type)) {
    // the edges turn about orient through the origin (the corner they start from)
    g.vertex1 = rotate_about(g.vertex1, g.orient, m.ang_speed * t);
    g.vertex2 = rotate_about(g.vertex2, g.orient, m.ang_speed * t);
  }
  return g;
}

WallPose wall_pose_at(const WallSpec &wall, double t)
{
  WallPose pose;
  pose.pivot0 = wall.geometry.origin;
  pose.pivot = wall_at(wall, t).origin;
  pose.axis = wall.geometry.orient;
  pose.angle = wall.motion.ang_speed * t;
  return pose;
}

Vec3 wall_velocity_at(const WallSpec &wall, const WallGeometry &now, const Vec3 &point, double t)
{
  const WallMotion &m = wall.motion;
  Vec3 v = m.velocity;
  if (m.osc_ampl != 0.0) {
    const double w = 2.0 * kPi * m.osc_freq;
    v += (m.osc_ampl * w * std::cos(w * t + m.osc_phase)) * m.osc_vec;
  }
  if (m.ang_speed != 0.0) v += cross(wall_spin(wall), point - now.origin);
  return v;
}

double wall_speed_bound(const WallSpec &wall)
{
  const WallGeometry &g = wall.geometry;
  return wall_speed_bound(wall, turns_with_spin(g.type) ? norm(g.vertex1) + norm(g.vertex2) : 0.0);
}

double wall_speed_bound(const WallSpec &wall, double spin_reach)
{
  const WallMotion &m = wall.motion;
  double speed = norm(m.velocity) + std::fabs(m.osc_ampl) * 2.0 * kPi * m.osc_freq;
  if (m.ang_speed != 0.0 && spin_reach > 0.0) speed += std::fabs(m.ang_speed) * spin_reach;
  return speed;
}

}    // namespace pkddem
