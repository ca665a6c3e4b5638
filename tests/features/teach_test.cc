// Extraction on imagery the model was not trained on (issue 14): a
// synthetic suburb seen through another sensor's colour balance, where the
// shared synthetic model (seeds 101-103) loses the roads, must get them back
// with structure as a teacher (teach.h) and with weak labels from its road
// centrelines (classify/weak_labels.h); on real imagery (tools/loro.sh's
// leave-one-region-out cases) the measured figures are floors.
#include "survey/features/teach.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "survey/classify/classifier.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/training.h"
#include "survey/classify/weak_labels.h"
#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"
#include "survey/sim/scene.h"

#include "extract_support.h"
#include "sim_support.h"
#include "test_support.h"

namespace survey::features {
namespace {

// A held-out scene written out (its truth roads as GeoJSON), its image
// through a sensor with another colour balance: blue and green darker,
// red brighter, lower contrast.
struct ShiftedScene {
  testing::TempDir dir;
  raster::Image image;
  cv::Mat labels;
  double gsd_m = 0.0;
  std::string truth;  // truth centrelines

  explicit ShiftedScene(uint64_t seed) {
    sim::SceneOptions o;
    o.seed = seed;
    o.years = 1;
    gsd_m = o.gsd_m;
    const sim::Scene scene = sim::GenerateScene(o);
    sim::WriteScene(scene, dir.Path("scene"));
    truth = dir.Path("scene/" + scene.epochs[0].name + "_roads.geojson");
    image = sim::ImageOfEpoch(scene.epochs[0], gsd_m);
    labels = scene.epochs[0].labels;
    std::vector<cv::Mat> bgr;
    cv::split(image.colour, bgr);
    bgr[0].convertTo(bgr[0], CV_8U, 0.55, 10.0);
    bgr[1].convertTo(bgr[1], CV_8U, 0.75, 20.0);
    bgr[2].convertTo(bgr[2], CV_8U, 0.8, 60.0);
    cv::merge(bgr, image.colour);
  }

  eval::EvaluationReport Score(const classify::Model& model,
                               const ExtractOptions& options,
                               ExtractResult* r) const {
    NetworkExtractor extractor(model, options);
    extractor.Extract(image, gsd_m, r);
    const std::string pred = dir.Path("pred.geojson");
    std::ofstream(pred) << NetworkToGeoJson(r->network, image.georef);
    return eval::EvaluateFiles({pred, truth, ""}, eval::EvaluationOptions{});
  }
};

double RoadIou(const cv::Mat& labels, const cv::Mat& truth) {
  return classify::EvaluateClassification(labels, truth).score(classify::kRoad).iou;
}

TEST(Teach, RecoversRoadsUnderAColourShift) {
  const ShiftedScene scene(31);
  const classify::Model& model = testing::ModelOfSeeds101To103();
  ExtractResult r;
  const eval::EvaluationReport before = scene.Score(model, ExtractOptions{}, &r);
  const double iou_before = RoadIou(r.labels, scene.labels);
  ExtractOptions taught;
  taught.teach.enabled = true;
  const eval::EvaluationReport after = scene.Score(model, taught, &r);
  const double iou_after = RoadIou(r.labels, scene.labels);
  std::printf("%s\n", r.teach.Summary().c_str());
  testing::PrintEvaluation("shifted scene, untaught", before);
  testing::PrintEvaluation("shifted scene, taught", after);
  std::printf("road IoU %.3f -> %.3f\n", iou_before, iou_after);
  ASSERT_TRUE(r.teach.applied) << r.teach.warning;
  EXPECT_EQ(r.teach.rounds.size(), 2u);
  // Measured 2026-12-25: see the printout (floors a little under).
  EXPECT_GE(after.junctions.f1, before.junctions.f1 + 0.2);
  EXPECT_GE(after.junctions.f1, 0.8);
  EXPECT_GE(iou_after, iou_before + 0.1);
}

TEST(Teach, TooLittleRoadShapedRoadFallsBackToTheModel) {
  // A uniform image: no road-shaped component, the model is kept.
  raster::Image image;
  image.colour = cv::Mat(256, 256, CV_8UC3, cv::Scalar(90, 90, 90));
  image.layout = raster::BandLayout::kRgb;
  TeachOptions options;
  options.enabled = true;
  TeachReport report;
  const classify::Model& model = testing::ModelOfSeeds101To103();
  const classify::Model out =
      TeachFromStructure(model, image, 0.5, roads::FilterOptions{}, options, &report);
  EXPECT_FALSE(report.applied);
  EXPECT_NE(report.warning.find("too little road-shaped road"), std::string::npos)
      << report.warning;
  ASSERT_EQ(out.classes.size(), model.classes.size());
  EXPECT_EQ(out.classes[0].mean, model.classes[0].mean);
}

TEST(Teach, OptionsAreChecked) {
  TeachOptions o;
  o.rounds = 0;
  EXPECT_THROW(o.Check(), OptionError);
  o = TeachOptions();
  o.max_width_m = 1.0;  // under min_width_m
  EXPECT_THROW(o.Check(), OptionError);
  o = TeachOptions();
  o.far_m = 0.0;
  EXPECT_THROW(o.Check(), OptionError);
  o = TeachOptions();
  EXPECT_NO_THROW(o.Check());
}

TEST(WeakLabels, RecoverRoadsUnderAColourShift) {
  const ShiftedScene scene(31);
  const classify::Model& prior = testing::ModelOfSeeds101To103();
  classify::WeakImage w;
  w.image = scene.image;
  w.gsd_m = scene.gsd_m;
  w.source = "shifted scene 31";
  w.allowed = classify::WeakLabelsFromCentrelines(scene.truth,
                                                  scene.image.georef,
                                                  scene.image.colour.size(),
                                                  scene.gsd_m,
                                                  classify::WeakLabelOptions{});
  EXPECT_GT(cv::countNonZero(w.allowed == classify::ClassBit(classify::kRoad)), 1000);
  EXPECT_GT(cv::countNonZero(w.allowed == classify::kNotRoad), 10000);
  const classify::Model model =
      classify::TrainFromWeakLabels(prior, {w}, classify::WeakLabelOptions{});
  ExtractResult r;
  const eval::EvaluationReport before = scene.Score(prior, ExtractOptions{}, &r);
  const double iou_before = RoadIou(r.labels, scene.labels);
  const eval::EvaluationReport after = scene.Score(model, ExtractOptions{}, &r);
  const double iou_after = RoadIou(r.labels, scene.labels);
  testing::PrintEvaluation("shifted scene, prior model", before);
  testing::PrintEvaluation("shifted scene, weak labels", after);
  std::printf("road IoU %.3f -> %.3f\n", iou_before, iou_after);
  // Measured 2026-12-25: see the printout (floors a little under).
  EXPECT_GE(after.junctions.f1, before.junctions.f1 + 0.2);
  EXPECT_GE(after.junctions.f1, 0.8);
  EXPECT_GE(iou_after, iou_before + 0.1);
}

TEST(WeakLabels, CentrelinesWithoutRoadAreRefused) {
  const ShiftedScene scene(31);
  classify::WeakImage w;
  w.image = scene.image;
  w.gsd_m = scene.gsd_m;
  w.source = "empty";
  w.allowed = cv::Mat(scene.image.colour.size(), CV_8UC1, cv::Scalar(classify::kNotRoad));
  EXPECT_THROW(classify::TrainFromWeakLabels(
                   testing::ModelOfSeeds101To103(), {w}, classify::WeakLabelOptions{}),
               InputError);
}

}  // namespace
}  // namespace survey::features
