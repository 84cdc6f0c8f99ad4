#include "stl_file.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace pkddem {

bool read_stl(const std::string &path, double scale, const Vec3 &shift,
              std::vector<WallGeometry> &triangles, std::string &error)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open STL file " + path;
    return false;
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  triangles.clear();
  auto add = [&](const Vec3 (&v)[3]) {
    WallGeometry t;
    t.type = WallType::Triangle;
    t.origin = scale * v[0] + shift;
    t.vertex1 = scale * (v[1] - v[0]);
    t.vertex2 = scale * (v[2] - v[0]);
    const Vec3 n = cross(t.vertex1, t.vertex2);
    if (!(norm(n) > 0.0)) return;    // a degenerate facet touches nothing
    t.orient = (1.0 / norm(n)) * n;
    triangles.push_back(t);
  };

  // binary: 80-byte header, a 32-bit count, 50 bytes a facet; its size says which it is
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50ull * count) {
      for (std::uint32_t f = 0; f < count; f++) {
        const char *facet = bytes.data() + 84 + 50ull * f;
        float xyz[12];
        std::memcpy(xyz, facet, sizeof xyz);
        const Vec3 v[3] = {{xyz[3], xyz[4], xyz[5]}, {xyz[6], xyz[7], xyz[8]},
                           {xyz[9], xyz[10], xyz[11]}};
        add(v);
      }
      if (triangles.empty()) error = path + ": no usable facets";
      return !triangles.empty();
    }
  }

  std::istringstream text(bytes);
  std::string word;
  if (!(text >> word) || word != "solid") {
    error = path + ": neither a binary STL nor an ASCII one (starting with 'solid')";
    return false;
  }
  Vec3 v[3];
  int nvertex = 0;
  while (text >> word) {
    if (word == "vertex") {
      double x, y, z;
      if (!(text >> x >> y >> z)) {
        error = path + ": a vertex needs three numbers";
        return false;
      }
      if (nvertex == 3) {
        error = path + ": a facet has more than three vertices";
        return false;
      }
      v[nvertex++] = {x, y, z};
    } else if (word == "endfacet") {
      if (nvertex != 3) {
        error = path + ": a facet has " + std::to_string(nvertex) + " vertices, not 3";
        return false;
      }
      add(v);
      nvertex = 0;
    }
  }
  if (triangles.empty()) error = path + ": no usable facets";
  return !triangles.empty();
}

}    // namespace pkddem
