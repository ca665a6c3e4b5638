// The kernel versions (survey/util/isa.h) against each other on a synthetic
// scene: features bit for bit and labels equal, whatever the CPU runs; and
// SURVEY_ISA, read by the binary.
#include "survey/util/isa.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "survey/classify/classifier.h"
#include "survey/classify/features.h"
#include "survey/sim/scene.h"

#include "cli_support.h"
#include "mat_support.h"
#include "sim_support.h"

namespace survey::classify {
namespace {

struct Output {
  FeatureStack features;
  cv::Mat labels;
};

Output ClassifyScene(const Model& model, const raster::Image& image, double gsd_m) {
  Output out;
  FeatureExtractor(model.features).Compute(image, gsd_m, &out.features);
  ImageClassifier(model).Classify(image, gsd_m, &out.labels);
  return out;
}

// The AVX2 and AVX-512 versions give the same bits (the same operations,
// FMA contracted alike, in 8 or 16 lanes); the baseline, without FMA, rounds
// the Gabor taps differently: its features differ in the last bits, and a
// label only at a near tie.
TEST(Isa, KernelVersionsGiveTheSameFeaturesAndLabels) {
  sim::SceneOptions o;
  o.seed = 104;
  o.years = 1;
  const sim::Scene scene = sim::GenerateScene(o);
  const raster::Image image = sim::ImageOfEpoch(scene.epochs[0], o.gsd_m);
  const Model& model = testing::ModelOfSeeds101To103();
  std::map<Isa, Output> out;
  for (Isa v : {Isa::kBaseline, Isa::kAvx2, Isa::kAvx512}) {
    if (v > CpuIsa()) {
      std::printf("[ NOTE     ] this CPU has no %s: not compared\n", IsaName(v));
      continue;
    }
    ScopedIsa isa(v);
    EXPECT_EQ(ActiveIsa(), v);
    out[v] = ClassifyScene(model, image, o.gsd_m);
  }
  const Output& base = out.at(Isa::kBaseline);
  ASSERT_GE(base.features.size(), 5);
  for (const auto& [v, got] : out) {
    ASSERT_EQ(got.features.size(), base.features.size());
    for (int k = 0; k < got.features.size(); ++k) {
      const double diff = cv::norm(got.features.planes[k], base.features.planes[k], cv::NORM_INF);
      EXPECT_LT(diff, 1e-4) << IsaName(v) << " " << got.features.names[k];
      if (v == Isa::kAvx512 && out.count(Isa::kAvx2)) {
        EXPECT_TRUE(
            testing::BitIdentical(got.features.planes[k], out.at(Isa::kAvx2).features.planes[k]))
            << got.features.names[k];
      }
    }
    const int changed = cv::countNonZero(got.labels != base.labels);
    std::printf("[ NOTE     ] %s: %d of %d labels differ from the baseline's\n",
                IsaName(v),
                changed,
                static_cast<int>(got.labels.total()));
    EXPECT_LE(changed, static_cast<int>(got.labels.total() / 10000)) << IsaName(v);
  }
}

TEST(Isa, ScopedIsaRestoresAndRefusesWhatTheCpuLacks) {
  const Isa before = ActiveIsa();
  {
    ScopedIsa isa(Isa::kBaseline);
    EXPECT_EQ(ActiveIsa(), Isa::kBaseline);
  }
  EXPECT_EQ(ActiveIsa(), before);
  if (CpuIsa() < Isa::kAvx512) {
    EXPECT_THROW(ScopedIsa{Isa::kAvx512}, OptionError);
  }
  EXPECT_STREQ(IsaName(Isa::kAvx2), "avx2");
}

TEST(Isa, TheBinaryRefusesAnUnknownSurveyIsa) {
  testing::TempDir tmp;
  const testing::CliResult r = testing::RunSurvey(
      "synth --out " + tmp.Path("scene") + " --seed 3 --years 1 --width-m 200 --height-m 200", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string args =
      "classify " + tmp.Path("scene/year1.tif") + " -o " + tmp.Path("labels.tif");
  ASSERT_EQ(setenv("SURVEY_ISA", "sse9", 1), 0);
  const testing::CliResult refused = testing::RunSurvey(args, tmp);
  ASSERT_EQ(setenv("SURVEY_ISA", "baseline", 1), 0);
  const testing::CliResult baseline = testing::RunSurvey(args, tmp);
  unsetenv("SURVEY_ISA");
  EXPECT_EQ(refused.exit_code, 2);
  testing::ExpectOneErrorLine(refused, "SURVEY_ISA must be baseline, avx2 or avx512, got 'sse9'");
  EXPECT_EQ(baseline.exit_code, 0) << baseline.err;
}

}  // namespace
}  // namespace survey::classify
