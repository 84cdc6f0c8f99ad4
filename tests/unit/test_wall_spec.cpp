#include "core/stl_file.h"
#include "core/wall_motion.h"
#include "core/wall_spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

using namespace pkddem;

namespace {

std::string write_temp(const std::string &name, const std::string &text)
{
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::vector<std::string> words(const std::string &text)
{
  std::istringstream in(text);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

}    // namespace

TEST(WallSpec, ReadsTheSeedsWallBlocks)
{
  // the "Boundary Conditions" slide of the seed, verbatim
  const std::string path = write_temp("seed.walls", R"(wall type plane
transparency 1

wall type disk
origin -1 0 0.2
orient 0 0 1
radius 0.5

wall type cylinder-finite
origin -0.5 1 0.5
radius 0.2
length 0.8

wall type shell
origin 0.5 1 0.5
radius 0.3
open-angle 90

wall type rectangle
origin 0.5 0 0.2
vertex1 -0.6 0.6 0
vertex2 0.6 0.6 0
)");
  std::vector<WallSpec> walls;
  std::string error;
  ASSERT_TRUE(read_wall_file(path, walls, error)) << error;
  ASSERT_EQ(walls.size(), 5u);
  EXPECT_EQ(walls[0].geometry.type, WallType::Plane);
  EXPECT_EQ(walls[0].transparency, 1.0);
  EXPECT_EQ(walls[1].geometry.type, WallType::Disk);
  EXPECT_EQ(walls[1].geometry.radius, 0.5);
  EXPECT_EQ(walls[1].geometry.origin.x, -1.0);
  EXPECT_EQ(walls[2].geometry.length, 0.8);
  EXPECT_NEAR(walls[3].geometry.open_angle, M_PI / 2, 1e-15);
  EXPECT_EQ(walls[4].geometry.type, WallType::Rectangle);
  EXPECT_NEAR(walls[4].geometry.orient.z, -1.0, 1e-15);    // v1 x v2, normalised
}

TEST(WallSpec, MaterialInEitherNaming)
{
  WallSpec w;
  ASSERT_EQ(parse_wall(words("type plane epsn 0.8 k_n 1e5 mus 0.3"), w), "");
  EXPECT_EQ(w.material.m.en, 0.8);
  EXPECT_TRUE(w.material.has_kn);
  EXPECT_EQ(w.material.m.mus, 0.3);
  // en and et are read under the hard-sphere rule, the wider (a wall may be fix hsdem's): en 0
  // and et -1 pass, for fix wall/pkd to refuse under the soft-sphere rule if the wall is soft
  EXPECT_NE(parse_wall(words("type plane epsn 1.5"), w).find("epsn: en must lie in [0,1], not 1.5"),
            std::string::npos);
  EXPECT_NE(parse_wall(words("type plane epst -1.5"), w).find("epst: et must lie in [-1,1]"),
            std::string::npos);
  ASSERT_EQ(parse_wall(words("type plane epsn 0 epst -1"), w), "");
  EXPECT_EQ(w.material.m.en, 0.0);
  EXPECT_EQ(w.material.m.et, -1.0);
  EXPECT_EQ(w.material.restitution_problems(RestitutionLaw::HardSphere), "");
  EXPECT_NE(w.material.restitution_problems(RestitutionLaw::SoftSphere).find("en must lie in (0,1]"),
            std::string::npos);
}

TEST(WallSpec, ErrorsNameKeywordValueAndLine)
{
  WallSpec w;
  const struct {
    const char *text, *expect;
  } cases[] = {
      {"plane", "a wall starts with 'type NAME'"},
      {"type cube", "unknown wall type cube"},
      {"type plane origin 0 0", "keyword origin needs 3 values"},
      {"type plane origin 0 0 x", "value of origin is not a number: x"},
      {"type plane colour 3", "unknown wall keyword colour"},
      {"type disk radius 1 hole-radius 2", "disk: hole-radius must lie in [0, radius)"},
      {"type cylinder-finite radius 1", "cylinder-finite: length must be > 0"},
      {"type plane osc-ampl 1", "osc-ampl needs osc-freq > 0"},
      {"type plane transparency 2", "transparency must lie in [0,1], not 2"},
      {"type plane osc-vec 0 0 0", "osc-vec must be a nonzero vector"},
  };
  for (const auto &c : cases) {
    const std::string problem = parse_wall(words(c.text), w);
    EXPECT_NE(problem.find(c.expect), std::string::npos) << c.text << " -> " << problem;
  }
  std::vector<WallSpec> walls;
  std::string error;
  EXPECT_FALSE(read_wall_file("/nonexistent.walls", walls, error));
  EXPECT_NE(error.find("cannot open wall file"), std::string::npos);
  const std::string bad = write_temp("bad.walls", "wall type plane\n\nwall type disk\nradius -1\n");
  EXPECT_FALSE(read_wall_file(bad, walls, error));
  EXPECT_NE(error.find("bad.walls:3: disk: radius must be > 0"), std::string::npos) << error;
  const std::string deep = write_temp("deep.walls", "wall type plane\norigin 0 0 0\ncolour 3\n");
  EXPECT_FALSE(read_wall_file(deep, walls, error));
  EXPECT_NE(error.find("deep.walls:3: unknown wall keyword colour"), std::string::npos) << error;
  const std::string stray = write_temp("stray.walls", "radius 1\n");
  EXPECT_FALSE(read_wall_file(stray, walls, error));
  EXPECT_NE(error.find(":1: expected 'wall', found radius"), std::string::npos) << error;
}

// Every keyword of the table is read (none falls through to "not read"), and the
// unknown-keyword error lists exactly the table's keywords and types.
TEST(WallSpec, EveryTableKeywordIsReadAndListed)
{
  for (const WallKeyword &k : wall_keywords()) {
    std::string text = "type disk radius 2 osc-freq 1 ";
    text += k.name;
    for (int n = 0; n < k.values; n++) text += " 0.5";
    WallSpec w;
    EXPECT_EQ(parse_wall(words(text), w), "") << text;
  }
  WallSpec w;
  std::string keywords, types;
  for (const WallKeyword &k : wall_keywords())
    keywords += (keywords.empty() ? "" : ", ") + std::string(k.name);
  for (const std::string &t : wall_type_names()) types += (types.empty() ? "" : ", ") + t;
  EXPECT_EQ(parse_wall(words("type plane flavour 1"), w),
            "unknown wall keyword flavour; valid keywords: " + keywords);
  EXPECT_EQ(parse_wall(words("type cube"), w),
            "unknown wall type cube; valid wall types: " + types);
}

TEST(WallSpec, MotionPositionsAndVelocitiesAgree)
{
  WallSpec w;
  ASSERT_EQ(parse_wall(words("type plane origin 0 0 1 velocity 0.1 0 0 osc-ampl 0.02 "
                             "osc-freq 5 osc-vec 0 0 2 osc-phase 30"),
                       w),
            "");
  EXPECT_TRUE(w.motion.moves());
  const WallGeometry at0 = wall_at(w, 0.0);
  EXPECT_EQ(at0.origin.z, 1.0);    // the origin is where it was given at t = 0
  // the velocity is the derivative of the position (central difference, error ~ (w h)^2)
  const double t = 0.137, h = 1e-6;
  const Vec3 fd = (1.0 / (2 * h)) * (wall_at(w, t + h).origin - wall_at(w, t - h).origin);
  const Vec3 v = wall_velocity_at(w, wall_at(w, t), wall_at(w, t).origin, t);
  EXPECT_NEAR(fd.x, v.x, 1e-8);
  EXPECT_NEAR(fd.z, v.z, 1e-8);
  EXPECT_NEAR(v.x, 0.1, 1e-15);
  EXPECT_NEAR(v.z, 0.02 * 2 * M_PI * 5 * std::cos(2 * M_PI * 5 * t + M_PI / 6), 1e-12);

  // a tumbler: material on a cylinder of radius 2 spinning about z moves at w r, tangentially
  WallSpec drum;
  ASSERT_EQ(parse_wall(words("type cylinder-infinite orient 0 0 1 radius 2 ang-speed 3"), drum),
            "");
  const Vec3 vd = wall_velocity_at(drum, wall_at(drum, 1.0), {2, 0, 5}, 1.0);
  EXPECT_NEAR(vd.y, 6.0, 1e-15);
  EXPECT_NEAR(vd.x, 0.0, 1e-15);
  EXPECT_NEAR(wall_spin(drum).z, 3.0, 1e-15);

  // a spinning rectangle's edges turn with it
  WallSpec plate;
  ASSERT_EQ(parse_wall(words("type rectangle vertex1 1 0 0 vertex2 0 1 0 ang-speed 1"), plate),
            "");
  const WallGeometry turned = wall_at(plate, M_PI / 2);
  EXPECT_NEAR(turned.vertex1.y, 1.0, 1e-15);
  EXPECT_NEAR(turned.vertex2.x, -1.0, 1e-15);
}

TEST(WallSpec, StlAsciiAndBinary)
{
  const std::string ascii = write_temp("two.stl", R"(solid two
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 1 0 0
  vertex 1 1 0
  vertex 0 1 0
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 2 0 0
 endloop
endfacet
endsolid two
)");
  std::vector<WallGeometry> tris;
  std::string error;
  ASSERT_TRUE(read_stl(ascii, 2.0, {0, 0, 1}, tris, error)) << error;
  ASSERT_EQ(tris.size(), 2u);    // the degenerate third facet is dropped
  EXPECT_EQ(tris[0].origin.z, 1.0);
  EXPECT_EQ(tris[0].vertex1.x, 2.0);
  EXPECT_EQ(check_wall(tris[1]), "");

  // the same two facets in binary
  std::string bin(80, ' ');
  const std::uint32_t count = 2;
  bin.append(reinterpret_cast<const char *>(&count), 4);
  const float facets[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0},
                               {0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const auto &f : facets) {
    bin.append(reinterpret_cast<const char *>(f), sizeof f);
    bin.append(2, '\0');
  }
  const std::string binary = write_temp("two_bin.stl", bin);
  std::vector<WallGeometry> tris_bin;
  ASSERT_TRUE(read_stl(binary, 2.0, {0, 0, 1}, tris_bin, error)) << error;
  ASSERT_EQ(tris_bin.size(), 2u);
  EXPECT_EQ(tris_bin[1].vertex1.y, 2.0);

  EXPECT_FALSE(read_stl(write_temp("junk.stl", "hello"), 1.0, {}, tris, error));
  EXPECT_NE(error.find("neither a binary STL nor an ASCII one"), std::string::npos);
}
