// pkddem: walls as pkdgrav users write them (Richardson et al. 2011, and the later pkdgrav
// code): the words of a wall (its type, geometry, motion, material and transparency) and wall
// files of such blocks. Where a moving wall is at a time: wall_motion.h; STL files:
// stl_file.h. Engine-free; used by fix wall/pkd and fix hsdem.
#ifndef PKDDEM_CORE_WALL_SPEC_H
#define PKDDEM_CORE_WALL_SPEC_H

#include "ssdem_material.h"
#include "wall_geometry.h"

#include <string>
#include <vector>

namespace pkddem {

// Translation (constant velocity plus an oscillation along osc_vec) and a rotation about the
// wall's orient through its origin.
struct WallMotion {
  Vec3 velocity{};
  double osc_ampl = 0.0, osc_freq = 0.0, osc_phase = 0.0;    // phase in radians
  Vec3 osc_vec{0.0, 0.0, 1.0};
  double ang_speed = 0.0;    // radians per time, right-handed about orient
  bool moves() const;
};

struct WallSpec {
  WallGeometry geometry;    // at time 0
  WallMotion motion;
  // only the values given; the rest come from the particle's type. en and et are checked under
  // the hard-sphere rule (RestitutionLaw): a soft wall's must be checked again under its own
  SsdemMaterialSpec material;
  double transparency = 0.0;     // pkdgrav's rendering hints: read (wall files), unused
  int color = 0;
};

// The words of a wall: one table, from which parse_wall accepts them and its unknown-keyword
// error lists them. `values` numbers follow each; a Material keyword sets the pair_coeff
// ssdem value `material` (pkdgrav's k_n k_t epsn epst mu_s mu_r mu_t are aliases of kn ...;
// limit_damping, with no value, is pair_coeff ssdem's flag);
// Display keywords (transparency, color) are pkdgrav's rendering hints, read and unused.
enum class WallKeywordKind { Geometry, Motion, Material, Display };
struct WallKeyword {
  const char *name;
  int values;
  WallKeywordKind kind;
  const char *material;
};
const std::vector<WallKeyword> &wall_keywords();
std::vector<std::string> wall_keyword_names();
const std::vector<std::string> &wall_type_names();
const char *wall_type_name(WallType type);    // pkdgrav's word for it

// Reads the words of one wall, "type plane origin 0 0 0 orient 0 0 1 velocity ..." (the
// leading "wall" of a file block already taken off), with the keywords of wall_keywords().
// open-angle and osc-phase are in degrees. Returns "" or what is wrong, naming the keyword and value; then
// `*bad_word`, if given, is the index of the word where the trouble is.
std::string parse_wall(const std::vector<std::string> &words, WallSpec &out,
                       std::size_t *bad_word = nullptr);

// A wall file: blocks that each start with "wall", one keyword and its values a line (or any
// layout: words are read in order); '#' starts a comment.
bool read_wall_file(const std::string &path, std::vector<WallSpec> &walls, std::string &error);

}    // namespace pkddem

#endif
