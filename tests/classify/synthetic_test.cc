// Classification of synthetic suburbs with exact truth: train on one scene,
// classify another seed's scene (both years), hold per-class IoU floors.
#include <gtest/gtest.h>

#include <cstdio>

#include "survey/classify/classifier.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/training.h"
#include "survey/sim/scene.h"

#include "sim_support.h"

namespace survey::classify {
namespace {

// As the paper (3-5 training images per class): trains on three scenes of
// other seeds and seasons, classifies a held-out seed's scene.
ClassificationReport TrainAndClassify(double gsd_m, uint64_t seed, int test_epoch) {
  sim::SceneOptions o;
  o.gsd_m = gsd_m;
  std::vector<TrainingImage> training;
  const std::pair<uint64_t, int> sources[] = {{seed + 1, 0}, {seed + 2, 1}, {seed + 3, 0}};
  for (const auto& [s, epoch] : sources) {
    o.seed = s;
    o.years = epoch + 1;
    training.push_back(testing::TrainingImageFromEpoch(sim::GenerateScene(o).epochs[epoch], gsd_m));
  }
  Model model = Train(training, TrainOptions{});
  o.seed = seed;
  o.years = test_epoch + 1;
  const sim::Scene test = sim::GenerateScene(o);
  const TrainingImage t = testing::TrainingImageFromEpoch(test.epochs[test_epoch], gsd_m);
  ImageClassifier classifier(model);
  cv::Mat labels;
  classifier.Classify(t.image, gsd_m, &labels);
  return EvaluateClassification(labels, t.labels);
}

void Print(const char* what, const ClassificationReport& r) {
  std::printf("%s: overall %.3f", what, r.overall_accuracy);
  for (ClassCode c : kClasses) {
    const ClassScore& s = r.score(c);
    std::printf("; %s P %.3f R %.3f IoU %.3f", ClassName(c), s.precision, s.recall, s.iou);
  }
  std::printf("\n");
}

// The floor (road IoU >= 0.9) holds for a held-out scene of the
// training season at every GSD. Across seasons (the second year's colour
// shift) one Gaussian per class loses a few points: measured 0.88-0.93 on
// 2026-12-14, guarded here at 0.85.
TEST(SyntheticScene, RoadIouOnAHeldOutSeedSameSeason) {
  for (double gsd : {0.5, 0.3, 1.0}) {
    const ClassificationReport r = TrainAndClassify(gsd, 10, 0);
    char what[64];
    std::snprintf(what, sizeof(what), "gsd %.1f, held-out seed 10, year 1", gsd);
    Print(what, r);
    EXPECT_GE(r.score(kRoad).iou, 0.9) << "gsd " << gsd;
    EXPECT_GE(r.score(kGreenery).iou, 0.85) << "gsd " << gsd;
    EXPECT_GE(r.score(kWater).iou, 0.8) << "gsd " << gsd;
  }
}

TEST(SyntheticScene, RoadIouOnAHeldOutSeedOtherSeason) {
  for (double gsd : {0.5, 0.3, 1.0}) {
    const ClassificationReport r = TrainAndClassify(gsd, 20, 1);
    char what[64];
    std::snprintf(what, sizeof(what), "gsd %.1f, held-out seed 20, year 2", gsd);
    Print(what, r);
    EXPECT_GE(r.score(kRoad).iou, 0.85) << "gsd " << gsd;
  }
}

}  // namespace
}  // namespace survey::classify
