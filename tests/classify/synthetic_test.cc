// Classification of synthetic suburbs with exact truth: train on one scene,
// classify another seed's scene (both years), hold per-class IoU floors.
#include <gtest/gtest.h>

#include <cstdio>

#include "survey/classify/classifier.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/training.h"
#include "survey/sim/scene.h"

namespace survey::classify {
namespace {

TrainingImage FromEpoch(const sim::Epoch& e, double gsd_m) {
  TrainingImage ti;
  ti.image.layout = raster::BandLayout::kRgb;
  ti.image.colour = e.image;
  ti.image.valid = cv::Mat(e.image.size(), CV_8UC1, cv::Scalar(255));
  ti.image.georef = e.georef;
  ti.image.gsd_m = gsd_m;
  ti.gsd_m = gsd_m;
  ti.labels = e.labels;
  ti.source = e.name;
  return ti;
}

ClassificationReport TrainAndClassify(double gsd_m, uint64_t train_seed, uint64_t test_seed,
                                      int test_epoch) {
  sim::SceneOptions train_options;
  train_options.seed = train_seed;
  train_options.gsd_m = gsd_m;
  train_options.years = 1;
  const sim::Scene train = sim::GenerateScene(train_options);
  Model model = Train({FromEpoch(train.epochs[0], gsd_m)}, TrainOptions{});

  sim::SceneOptions test_options = train_options;
  test_options.seed = test_seed;
  test_options.years = test_epoch + 1;
  const sim::Scene test = sim::GenerateScene(test_options);
  const TrainingImage t = FromEpoch(test.epochs[test_epoch], gsd_m);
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

TEST(SyntheticScene, RoadIouAtHalfMetreOnAnotherSeed) {
  const ClassificationReport r = TrainAndClassify(0.5, 11, 12, 0);
  Print("gsd 0.5, seed 11 -> 12, year 1", r);
  EXPECT_GE(r.score(kRoad).iou, 0.9);
  EXPECT_GE(r.score(kGreenery).iou, 0.8);
  EXPECT_GE(r.score(kWater).iou, 0.8);
}

TEST(SyntheticScene, RoadIouOnAnotherSeasonAndGsd) {
  // The test scene's second year has another season and radiometry.
  const ClassificationReport r = TrainAndClassify(0.3, 21, 22, 1);
  Print("gsd 0.3, seed 21 -> 22, year 2", r);
  EXPECT_GE(r.score(kRoad).iou, 0.9);
  const ClassificationReport r1 = TrainAndClassify(1.0, 31, 32, 1);
  Print("gsd 1.0, seed 31 -> 32, year 2", r1);
  EXPECT_GE(r1.score(kRoad).iou, 0.9);
}

}  // namespace
}  // namespace survey::classify
