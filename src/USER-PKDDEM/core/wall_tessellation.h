// pkddem: walls as triangles, for viewers (fix wall/pkd's vtk keyword). Each wall at
// a time, its motion applied, as a triangle mesh whose vertices lie on the analytic surface:
//   plane:             the polygon where it cuts the box [lo, hi] (the simulation box); a
//                      plane that misses the box, a square of the box's diagonal centred on
//                      the box centre's projection
//   disk:              a fan (or, with a hole, a ring) of `segments` sectors
//   rectangle, triangle: 2 triangles, 1
//   cylinder-finite:   `segments` quads (2 triangles each) between its two rims (taper too)
//   cylinder-infinite: the same over the axial range the box's corners span
//   shell:             latitude rings from the opening's rim (or the pole) to the far pole
//   STL mesh:          its (welded) facets, shifted by the mesh's motion
// The symmetric shapes' azimuth turns with ang-speed, so that a spinning drum is seen to spin.
// Legacy VTK (POLYDATA, ASCII) with each triangle's wall as cell data, for OVITO and ParaView.
// Engine-free.
#ifndef PKDDEM_CORE_WALL_TESSELLATION_H
#define PKDDEM_CORE_WALL_TESSELLATION_H

#include "mesh_surface.h"
#include "wall_motion.h"

#include <array>
#include <string>
#include <vector>

namespace pkddem {

// triangles around a circle (disk, cylinders, shell's azimuth); a shell gets segments/2
// latitude bands over a full sphere, fewer where it is open
constexpr int kTessellationSegments = 64;

struct Tessellation {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> wall;    // per triangle: the tag its wall was added with
  double area() const;      // sum of the triangles' areas
};

// Appends the wall's geometry `g` as triangles tagged `tag`; `azimuth` (radians) turns the
// symmetric shapes (disk, cylinders, shell) about orient. [box_lo, box_hi] clips the infinite
// ones (plane, cylinder-infinite).
void tessellate_geometry(const WallGeometry &g, double azimuth, const Vec3 &box_lo,
                         const Vec3 &box_hi, int tag, Tessellation &out,
                         int segments = kTessellationSegments);

// The wall where it is at time t (wall_at; its ang-speed t as the azimuth).
void tessellate_wall(const WallSpec &wall, double t, const Vec3 &box_lo, const Vec3 &box_hi,
                     int tag, Tessellation &out, int segments = kTessellationSegments);

// A mesh's facets, each vertex where `pose` puts it (wall_pose_at).
void tessellate_mesh(const MeshSurface &mesh, const WallPose &pose, int tag, Tessellation &out);

// `pattern` with each '*' replaced by the step (as LAMMPS's dump names files).
std::string vtk_file_name(const std::string &pattern, long long step);

// Writes the triangles as a legacy VTK POLYDATA file (ASCII, points with 17 digits) with the
// integer cell field "wall"; `title` is its one-line header (newlines dropped). Returns "" or
// what went wrong.
std::string write_vtk_polydata(const std::string &path, const std::string &title,
                               const Tessellation &t);

}    // namespace pkddem

#endif
