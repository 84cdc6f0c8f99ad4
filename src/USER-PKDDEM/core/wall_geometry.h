// pkddem: the geometry of pkdgrav's walls (Richardson et al. 2011 and the later pkdgrav code):
// where a sphere touches each kind of wall, along which normal, and by how much it overlaps.
// Engine-free. Walls are infinitely thin, two-sided surfaces; the contact normal points from
// the wall's nearest point to the sphere's centre. A wall's words and motion are in
// wall_spec.h, its contact law in ssdem_contact.h; fix wall/pkd and fix hsdem use them.
#ifndef PKDDEM_CORE_WALL_GEOMETRY_H
#define PKDDEM_CORE_WALL_GEOMETRY_H

#include "vec3.h"

#include <string>

namespace pkddem {

enum class WallType { Plane, Disk, Rectangle, Triangle, CylinderInfinite, CylinderFinite, Shell };

// The shapes that are not symmetric about their orient: a spin about it moves their surface.
inline bool turns_with_spin(WallType type)
{
  return type == WallType::Rectangle || type == WallType::Triangle;
}

// Which part of a wall the nearest point lies on (rectangle: face, edges, corners; disk and
// cylinders: face and rims; shell: face and rim).
enum class WallFeature { Face, Edge, Corner, Rim };

// A wall as pkdgrav's wall blocks give it. Vectors are in the deck's frame.
//   plane:             origin, orient (its normal)
//   disk:              origin (centre), orient (normal), radius, hole_radius (0: none)
//   rectangle:         origin (a corner), vertex1, vertex2 (its two edges from that corner,
//                      perpendicular)
//   triangle:          origin (a corner), vertex1, vertex2 (its two edges from that corner)
//   cylinder-infinite: origin (a point of the axis), orient (axis), radius
//   cylinder-finite:   origin (centre of the axis), orient (axis), radius, length, taper
//                      (the radius at origin +- length/2 orient is radius (1 -+ taper)),
//                      open at both ends
//   shell:             origin (centre), orient (axis of the opening), radius, open_angle (full
//                      angle of the opening, radians: 0 = closed sphere, pi = hemisphere)
struct WallGeometry {
  WallType type = WallType::Plane;
  Vec3 origin{}, orient{0.0, 0.0, 1.0}, vertex1{}, vertex2{};
  double radius = 0.0, hole_radius = 0.0, length = 0.0, taper = 0.0, open_angle = 0.0;
};

// Returns "" if the geometry is usable (orient normalised by the caller or by
// normalize_wall), or what is wrong with it.
std::string check_wall(const WallGeometry &wall);
// Scales orient to unit length; call once after reading a wall.
void normalize_wall(WallGeometry &wall);

struct WallContact {
  Vec3 point;       // nearest point of the wall to the sphere's centre
  Vec3 normal;      // unit vector from point to the centre
  double distance;  // from the centre to point
  double overlap;   // sphere radius minus distance
  WallFeature feature;
};

// The nearest point of `wall` to `centre`, for a sphere of `radius`: true (with `out` filled)
// when they overlap. A centre exactly on the wall's surface gets a finite, documented normal:
// the wall's orient (plane, disk face, rectangle and triangle faces), or for a centre on a
// cylinder's axis or at a shell's centre, a fixed direction normal to orient (see the source).
bool wall_contact(const WallGeometry &wall, const Vec3 &centre, double radius, WallContact &out);

// Distance from `point` to the wall's nearest point.
double wall_distance(const WallGeometry &wall, const Vec3 &point);

}    // namespace pkddem

#endif
