// Radiometric normalisation (classify/radiometry.h): quantiles of valid
// pixels only, the transform's targets and safeguards, the model's record
// of its training radiometry (round trip, older models), and on a
// synthetic scene seen through a brighter or flatter sensor, the
// classification of the unshifted image recovered.
#include "survey/classify/radiometry.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "survey/classify/classifier.h"
#include "survey/classify/default_model.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/model.h"
#include "survey/sim/scene.h"
#include "survey/util/error.h"

#include "sim_support.h"
#include "test_support.h"

namespace survey::classify {
namespace {

// A 256 x 64 RGB image whose column c has red c, green c / 2 and blue 200.
raster::Image Ramp() {
  raster::Image image;
  image.layout = raster::BandLayout::kRgb;
  image.colour = cv::Mat(64, 256, CV_8UC3);
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 256; ++c) {
      image.colour.at<cv::Vec3b>(r, c) = cv::Vec3b(200, static_cast<uint8_t>(c / 2), c);
    }
  }
  image.valid = cv::Mat(64, 256, CV_8UC1, cv::Scalar(255));
  return image;
}

// A deep copy of `image` with every colour band mapped to gain x + offset.
raster::Image Affine(const raster::Image& image, double gain, double offset) {
  raster::Image out = image;
  out.colour = cv::Mat();
  image.colour.convertTo(out.colour, CV_8U, gain, offset);
  out.valid = image.valid.clone();
  return out;
}

TEST(Radiometry, QuantilesOfValidPixelsOnly) {
  raster::Image image = Ramp();
  ImageRadiometry r = MeasureRadiometry(image, "ramp");
  ASSERT_EQ(r.quantiles.size(), 3u);
  EXPECT_EQ(r.samples, 64 * 256);
  EXPECT_NEAR(r.median(0), 127.5, 0.5);  // red: uniform over 0-255
  EXPECT_NEAR(r.iqr(0), 128.0, 0.5);
  EXPECT_NEAR(r.median(1), 63.5, 0.6);   // green: 0-127
  EXPECT_NEAR(r.median(2), 200.0, 0.5);  // blue: constant
  EXPECT_LT(r.iqr(2), 1.0);
  // Nodata (the right half, painted white) is not measured.
  image.colour.colRange(128, 256).setTo(cv::Scalar(255, 255, 255));
  image.valid.colRange(128, 256).setTo(0);
  r = MeasureRadiometry(image, "half");
  EXPECT_EQ(r.samples, 64 * 128);
  EXPECT_NEAR(r.median(0), 63.5, 0.5);
}

TrainingRadiometry TrainingOf(const std::vector<raster::Image>& images) {
  TrainingRadiometry t;
  for (const auto& image : images) t.images.push_back(MeasureRadiometry(image, "training"));
  return t;
}

TEST(Radiometry, MatchUndoesAGainAndOffsetAndKeepsNodata) {
  const raster::Image original = Ramp();
  // Shifted, with 16 more columns of nodata (white) that must not count.
  raster::Image shifted = Affine(original, 0.6, 40.0);  // blue 160
  cv::hconcat(shifted.colour, cv::Mat(64, 16, CV_8UC3, cv::Scalar::all(255)), shifted.colour);
  cv::hconcat(shifted.valid, cv::Mat::zeros(64, 16, CV_8UC1), shifted.valid);
  NormaliseOptions o;
  o.mode = NormaliseMode::kMatch;
  const RadiometricTransform t = NormalisationFor(
      TrainingOf({original}), raster::BandLayout::kRgb, MeasureRadiometry(shifted, "s"), o);
  std::printf("%s\n", t.Summary().c_str());
  ASSERT_TRUE(t.applied);
  EXPECT_NEAR(t.bands[0].gain, 1.0 / 0.6, 0.03);
  EXPECT_NEAR(t.bands[1].gain, 1.0 / 0.6, 0.05);
  EXPECT_FALSE(t.bands[0].clamped);
  EXPECT_DOUBLE_EQ(t.bands[2].gain, 1.0);  // flat band: IQR under 2 levels
  raster::Image back = shifted;
  t.Apply(&back);
  // Valid pixels within 2 levels of the original (red and green), nodata
  // untouched.
  for (int c = 0; c < 256; c += 7) {
    const cv::Vec3b a = back.colour.at<cv::Vec3b>(10, c), b = original.colour.at<cv::Vec3b>(10, c);
    EXPECT_NEAR(a[2], b[2], 2) << "column " << c;
    EXPECT_NEAR(a[1], b[1], 2) << "column " << c;
  }
  EXPECT_EQ(back.colour.at<cv::Vec3b>(10, 260), cv::Vec3b(255, 255, 255));
}

TEST(Radiometry, EnvelopeLeavesImageryInsideTheTrainingRangeAlone) {
  const raster::Image a = Ramp();
  const raster::Image b = Affine(a, 0.8, 30.0), between = Affine(a, 0.9, 15.0),
                      dark = Affine(a, 0.5, 0.0);
  NormaliseOptions o;
  o.mode = NormaliseMode::kEnvelope;
  const TrainingRadiometry training = TrainingOf({a, b});
  RadiometricTransform t = NormalisationFor(
      training, raster::BandLayout::kRgb, MeasureRadiometry(between, "between"), o);
  EXPECT_FALSE(t.applied) << t.Summary();
  EXPECT_EQ(t.note, "the image is inside the model's training range");
  // Far darker than both: brought to the envelope's edge, not its middle.
  t = NormalisationFor(training, raster::BandLayout::kRgb, MeasureRadiometry(dark, "dark"), o);
  ASSERT_TRUE(t.applied);
  // Training red: medians 127.5 and 132, IQRs 128 and 102.4 (geometric
  // mean 114.5); the tolerance widens them by 11.45 levels and a factor 1.1.
  EXPECT_NEAR(t.bands[0].target_iqr, 102.4 / 1.1, 1.0);
  EXPECT_NEAR(t.bands[0].target_median, 127.5 - 11.45, 1.0);
}

TEST(Radiometry, SafeguardsClampAndReport) {
  const raster::Image a = Ramp();
  const raster::Image flat = Affine(a, 0.2, 100.0);
  NormaliseOptions o;
  o.mode = NormaliseMode::kMatch;
  o.max_shift = 10.0;
  const RadiometricTransform t =
      NormalisationFor(TrainingOf({a}), raster::BandLayout::kRgb, MeasureRadiometry(flat, "f"), o);
  ASSERT_TRUE(t.applied);
  EXPECT_NEAR(t.bands[0].gain, 2.0, 1e-9);  // 5 asked, max_gain 2
  EXPECT_TRUE(t.bands[0].clamped);
  // Green: median 112.7 -> 63.5 asked, 10 levels given.
  EXPECT_NEAR(t.bands[1].target_median - t.bands[1].median, -10.0, 1e-9);
  EXPECT_TRUE(t.bands[1].clamped);
  EXPECT_DOUBLE_EQ(t.bands[2].gain, 1.0);  // blue is flat: left alone
  // A model without recorded radiometry: identity, said so.
  const RadiometricTransform none =
      NormalisationFor(TrainingRadiometry{}, raster::BandLayout::kRgb, MeasureRadiometry(a, ""), o);
  EXPECT_FALSE(none.applied);
  EXPECT_TRUE(none.missing_radiometry);
  NormaliseOptions bad;
  bad.max_gain = 0.5;
  EXPECT_THROW(bad.Check(), OptionError);
  EXPECT_THROW(NormaliseModeFromName("histogram"), OptionError);
}

TEST(Radiometry, ModelRecordsItAndOlderModelsLoad) {
  const Model& model = testing::ModelOfSeeds101To103();
  ASSERT_EQ(model.radiometry.images.size(), 3u);  // Train() measures its images
  testing::TempDir dir;
  const std::string path = dir.Path("m.yml");
  model.Save(path);
  const Model back = Model::Load(path);
  ASSERT_EQ(back.radiometry.images.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.radiometry.images[i].source, model.radiometry.images[i].source);
    EXPECT_EQ(back.radiometry.images[i].samples, model.radiometry.images[i].samples);
    for (size_t b = 0; b < 3; ++b) {
      for (size_t k = 0; k < kRadiometryLevels.size(); ++k) {
        EXPECT_NEAR(back.radiometry.images[i].quantiles[b][k],
                    model.radiometry.images[i].quantiles[b][k],
                    1e-9);
      }
    }
  }
  // Every bundled model has it (recorded by `survey train --radiometry-of`,
  // tools/train_default_model.sh radiometry): the images each was trained
  // on, in its bands.
  EXPECT_EQ(DefaultModel(raster::BandLayout::kRgb).radiometry.images.size(), 4u);
  EXPECT_EQ(DefaultModel(raster::BandLayout::kGray, 0.5).radiometry.images.size(), 4u);
  EXPECT_EQ(DefaultModel(raster::BandLayout::kGray, 10.0).radiometry.images.size(), 4u);
  EXPECT_EQ(DefaultModel(raster::BandLayout::kRgbNir).radiometry.images.size(), 3u);
  EXPECT_EQ(DefaultModel(raster::BandLayout::kGray, 0.5).radiometry.images[0].quantiles.size(), 1u);
  EXPECT_EQ(DefaultModel(raster::BandLayout::kRgbNir).radiometry.images[0].quantiles.size(), 4u);
  // Recorded at other levels (a later version): left out, the model loads.
  std::ifstream in(path);
  const std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = yaml.find("levels:");
  ASSERT_NE(at, std::string::npos);
  std::string other = yaml;
  other.replace(other.find('[', at) + 1, 0, "0.01, ");
  EXPECT_TRUE(Model::Parse(other, "other levels").radiometry.empty());
  // Decreasing quantiles are refused.
  std::string bad = yaml;
  const size_t q = bad.find("quantiles:");
  ASSERT_NE(q, std::string::npos);
  const size_t open = bad.find('[', bad.find('[', q) + 1);
  bad.replace(open + 1, 0, "300., ");
  EXPECT_THROW(Model::Parse(bad, "bad"), InputError);
}

// A held-out synthetic suburb seen through a sensor brighter and flatter
// (gain 0.55, offsets +70/+60/+50), or stretched, clipped and colour-cast
// (gain 1.7, offsets -110/-80/-50): normalised, its classification is that of the unshifted
// image again (fails without: the shifted image's road class spreads).
struct SensorCase {
  const char* name;
  double gain;
  cv::Scalar offset;  // B, G, R
};

class NormaliseScene : public ::testing::TestWithParam<SensorCase> {};

TEST_P(NormaliseScene, RecoversTheUnshiftedClassification) {
  const SensorCase sensor = GetParam();
  const Model& model = testing::ModelOfSeeds101To103();
  sim::SceneOptions o;
  o.seed = 31;
  o.years = 1;
  const double gsd = o.gsd_m;
  const TrainingImage t = testing::TrainingImageFromEpoch(sim::GenerateScene(o).epochs[0], gsd);
  ImageClassifier classifier(model);
  cv::Mat reference, labels;
  classifier.Classify(t.image, gsd, &reference);
  raster::Image shifted = t.image;
  std::vector<cv::Mat> bgr;
  cv::split(t.image.colour, bgr);
  for (int b = 0; b < 3; ++b) bgr[b].convertTo(bgr[b], CV_8U, sensor.gain, sensor.offset[b]);
  shifted.colour = cv::Mat();
  cv::merge(bgr, shifted.colour);
  classifier.Classify(shifted, gsd, &labels);
  const double agree_before = cv::countNonZero(labels == reference) / double(reference.total());
  const double iou_before = EvaluateClassification(labels, t.labels).score(kRoad).iou;
  NormaliseOptions options;
  options.mode = NormaliseMode::kMatch;
  const RadiometricTransform applied = NormaliseToModel(model, &shifted, options);
  classifier.Classify(shifted, gsd, &labels);
  const double agree_after = cv::countNonZero(labels == reference) / double(reference.total());
  const double iou_after = EvaluateClassification(labels, t.labels).score(kRoad).iou;
  const double iou_reference = EvaluateClassification(reference, t.labels).score(kRoad).iou;
  std::printf(
      "%s: %s\n  agreement with the unshifted labels %.3f -> %.3f; road IoU %.3f -> %.3f "
      "(unshifted %.3f)\n",
      sensor.name,
      applied.Summary().c_str(),
      agree_before,
      agree_after,
      iou_before,
      iou_after,
      iou_reference);
  ASSERT_TRUE(applied.applied);
  EXPECT_GE(agree_after, 0.9);
  EXPECT_GE(agree_after, agree_before + 0.1);
  EXPECT_GE(iou_after, iou_reference - 0.05);
}

INSTANTIATE_TEST_SUITE_P(Sensors,
                         NormaliseScene,
                         ::testing::Values(SensorCase{"brighter, flatter", 0.55, {70, 60, 50}},
                                           SensorCase{"stretched, clipped", 1.7, {-110, -80, -50}}),
                         [](const ::testing::TestParamInfo<SensorCase>& param) {
                           return std::string(param.index ? "Stretched" : "Brighter");
                         });

}  // namespace
}  // namespace survey::classify
