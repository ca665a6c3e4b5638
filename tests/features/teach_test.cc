// Extraction on imagery the model was not trained on (issue 14): a
// synthetic suburb seen through another sensor's colour balance, where the
// shared synthetic model (seeds 101-103) loses the roads, must get them back
// with structure as a teacher (teach.h) and with weak labels from its road
// centrelines (classify/weak_labels.h); on real imagery (tools/loro.sh's
// leave-one-region-out cases) the measured figures are floors.
#include "survey/features/teach.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "survey/classify/classifier.h"
#include "survey/classify/default_model.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/radiometry.h"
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
// through a sensor with another colour balance: contrast 0.6 and a bluish
// lift (blue +50, green +40, red +30): the model's road spreads over half
// the scene (46% of the pixels, truth about 15%). A stronger shift (blue
// x0.55) leaves no road at all, where the teacher has nothing to learn from
// and refuses; weak labels still recover it (measured, not asserted).
struct ShiftedScene {
  testing::TempDir dir;
  raster::Image image;
  cv::Mat labels;
  double gsd_m = 0.0;
  std::string truth;  // truth centrelines

  explicit ShiftedScene(uint64_t seed, bool shift = true) {
    sim::SceneOptions o;
    o.seed = seed;
    o.years = 1;
    gsd_m = o.gsd_m;
    const sim::Scene scene = sim::GenerateScene(o);
    sim::WriteScene(scene, dir.Path("scene"));
    truth = dir.Path("scene/" + scene.epochs[0].name + "_roads.geojson");
    image = sim::ImageOfEpoch(scene.epochs[0], gsd_m);
    labels = scene.epochs[0].labels;
    if (!shift) return;
    std::vector<cv::Mat> bgr;
    cv::split(image.colour, bgr);
    bgr[0].convertTo(bgr[0], CV_8U, 0.6, 50.0);
    bgr[1].convertTo(bgr[1], CV_8U, 0.6, 40.0);
    bgr[2].convertTo(bgr[2], CV_8U, 0.6, 30.0);
    cv::merge(bgr, image.colour);
  }

  eval::EvaluationReport Score(const classify::Model& model,
                               const ExtractOptions& options,
                               ExtractResult* r) const {
    NetworkExtractor extractor(model, options);
    extractor.Extract(image, gsd_m, r);
    return testing::ScoreNetwork(r->network, image.georef, truth, dir, "pred");
  }
};

// Junction F1, 0 when nothing was extracted (the report's NaN).
double F1(const eval::EvaluationReport& r) {
  return std::isnan(r.junctions.f1) ? 0.0 : r.junctions.f1;
}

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
  // Measured 2026-12-25: junction F1 0.318 -> 0.684, road IoU 0.299 ->
  // 0.600, road 46.5% -> 23.6% of the pixels. Floors a little under.
  EXPECT_GE(F1(after), F1(before) + 0.3);
  EXPECT_GE(F1(after), 0.62);
  EXPECT_GE(iou_after, iou_before + 0.25);
}

TEST(Teach, TooLittleRoadShapedRoadFallsBackToTheModel) {
  // A uniform image: no road-shaped component, the model is kept (by the
  // bounded EM teacher and by self-training).
  raster::Image image;
  image.colour = cv::Mat(256, 256, CV_8UC3, cv::Scalar(90, 90, 90));
  image.layout = raster::BandLayout::kRgb;
  for (bool retrain : {false, true}) {
    TeachOptions options;
    options.enabled = true;
    options.retrain = retrain;
    TeachReport report;
    const classify::Model& model = testing::ModelOfSeeds101To103();
    const classify::Model out =
        TeachFromStructure(model, image, 0.5, roads::FilterOptions{}, options, &report);
    EXPECT_FALSE(report.applied);
    EXPECT_EQ(report.self_trained, retrain);
    EXPECT_NE(report.warning.find("too little road-shaped road"), std::string::npos)
        << report.warning;
    ASSERT_EQ(out.classes.size(), model.classes.size());
    EXPECT_EQ(out.classes[0].mean, model.classes[0].mean);
  }
}

// Self-training (TeachOptions::retrain). The shared synthetic model with
// its road and background classes swapped is a model whose road class took
// another material (as the model trained without Joplin calls Joplin 2009's
// lawns road and its streets background): the roads are its background, and
// the bounded EM cannot move them; self-training seeds from the most
// road-shaped class and retrains.
classify::Model WithRoadAndBackgroundSwapped(const classify::Model& model) {
  classify::Model swapped = model;
  for (classify::ClassModel& c : swapped.classes) {
    if (c.code == classify::kRoad) {
      c.code = classify::kBackground;
    } else if (c.code == classify::kBackground) {
      c.code = classify::kRoad;
    }
  }
  return swapped;
}

TEST(Teach, SelfTrainingRecoversRoadsOfASwappedModel) {
  const ShiftedScene scene(31, /*shift=*/false);
  const classify::Model model = WithRoadAndBackgroundSwapped(testing::ModelOfSeeds101To103());
  ExtractResult r;
  const eval::EvaluationReport before = scene.Score(model, ExtractOptions{}, &r);
  const double iou_before = RoadIou(r.labels, scene.labels);
  ExtractOptions em;
  em.teach.enabled = true;
  const eval::EvaluationReport taught = scene.Score(model, em, &r);
  std::printf("bounded EM teacher: %s\n", r.teach.Summary().c_str());
  ExtractOptions self = em;
  self.teach.retrain = true;
  self.teach.rounds = TeachOptions::kRetrainRounds;
  const eval::EvaluationReport after = scene.Score(model, self, &r);
  const double iou_after = RoadIou(r.labels, scene.labels);
  std::printf("%s\n", r.teach.Summary().c_str());
  testing::PrintEvaluation("swapped model", before);
  testing::PrintEvaluation("swapped model, bounded EM teacher", taught);
  testing::PrintEvaluation("swapped model, self-trained", after);
  std::printf("road IoU %.3f -> %.3f\n", iou_before, iou_after);
  ASSERT_TRUE(r.teach.applied) << r.teach.warning;
  EXPECT_TRUE(r.teach.self_trained);
  EXPECT_GE(r.teach.kept_round, 1);
  ASSERT_FALSE(r.teach.rounds.empty());
  EXPECT_EQ(r.teach.rounds[0].seed_class, classify::kBackground);
  // Measured 2026-12-25: junction F1 0.000 -> 0.982 (the bounded EM
  // teacher refuses: 0.000), road IoU 0.008 -> 0.909; round 1 seeds from
  // background, the model after it is kept. Floors a little under.
  EXPECT_LT(F1(before), 0.2);
  EXPECT_GE(F1(after), 0.9);
  EXPECT_GE(iou_after, 0.85);
}

TEST(Teach, SelfTrainingUnderAColourShift) {
  const ShiftedScene scene(31);
  const classify::Model& model = testing::ModelOfSeeds101To103();
  ExtractResult r;
  const eval::EvaluationReport before = scene.Score(model, ExtractOptions{}, &r);
  ExtractOptions self;
  self.teach.enabled = true;
  self.teach.retrain = true;
  self.teach.rounds = TeachOptions::kRetrainRounds;
  const eval::EvaluationReport after = scene.Score(model, self, &r);
  std::printf("%s\n", r.teach.Summary().c_str());
  testing::PrintEvaluation("shifted scene", before);
  testing::PrintEvaluation("shifted scene, self-trained", after);
  ASSERT_TRUE(r.teach.applied) << r.teach.warning;
  // Measured 2026-12-25: junction F1 0.326 -> 0.704 (the bounded EM
  // teacher: 0.684). Floors a little under.
  EXPECT_GE(F1(after), F1(before) + 0.3);
  EXPECT_GE(F1(after), 0.64);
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
  o.retrain_samples = 10;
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
  // Measured 2026-12-25: junction F1 0.318 -> 0.889, road IoU 0.299 ->
  // 0.810. Floors a little under.
  EXPECT_GE(F1(after), F1(before) + 0.5);
  EXPECT_GE(F1(after), 0.82);
  EXPECT_GE(iou_after, iou_before + 0.45);
}

// Radiometric normalisation (classify/radiometry.h) of the same shifted
// scene to the model's training images, with and without adaptation after.
TEST(Normalise, RecoversRoadsUnderAColourShift) {
  const ShiftedScene scene(31);
  const classify::Model& model = testing::ModelOfSeeds101To103();
  ExtractResult r;
  const eval::EvaluationReport before = scene.Score(model, ExtractOptions{}, &r);
  const double iou_before = RoadIou(r.labels, scene.labels);
  ShiftedScene normalised(31);
  classify::NormaliseOptions o;
  o.mode = classify::NormaliseMode::kMatch;
  const classify::RadiometricTransform t =
      classify::NormaliseToModel(model, &normalised.image, o, "shifted scene");
  std::printf("%s\n", t.Summary().c_str());
  ASSERT_TRUE(t.applied);
  const eval::EvaluationReport after = normalised.Score(model, ExtractOptions{}, &r);
  const double iou_after = RoadIou(r.labels, scene.labels);
  classify::AdaptReport report;
  const classify::Model adapted = classify::AdaptToImage(
      model, normalised.image, normalised.gsd_m, classify::AdaptOptions{}, &report);
  const eval::EvaluationReport both = normalised.Score(adapted, ExtractOptions{}, &r);
  const double iou_both = RoadIou(r.labels, scene.labels);
  testing::PrintEvaluation("shifted scene", before);
  testing::PrintEvaluation("shifted scene, normalised", after);
  testing::PrintEvaluation("shifted scene, normalised then adapted", both);
  std::printf("road IoU %.3f -> %.3f (then adapted %.3f, %s)\n",
              iou_before,
              iou_after,
              iou_both,
              report.applied ? "applied" : report.warning.c_str());
  // Measured 2026-12-25: junction F1 0.318 -> 0.983 (then adapted 0.982),
  // road IoU 0.299 -> 0.922 (0.923). Floors a little under.
  EXPECT_GE(F1(after), 0.9);
  EXPECT_GE(iou_after, 0.85);
  EXPECT_TRUE(report.applied) << report.warning;
  EXPECT_GE(F1(both), 0.9);
  EXPECT_GE(iou_both, 0.85);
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

// Real imagery: the bundled model taught on Joplin 2011 (in its domain; the
// leave-one-region-out rows need a model trained without Joplin, which
// tools/loro.sh trains: README "Adaptation to new imagery").
TEST(Teach, BundledModelOnJoplin2011) {
  SURVEY_REQUIRE_DATA(path, "joplin/joplin_2011_utm15n.tif");
  raster::RasterReader reader(path);
  const raster::Image image = reader.ReadAll();
  const double gsd = image.georef.GsdMetres(image.colour.cols, image.colour.rows);
  ExtractOptions options;
  options.teach.enabled = true;
  NetworkExtractor extractor(classify::DefaultModel(image.layout, gsd, path), options);
  ExtractResult r;
  extractor.Extract(image, gsd, &r);
  std::printf("Joplin 2011: %s\n", r.teach.Summary().c_str());
  ASSERT_TRUE(r.teach.applied) << r.teach.warning;
  testing::TempDir dir;
  const eval::EvaluationReport e =
      testing::ScoreNetwork(r.network, image.georef, testing::JoplinRoadsPath(), dir, "taught");
  testing::PrintEvaluation("Joplin 2011, bundled model taught", e);
  // Measured 2026-12-25 (tools/loro.sh): 20/28/27, F1 0.727, completeness
  // 0.746, correctness 0.732, APLS 0.365 (untaught F1 0.754). Floors under.
  testing::ExpectFloors(e,
                        {/*f1=*/0.67, /*completeness=*/0.70, /*correctness=*/0.68, /*apls=*/0.30});
}

}  // namespace
}  // namespace survey::features
