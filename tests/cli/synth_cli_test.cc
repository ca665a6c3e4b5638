// `survey synth --recipe FILE`: every key of the recipe sets the flag of its
// name, flags given on the command line win, and a missing file, an unknown
// key or a bad value is one error line (README, "Errors and exit codes").
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "cli_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

constexpr const char* kSmall = "width-m = 200\nheight-m = 200\nyears = 1\n";

TEST(SynthRecipe, RecipeKeysSetTheirFlags) {
  TempDir tmp;
  WriteFile(tmp.Path("seed7.toml"), std::string("# a comment\nseed = 7\n") + kSmall);
  WriteFile(tmp.Path("seed1.toml"), std::string("seed = 1  # the default\n") + kSmall);
  CliResult r = RunSurvey("synth --out " + tmp.Path("plain") +
                              " --years 1 --width-m 200 "
                              "--height-m 200",
                          tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("synth --recipe " + tmp.Path("seed7.toml") + " --out " + tmp.Path("r7"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("synth --recipe " + tmp.Path("seed1.toml") + " --out " + tmp.Path("r1"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // A flag given overrides the recipe.
  r = RunSurvey("synth --recipe " + tmp.Path("seed7.toml") + " --seed 1 --out " + tmp.Path("o1"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string plain = Slurp(tmp.Path("plain/year1.tif"));
  ASSERT_GT(plain.size(), 1000u);
  EXPECT_TRUE(Slurp(tmp.Path("r7/year1.tif")) != plain) << "the recipe's seed was ignored";
  EXPECT_TRUE(Slurp(tmp.Path("r1/year1.tif")) == plain);
  EXPECT_TRUE(Slurp(tmp.Path("o1/year1.tif")) == plain);
  EXPECT_NE(Slurp(tmp.Path("r7/scene.json")).find("\"seed\": 7"), std::string::npos);
}

// The bundled recipe gives the sample the README describes: two years of a
// 512 m suburb at 0.5 m (1024 x 1024 px), year 2 misregistered by 1.4 m.
TEST(SynthRecipe, BundledRecipeGivesTheReadmeSample) {
  TempDir tmp;
  const CliResult r = RunSurvey("synth --recipe " SURVEY_SOURCE_DIR
                                "/samples/suburb/scene.toml "
                                "--out " +
                                    tmp.Path("scene"),
                                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string scene = Slurp(tmp.Path("scene/scene.json"));
  EXPECT_NE(scene.find("\"width_px\": 1024"), std::string::npos) << scene;
  EXPECT_TRUE(std::filesystem::exists(tmp.Path("scene/year2.tif")));
  std::smatch m;
  const std::string year2 = scene.substr(scene.find("\"year2\""));
  ASSERT_TRUE(std::regex_search(
      year2, m, std::regex("\"shift_x_m\": ([-0-9.e]+),\\s*\"shift_y_m\": ([-0-9.e]+)")))
      << scene;
  const double shift = std::hypot(std::stod(m[1]), std::stod(m[2]));
  EXPECT_NEAR(shift, 1.4, 0.05) << scene;
}

TEST(SynthRecipe, BadRecipesAreOneErrorLine) {
  TempDir tmp;
  struct Case {
    std::string text;  // "" = no file
    int exit_code;
    std::string fragment;
  };
  const Case cases[] = {
      {"", 3, "no such recipe"},
      {"seeds = 7\n", 2, "unknown key 'seeds'"},
      {"seed = seven\n", 2, "seed"},
      {"gsd = 5\n", 2, "gsd"},
      {"just words\n", 2, "key = value"},
      {"out = elsewhere\n", 2, "out"},
      {"recipe = other.toml\n", 2, "recipe"},
  };
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string recipe = tmp.Path("r" + std::to_string(i) + ".toml");
    if (!c.text.empty()) WriteFile(recipe, c.text);
    const std::string out = tmp.Path("out" + std::to_string(i++));
    const CliResult r = RunSurvey("synth --recipe " + recipe + " --out " + out, tmp);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
    ExpectOneErrorLine(r, c.fragment);
    if (c.fragment != "gsd") ExpectOneErrorLine(r, recipe);
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace
}  // namespace survey::testing
