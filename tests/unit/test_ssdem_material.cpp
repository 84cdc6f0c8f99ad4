#include "core/ssdem_material.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

using pkddem::SsdemMaterialFile;
using pkddem::SsdemMaterialSpec;
using pkddem::RestitutionLaw;
using pkddem::restitution_problem;

namespace {
std::string write_temp(const std::string &name, const std::string &text)
{
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}
}    // namespace

TEST(SsdemMaterial, DefaultsAndRanges)
{
  SsdemMaterialSpec spec;
  EXPECT_EQ(spec.finish(), "kn is required");
  EXPECT_EQ(spec.set("kn", 700.0), "");
  EXPECT_EQ(spec.finish(), "");
  EXPECT_DOUBLE_EQ(spec.m.kt, 200.0);    // kt = 2/7 kn
  EXPECT_EQ(spec.m.en, 1.0);
  EXPECT_EQ(spec.m.mus, 0.0);
  EXPECT_NE(spec.set("kn", -1.0), "");
  EXPECT_NE(spec.set("kn", 0.0), "");
  EXPECT_NE(spec.set("en", 0.0), "");
  EXPECT_NE(spec.set("et", 1.5), "");
  EXPECT_EQ(spec.set("et", 1.0), "");
  EXPECT_NE(spec.set("mus", -0.1), "");
  EXPECT_NE(spec.set("mur", std::nan("")), "");
  EXPECT_NE(spec.set("bogus", 1.0), "");
  EXPECT_FALSE(spec.is_keyword("bogus"));
}

TEST(SsdemMaterial, RestitutionRangesAreOneRulePerLaw)
{
  // soft-sphere (pair_coeff ssdem, soft walls): en, et in (0,1]
  using L = RestitutionLaw;
  for (const char *key : {"en", "et"}) {
    for (double ok : {1.0, 0.5, 1e-300}) EXPECT_EQ(restitution_problem(key, ok, L::SoftSphere), "");
    for (double bad : {0.0, -0.5, -1.0, 1.0 + 1e-15, std::nan("")})
      EXPECT_NE(restitution_problem(key, bad, L::SoftSphere), "") << key << " " << bad;
  }
  // hard-sphere (fix hsdem and its walls): en in [0,1], et in [-1,1]
  for (double ok : {0.0, 0.5, 1.0}) EXPECT_EQ(restitution_problem("en", ok, L::HardSphere), "");
  for (double ok : {-1.0, 0.0, 1.0}) EXPECT_EQ(restitution_problem("et", ok, L::HardSphere), "");
  for (double bad : {-1e-300, 1.0 + 1e-15, -1.0, std::nan("")})
    EXPECT_NE(restitution_problem("en", bad, L::HardSphere), "") << bad;
  for (double bad : {-1.0 - 1e-15, 1.0 + 1e-15, std::nan("")})
    EXPECT_NE(restitution_problem("et", bad, L::HardSphere), "") << bad;
  // the message names the key, the range, the value and the law
  EXPECT_EQ(restitution_problem("et", -0.5, L::SoftSphere).rfind("et must lie in (0,1], not -0.5", 0),
            0u);
  EXPECT_NE(restitution_problem("et", -0.5, L::SoftSphere).find("soft-sphere"), std::string::npos);
  EXPECT_EQ(restitution_problem("et", -1.5, L::HardSphere).rfind("et must lie in [-1,1], not -1.5", 0),
            0u);
  EXPECT_EQ(restitution_problem("en", -0.1, L::HardSphere).rfind("en must lie in [0,1], not -0.1", 0),
            0u);
  // a spec applies the law it is given (pair_coeff: soft), and re-checks what it holds
  SsdemMaterialSpec spec;
  EXPECT_NE(spec.set("et", -1.0), "");
  EXPECT_EQ(spec.set("et", -1.0, L::HardSphere), "");
  EXPECT_EQ(spec.set("en", 0.0, L::HardSphere), "");
  EXPECT_EQ(spec.restitution_problems(L::HardSphere), "");
  EXPECT_EQ(spec.restitution_problems(L::SoftSphere).rfind("en must lie in (0,1], not 0", 0), 0u);
  EXPECT_EQ(spec.set("en", 0.7), "");
  EXPECT_EQ(spec.restitution_problems(L::SoftSphere).rfind("et must lie in (0,1], not -1", 0), 0u);
  SsdemMaterialSpec none;    // nothing given: nothing to check
  EXPECT_EQ(none.restitution_problems(L::SoftSphere), "");
}

TEST(SsdemMaterial, MixingIsGeometric)
{
  pkddem::SsdemMaterial a, b;
  a.kn = 100;
  b.kn = 400;
  a.en = 0.5;
  b.en = 0.8;
  const auto m = pkddem::mix(a, b);
  EXPECT_DOUBLE_EQ(m.kn, 200.0);
  EXPECT_DOUBLE_EQ(m.en, std::sqrt(0.4));
  EXPECT_EQ(m.mus, 0.0);
}

TEST(SsdemMaterial, ReadsTheShippedFile)
{
  SsdemMaterialFile file;
  std::string error;
  const std::string path = PKDDEM_SOURCE_DIR "/potentials/pkddem.ssdem";
  ASSERT_TRUE(pkddem::read_material_file(path, "si", file, error)) << error;
  EXPECT_EQ(file.units, "si");    // from the header's UNITS: tag
  EXPECT_EQ(file.date, "2026-12-20");
  EXPECT_EQ(file.stiffness_factor, 1.0);
  ASSERT_TRUE(file.materials.count("glass_beads"));
  ASSERT_TRUE(file.materials.count("s12_hopper"));
  auto hopper = file.materials["s12_hopper"];
  EXPECT_EQ(hopper.finish(), "");
  EXPECT_DOUBLE_EQ(hopper.m.kn, 8.0e4);    // S12 baseline
  EXPECT_DOUBLE_EQ(hopper.m.kt, 2.29e4);
  EXPECT_DOUBLE_EQ(hopper.m.mus, 0.2);
  // measured materials give no kn: it belongs to the scene (S12's rule), pair_coeff asks
  for (const char *name : {"glass_foerster94", "granite_durda11", "basalt_regolith",
                           "ice_bridges84", "tantalum_projectile", "steel"}) {
    ASSERT_TRUE(file.materials.count(name)) << name;
    auto spec = file.materials[name];
    EXPECT_FALSE(spec.has_kn) << name;
    EXPECT_EQ(spec.finish(), "kn is required") << name;
  }
  EXPECT_DOUBLE_EQ(file.materials["granite_durda11"].m.en, 0.83);    // Durda et al. 2011
  EXPECT_DOUBLE_EQ(file.materials["glass_foerster94"].m.mus, 0.092);    // Foerster et al. 1994

  // a cgs run converts the stiffnesses; an lj run cannot, and says what to do
  ASSERT_TRUE(pkddem::read_material_file(path, "cgs", file, error)) << error;
  EXPECT_EQ(file.stiffness_factor, 1.0e3);
  EXPECT_FALSE(pkddem::read_material_file(path, "lj", file, error));
  EXPECT_NE(error.find("is in units si"), std::string::npos) << error;
  EXPECT_NE(error.find("units lj are in use"), std::string::npos) << error;
  EXPECT_NE(error.find("use a material file in units lj"), std::string::npos) << error;
}

TEST(SsdemMaterial, UnitsFromTheHeader)
{
  SsdemMaterialFile file;
  std::string error;
  // the header's UNITS: tag, as LAMMPS potential files have it
  auto path = write_temp("header.ssdem", "# DATE: 2026-01-02 UNITS: lj CONTRIBUTOR: x\n"
                                         "sand kn 5 en 0.5\n");
  ASSERT_TRUE(pkddem::read_material_file(path, "lj", file, error)) << error;
  EXPECT_EQ(file.units, "lj");
  EXPECT_EQ(file.date, "2026-01-02");
  EXPECT_DOUBLE_EQ(file.materials["sand"].m.en, 0.5);
  EXPECT_FALSE(pkddem::read_material_file(path, "si", file, error));
  EXPECT_NE(error.find("is in units lj"), std::string::npos) << error;
  EXPECT_NE(error.find("units si are in use"), std::string::npos) << error;
  // si file in a cgs run: kn, kt x 1000
  path = write_temp("header_si.ssdem", "# UNITS: si\nsand kn 5\n");
  ASSERT_TRUE(pkddem::read_material_file(path, "cgs", file, error)) << error;
  EXPECT_EQ(file.stiffness_factor, 1.0e3);
  // the tag is read from the first line only
  path = write_temp("late.ssdem", "# materials\n# UNITS: si\nsand kn 5\n");
  EXPECT_FALSE(pkddem::read_material_file(path, "si", file, error));
  EXPECT_NE(error.find("no units"), std::string::npos) << error;
  // a 'units' line still works, and must agree with the header
  path = write_temp("line.ssdem", "units cgs\nsand kn 5\n");
  ASSERT_TRUE(pkddem::read_material_file(path, "si", file, error)) << error;
  EXPECT_EQ(file.stiffness_factor, 1.0e-3);
  path = write_temp("both.ssdem", "# UNITS: si\nunits cgs\nsand kn 5\n");
  EXPECT_FALSE(pkddem::read_material_file(path, "si", file, error));
  EXPECT_NE(error.find(":2: 'units cgs' contradicts the header's UNITS: si"), std::string::npos)
      << error;
}

TEST(SsdemMaterial, FileErrorsNameTheLine)
{
  SsdemMaterialFile file;
  std::string error;
  EXPECT_FALSE(pkddem::read_material_file("/nonexistent/x.ssdem", "si", file, error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);

  const struct {
    const char *text;
    const char *expect;
  } cases[] = {
      {"units si\nsand kn 1e4 kq 3\n", ":2: unknown keyword kq"},
      {"units si\nsand kn abc\n", ":2: value of kn is not a number: abc"},
      {"units si\nsand kn\n", ":2: expected a name followed by keyword value pairs"},
      {"units si\nsand kn -5\n", ":2: kn must be > 0"},
      {"units furlongs\n", ":1: expected 'units STYLE' with a LAMMPS unit style"},
      {"# UNITS: furlongs\n", ":1: UNITS: must be followed by a LAMMPS unit style"},
      {"# UNITS:\nsand kn 5\n", ":1: UNITS: must be followed by a LAMMPS unit style"},
      {"sand kn 5\n", "no units: give them in the first line"},
      {"units si\nsand kn 5\nsand kn 6\n", ":3: material sand defined twice"},
  };
  for (const auto &c : cases) {
    const std::string path = write_temp("bad.ssdem", c.text);
    EXPECT_FALSE(pkddem::read_material_file(path, "si", file, error)) << c.text;
    EXPECT_NE(error.find(c.expect), std::string::npos) << error;
  }
}

TEST(SsdemMaterial, StiffnessUnits)
{
  EXPECT_EQ(pkddem::stiffness_unit_factor("si", "si"), 1.0);
  EXPECT_EQ(pkddem::stiffness_unit_factor("si", "cgs"), 1.0e3);    // N/m -> dyne/cm
  EXPECT_EQ(pkddem::stiffness_unit_factor("cgs", "si"), 1.0e-3);
  EXPECT_EQ(pkddem::stiffness_unit_factor("si", "lj"), 0.0);
}
