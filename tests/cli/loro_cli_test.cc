// Leave-one-region-out, as tools/loro.sh measures it (README "Adaptation to
// new imagery"): a model trained as the bundled one but without Joplin's
// labels, run on the Joplin 2011 mosaic with --adapt, scored against the
// hand-drawn streets; and on Joplin 2009, where that model calls the lawns
// road, the adaptation's safeguard refuses the collapse with a warning and
// self-training by structure (--teach-retrain) recovers the streets.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "cli_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::RunSurvey;

// The first "key": number of a JSON text.
double FirstNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return -1.0;
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

TEST(LeaveOneRegionOut, JoplinWithoutJoplinAdapted) {
  SURVEY_REQUIRE_DATA(j09, "joplin/joplin_2009_utm15n.tif");
  SURVEY_REQUIRE_DATA(j11, "joplin/joplin_2011_utm15n.tif");
  SURVEY_REQUIRE_DATA(pr, "puerto_rico/pr_2017_pre_utm19n.tif");
  SURVEY_REQUIRE_DATA(vegas, "vegas/vegas_img0_rgb.tif");
  testing::TempDir tmp;
  const std::string labels = std::string(SURVEY_SOURCE_DIR) + "/libsurvey/models/labels/";
  const std::string truth = std::string(SURVEY_SOURCE_DIR) + "/tests/data/joplin_roads.geojson";
  testing::CliResult r =
      RunSurvey("train -q --components 3 -i " + pr + " --vector-labels " + labels +
                    "puerto_rico_2017_pre.geojson -i " + vegas + " --vector-labels " + labels +
                    "vegas_west.geojson -o " + tmp.Path("no_joplin.yml"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto f1 = [&](const std::string& image, const std::string& flags) {
    testing::CliResult x = RunSurvey("extract " + image + " -m " + tmp.Path("no_joplin.yml") +
                                         " -q " + flags + " -o " + tmp.Path("f.geojson"),
                                     tmp);
    EXPECT_EQ(x.exit_code, 0) << x.err;
    const std::string err = x.err;
    x = RunSurvey("eval -q --pred " + tmp.Path("f.geojson") + " --truth " + truth + " --report " +
                      tmp.Path("e.json"),
                  tmp);
    EXPECT_EQ(x.exit_code, 0) << x.err;
    return std::make_pair(FirstNumber(testing::Slurp(tmp.Path("e.json")), "f1"), err);
  };
  const auto [plain, plain_err] = f1(j11, "");
  const auto [adapted, adapted_err] = f1(j11, "--adapt");
  std::printf("Joplin 2011 without Joplin: junction F1 %.3f, with --adapt %.3f\n", plain, adapted);
  // Measured 2026-12-21: 0.239 and 0.755; the model trained with Joplin
  // (bundled) gives 0.754, and the target is 90% of it.
  EXPECT_LT(plain, 0.4);
  EXPECT_GE(adapted, 0.68);
  EXPECT_EQ(adapted_err.find("warning"), std::string::npos) << adapted_err;

  const auto [fallback, fallback_err] = f1(j09, "--adapt");
  std::printf("Joplin 2009 without Joplin --adapt: F1 %.3f; %s\n", fallback, fallback_err.c_str());
  EXPECT_NE(fallback_err.find("collapsed class road"), std::string::npos) << fallback_err;
  EXPECT_NE(fallback_err.find("unadapted model"), std::string::npos) << fallback_err;

  // Structure as a teacher and weak labels (README "Adaptation to new
  // imagery"). Measured 2026-12-25: Joplin 2011 --teach 0.769; Joplin 2009
  // --teach refused (warning, untaught model: 0.042); weak labels from the
  // truth centrelines with this model as the prior: Joplin 2009 0.528.
  const auto [taught, taught_err] = f1(j11, "--teach");
  std::printf("Joplin 2011 without Joplin --teach: F1 %.3f\n", taught);
  EXPECT_GE(taught, 0.70);
  EXPECT_EQ(taught_err.find("warning"), std::string::npos) << taught_err;
  const auto [refused, refused_err] = f1(j09, "--teach");
  EXPECT_NE(refused_err.find("untaught model"), std::string::npos) << refused_err;
  // Self-training by structure (--teach-retrain, features/teach.h): the
  // seed comes from the most road-shaped class (Joplin 2009's streets are
  // this model's background). Measured 2026-12-25: Joplin 2009 0.043 ->
  // 0.723 (in-region bundled model 0.654), Joplin 2011 0.724; floors under.
  const auto [self09, self09_err] = f1(j09, "--teach-retrain");
  const auto [self11, self11_err] = f1(j11, "--teach-retrain");
  std::printf("without Joplin --teach-retrain: Joplin 2009 F1 %.3f, 2011 %.3f\n", self09, self11);
  EXPECT_GE(self09, 0.62);
  EXPECT_GE(self11, 0.65);
  EXPECT_EQ(self09_err.find("warning"), std::string::npos) << self09_err;
  EXPECT_EQ(self11_err.find("warning"), std::string::npos) << self11_err;
  r = RunSurvey("train -q -i " + j09 + " --centrelines " + truth + " --prior-model " +
                    tmp.Path("no_joplin.yml") + " -o " + tmp.Path("weak.yml"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  testing::CliResult x = RunSurvey(
      "extract " + j09 + " -m " + tmp.Path("weak.yml") + " -q -o " + tmp.Path("w.geojson"), tmp);
  ASSERT_EQ(x.exit_code, 0) << x.err;
  x = RunSurvey("eval -q --pred " + tmp.Path("w.geojson") + " --truth " + truth + " --report " +
                    tmp.Path("w.json"),
                tmp);
  ASSERT_EQ(x.exit_code, 0) << x.err;
  const double weak = FirstNumber(testing::Slurp(tmp.Path("w.json")), "f1");
  std::printf("Joplin 2009 weak labels: F1 %.3f\n", weak);
  EXPECT_GE(weak, 0.46);
  // Option errors: --prior-model alone, and a centrelines count that is
  // neither 1 nor one per image.
  x = RunSurvey("train -q -i " + j09 + " --vector-labels " + truth + " --prior-model " +
                    tmp.Path("no_joplin.yml") + " -o " + tmp.Path("bad.yml"),
                tmp);
  EXPECT_NE(x.exit_code, 0);
  EXPECT_NE(x.err.find("--prior-model needs --centrelines"), std::string::npos) << x.err;
  x = RunSurvey("train -q -i " + j09 + " -i " + j11 + " -i " + j09 + " --centrelines " + truth +
                    " --centrelines " + truth + " -o " + tmp.Path("bad.yml"),
                tmp);
  EXPECT_NE(x.exit_code, 0);
  EXPECT_NE(x.err.find("--centrelines"), std::string::npos) << x.err;
}

}  // namespace
}  // namespace survey
