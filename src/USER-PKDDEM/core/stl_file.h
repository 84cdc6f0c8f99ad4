// pkddem: the triangles of an STL file (ASCII or binary). Engine-free; used by fix wall/pkd.
#ifndef PKDDEM_CORE_STL_FILE_H
#define PKDDEM_CORE_STL_FILE_H

#include "wall_geometry.h"

#include <string>
#include <vector>

namespace pkddem {

// The triangles of an ASCII or binary STL file, scaled by `scale` and then shifted by `shift`.
bool read_stl(const std::string &path, double scale, const Vec3 &shift,
              std::vector<WallGeometry> &triangles, std::string &error);

}    // namespace pkddem

#endif
