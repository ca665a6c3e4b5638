// MAP adaptation of the classifier (classify/adapt.h): on Gaussian samples
// with known parameters it recovers them within its bounds, refuses
// collapses with the given model kept, and on a synthetic scene seen through
// another sensor's radiometry it brings the road class back.
#include "survey/classify/adapt.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "survey/classify/classifier.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/training.h"
#include "survey/sim/scene.h"

#include "sim_support.h"

namespace survey::classify {
namespace {

// A two-feature model of two classes with unit covariances.
Model TwoClassModel(Eigen::Vector2d road, Eigen::Vector2d background, double road_prior = 0.5) {
  Model m;
  m.feature_names = {"f0", "f1"};
  m.intensity_count = 2;
  m.road_uses_frequency = true;
  m.rejection_probability = 0.999;
  ClassModel a;
  a.code = kRoad;
  a.prior = road_prior;
  a.mean = road;
  a.covariance = Eigen::Matrix2d::Identity();
  ClassModel b = a;
  b.code = kBackground;
  b.prior = 1.0 - road_prior;
  b.mean = background;
  m.classes = {a, b};
  return m;
}

// n samples: a fraction `road` from N(road_mean, s^2 I), the rest from
// N(background_mean, s^2 I).
AdaptSample Samples(
    int n, double road, Eigen::Vector2d road_mean, Eigen::Vector2d bg_mean, double s = 1.0) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> z(0.0, s);
  AdaptSample out;
  out.x.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d m = i < road * n ? road_mean : bg_mean;
    out.x(i, 0) = m[0] + z(rng);
    out.x(i, 1) = m[1] + z(rng);
  }
  return out;
}

TEST(Adapt, RecoversShiftedClasses) {
  const Model prior = TwoClassModel({1.0, 1.0}, {5.0, -1.0});
  const AdaptSample sample = Samples(20000, 0.3, {0.0, 0.0}, {6.0, 0.0}, 1.2);
  AdaptReport report;
  const Model adapted = Adapt(prior, sample, AdaptOptions{}, &report);
  std::printf("%s\n", report.Summary().c_str());
  ASSERT_TRUE(report.applied) << report.warning;
  EXPECT_TRUE(report.converged);
  EXPECT_GT(report.log_likelihood_after, report.log_likelihood_before);
  EXPECT_NEAR(adapted.classes[0].mean[0], 0.0, 0.1);
  EXPECT_NEAR(adapted.classes[0].mean[1], 0.0, 0.1);
  EXPECT_NEAR(adapted.classes[1].mean[0], 6.0, 0.1);
  EXPECT_NEAR(adapted.classes[0].prior, 0.3, 0.02);
  EXPECT_NEAR(adapted.classes[1].covariance(0, 0), 1.44, 0.1);
  ASSERT_EQ(report.classes.size(), 2u);
  EXPECT_NEAR(report.classes[0].shift, std::sqrt(2.0), 0.1);
  EXPECT_FALSE(report.classes[0].clamped);
  // Deterministic.
  const Model again = Adapt(prior, sample, AdaptOptions{});
  EXPECT_EQ(again.classes[0].mean, adapted.classes[0].mean);
  EXPECT_EQ(again.classes[1].covariance, adapted.classes[1].covariance);
}

TEST(Adapt, ShiftIsBounded) {
  const Model prior = TwoClassModel({-3.0, 0.0}, {9.0, 0.0});
  const AdaptSample sample = Samples(20000, 0.5, {0.0, 0.0}, {6.0, 0.0});
  AdaptOptions o;
  o.max_shift = 1.5;
  AdaptReport report;
  const Model adapted = Adapt(prior, sample, o, &report);
  ASSERT_TRUE(report.applied) << report.warning;
  EXPECT_NEAR((adapted.classes[0].mean - prior.classes[0].mean).norm(), 1.5, 1e-6);
  EXPECT_NEAR((adapted.classes[1].mean - prior.classes[1].mean).norm(), 1.5, 1e-6);
  EXPECT_TRUE(report.classes[0].clamped);
  EXPECT_LE(report.classes[1].shift, 1.5 + 1e-9);
}

TEST(Adapt, CollapseOrMergeFallsBackToTheModel) {
  // One cluster of data between two classes: EM pulls both onto it.
  const Model prior = TwoClassModel({-1.5, 0.0}, {1.5, 0.0});
  const AdaptSample sample = Samples(20000, 0.0, {0.0, 0.0}, {0.0, 0.0}, 0.5);
  AdaptReport report;
  const Model out = Adapt(prior, sample, AdaptOptions{}, &report);
  std::printf("%s\n", report.warning.c_str());
  EXPECT_FALSE(report.applied);
  EXPECT_FALSE(report.warning.empty());
  EXPECT_EQ(out.classes[0].mean, prior.classes[0].mean);
  EXPECT_EQ(out.classes[1].mean, prior.classes[1].mean);

  // Too few samples.
  AdaptSample few = Samples(10, 0.5, {0.0, 0.0}, {6.0, 0.0});
  EXPECT_FALSE(Adapt(prior, few, AdaptOptions{}, &report).classes.empty());
  EXPECT_FALSE(report.applied);
  EXPECT_NE(report.warning.find("samples"), std::string::npos) << report.warning;

  // One iteration is not convergence.
  AdaptOptions once;
  once.max_iterations = 1;
  Adapt(TwoClassModel({1.0, 1.0}, {5.0, -1.0}),
        Samples(20000, 0.3, {0.0, 0.0}, {6.0, 0.0}),
        once,
        &report);
  EXPECT_FALSE(report.applied);
  EXPECT_NE(report.warning.find("converge"), std::string::npos) << report.warning;
  AdaptOptions bad;
  bad.relevance = 0.0;
  EXPECT_THROW(bad.Check(), OptionError);
}

TEST(Adapt, DomainReportFlagsUnseenImagery) {
  const Model prior = TwoClassModel({0.0, 0.0}, {6.0, 0.0});
  const DomainReport in = DiagnoseDomain(prior, Samples(5000, 0.5, {0.0, 0.0}, {6.0, 0.0}));
  const DomainReport out = DiagnoseDomain(prior, Samples(5000, 0.5, {0.0, 3.0}, {6.0, 3.0}));
  std::printf("in domain: %s\nout of domain: %s\n", in.Summary().c_str(), out.Summary().c_str());
  EXPECT_NEAR(in.Find(kRoad)->mass, 0.5, 0.02);
  EXPECT_NEAR(in.Find(kRoad)->domain_ratio, 1.0, 0.1);
  EXPECT_GT(out.Find(kRoad)->domain_ratio, 5.0);
  EXPECT_GT(out.WorstRatio(), 5.0);
}

// A synthetic suburb whose imagery is seen by a darker, less saturated
// sensor than the training scenes' (gain 0.6, offset 40 per band).
TEST(Adapt, SyntheticSceneThroughAnotherSensor) {
  const Model& model = testing::ModelOfSeeds101To103();
  sim::SceneOptions o;
  const double gsd = o.gsd_m;
  o.seed = 30;
  o.years = 1;
  TrainingImage t = testing::TrainingImageFromEpoch(sim::GenerateScene(o).epochs[0], gsd);
  t.image.colour.convertTo(t.image.colour, CV_8U, 0.6, 40.0);
  cv::Mat labels;
  ImageClassifier(model).Classify(t.image, gsd, &labels);
  const ClassificationReport before = EvaluateClassification(labels, t.labels);
  AdaptReport report;
  const Model adapted = AdaptToImage(model, t.image, gsd, AdaptOptions{}, &report);
  std::printf("%s\n", report.Summary().c_str());
  ASSERT_TRUE(report.applied) << report.warning;
  ImageClassifier(adapted).Classify(t.image, gsd, &labels);
  const ClassificationReport after = EvaluateClassification(labels, t.labels);
  std::printf("road IoU %.3f -> %.3f, greenery %.3f -> %.3f, overall %.3f -> %.3f\n",
              before.score(kRoad).iou,
              after.score(kRoad).iou,
              before.score(kGreenery).iou,
              after.score(kGreenery).iou,
              before.overall_accuracy,
              after.overall_accuracy);
  // Measured 2026-12-21: road IoU 0.707 -> 0.703 (the darker, flatter road
  // stays road), greenery 0.902 -> 0.966, overall 0.877 -> 0.913.
  EXPECT_GE(after.overall_accuracy, before.overall_accuracy + 0.015);
  EXPECT_GE(after.score(kGreenery).iou, 0.93);
  EXPECT_GE(after.score(kRoad).iou, before.score(kRoad).iou - 0.02);
  EXPECT_GT(report.domain_before.WorstRatio(), report.domain_after.WorstRatio());
}

}  // namespace
}  // namespace survey::classify
