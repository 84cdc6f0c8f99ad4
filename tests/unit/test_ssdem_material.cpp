#include "core/ssdem_material.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

using pkddem::SsdemMaterialFile;
using pkddem::SsdemMaterialSpec;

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
  ASSERT_TRUE(pkddem::read_material_file(PKDDEM_SOURCE_DIR "/potentials/pkddem.ssdem", file, error))
      << error;
  EXPECT_EQ(file.units, "si");
  ASSERT_TRUE(file.materials.count("glass_beads"));
  ASSERT_TRUE(file.materials.count("s12_hopper"));
  auto hopper = file.materials["s12_hopper"];
  EXPECT_EQ(hopper.finish(), "");
  EXPECT_DOUBLE_EQ(hopper.m.kn, 8.0e4);    // S12 baseline
  EXPECT_DOUBLE_EQ(hopper.m.kt, 2.29e4);
  EXPECT_DOUBLE_EQ(hopper.m.mus, 0.2);
}

TEST(SsdemMaterial, FileErrorsNameTheLine)
{
  SsdemMaterialFile file;
  std::string error;
  EXPECT_FALSE(pkddem::read_material_file("/nonexistent/x.ssdem", file, error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);

  const struct {
    const char *text;
    const char *expect;
  } cases[] = {
      {"units si\nsand kn 1e4 kq 3\n", ":2: unknown keyword kq"},
      {"units si\nsand kn abc\n", ":2: value of kn is not a number: abc"},
      {"units si\nsand kn\n", ":2: expected a name followed by keyword value pairs"},
      {"units si\nsand kn -5\n", ":2: kn must be > 0"},
      {"units furlongs\n", ":1: expected 'units si' or 'units cgs'"},
      {"sand kn 5\n", "no 'units si' or 'units cgs' line"},
      {"units si\nsand kn 5\nsand kn 6\n", ":3: material sand defined twice"},
  };
  for (const auto &c : cases) {
    const std::string path = write_temp("bad.ssdem", c.text);
    EXPECT_FALSE(pkddem::read_material_file(path, file, error)) << c.text;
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
