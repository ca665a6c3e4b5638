// The bundled default model: it loads, suits RGB and only RGB, and on real
// imagery it was not trained on it keeps the road accuracy measured when it
// was made (libsurvey/models/labels/README.md; tools/train_default_model.sh
// prints the same figures).
#include "survey/classify/default_model.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "survey/classify/classifier.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/labels.h"
#include "survey/util/error.h"

#include "test_support.h"

namespace survey::classify {
namespace {

const std::string kLabelsDir = std::string(SURVEY_SOURCE_DIR) + "/libsurvey/models/labels/";

TEST(DefaultModel, LoadsAndSuitsRgbOnly) {
  ASSERT_TRUE(HasDefaultModel(raster::BandLayout::kRgb));
  const Model& model = DefaultModel(raster::BandLayout::kRgb);
  EXPECT_EQ(model.layout, raster::BandLayout::kRgb);
  EXPECT_NO_THROW(model.CheckCompatible(raster::BandLayout::kRgb, "rgb"));
  EXPECT_EQ(model.feature_names, FeatureNames(model.features, raster::BandLayout::kRgb));
  // Road, greenery and background are three-Gaussian mixtures; water (learned
  // from swimming pools only) has too few samples for more than one.
  for (ClassCode c : kClasses) EXPECT_GE(model.ComponentCount(c), 1) << ClassName(c);
  EXPECT_EQ(model.ComponentCount(kRoad), 3);
  EXPECT_EQ(model.ComponentCount(kWater), 1);
  EXPECT_EQ(model.classes.size(), 10u);
  EXPECT_NE(model.Find(kRoad), nullptr);
  EXPECT_EQ(&model, &DefaultModel(raster::BandLayout::kRgb)) << "parsed once";
  // Its features are in metres; the Gabor bank needs >= 2.5 px per wavelength
  // (features.h), so at the coarsest GSD it is meant for, 1 m:
  constexpr double kCoarsestGsdM = 1.0;
  for (double w : model.features.gabor_wavelengths_m) EXPECT_GE(w / kCoarsestGsdM, 2.5);

  EXPECT_FALSE(HasDefaultModel(raster::BandLayout::kRgbNir));
  EXPECT_FALSE(HasDefaultModel(raster::BandLayout::kGray));
  try {
    DefaultModel(raster::BandLayout::kRgbNir, "naip.tif");
    FAIL() << "no RGB+NIR default";
  } catch (const IncompatibleError& e) {
    EXPECT_NE(std::string(e.what()).find("naip.tif"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--model"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DefaultModel(raster::BandLayout::kGray), IncompatibleError);
  EXPECT_THROW(LoadModelOrDefault("/nonexistent/model.yml", raster::BandLayout::kRgb), InputError);
  EXPECT_EQ(LoadModelOrDefault("", raster::BandLayout::kRgb).dims(), model.dims());
}

// Road precision, recall and IoU of the default model in a window of an
// image, against road centrelines buffered to their width_m (or
// line_width_m) with background farther than background_beyond_m from them
// (the band between is unscored, as in vegas_test.cc).
ClassScore ScoreRoads(const std::string& image_path,
                      const cv::Rect& window,
                      const std::string& truth_path,
                      double line_width_m,
                      double background_beyond_m) {
  raster::RasterReader reader(image_path);
  raster::Image image = reader.Read(window);
  ImageClassifier classifier(DefaultModel(image.layout));
  cv::Mat labels;
  classifier.Classify(image, image.gsd_m, &labels);
  VectorLabelOptions truth_options;
  truth_options.line_width_m = line_width_m;
  truth_options.background_beyond_m = background_beyond_m;
  const cv::Mat truth = RasterizeVectorLabels(
      truth_path, image.georef, image.colour.size(), image.gsd_m, truth_options);
  const ClassScore road = EvaluateClassification(labels, truth).score(kRoad);
  std::printf("%s window %d,%d,%d,%d: road precision %.3f recall %.3f IoU %.3f (%lld truth px)\n",
              image_path.c_str(),
              window.x,
              window.y,
              window.width,
              window.height,
              road.precision,
              road.recall,
              road.iou,
              static_cast<long long>(road.tp + road.fn));
  return road;
}

// Measured 2026-12-14 when the model was made (README of the labels): the
// floors sit a few points under, to absorb numeric noise, not regressions.
// Joplin: the same window of each mosaic, east of the training areas' columns
// (the 2009 labels cover columns 0-999, the 2011 ones 2040-3081), truth 4 m
// wide along its three streets, background from 12 m off their centres.
TEST(DefaultModel, HeldOutJoplinRoads) {
  struct Case {
    const char* image;
    const char* truth;
    double min_iou, min_precision, min_recall;
  };
  // Three-Gaussian mixtures per class: 2009 measured P 0.380 R 0.873 IoU
  // 0.360 (dark and brown roofs and driveways are the false roads), 2011
  // P 0.651 R 0.913 IoU 0.613. One Gaussian per class (the paper's model) had
  // P 0.434 R 0.741 IoU 0.377 and P 0.845 R 0.742 IoU 0.653: the mixture
  // trades pixel precision for recall on the concrete streets, which the
  // road filter can afford and the network needs (labels README).
  const Case cases[] = {
      {"joplin/joplin_2009_utm15n.tif", "holdout_joplin_2009_middle.geojson", 0.33, 0.35, 0.83},
      {"joplin/joplin_2011_utm15n.tif", "holdout_joplin_2011_middle.geojson", 0.58, 0.62, 0.87},
  };
  for (const Case& c : cases) {
    SURVEY_REQUIRE_DATA(image, c.image);
    const ClassScore road =
        ScoreRoads(image, cv::Rect(1000, 0, 420, 520), kLabelsDir + c.truth, 4.0, 10.0);
    EXPECT_GT(road.iou, c.min_iou) << c.image;
    EXPECT_GT(road.precision, c.min_precision) << c.image;
    EXPECT_GT(road.recall, c.min_recall) << c.image;
  }
}

// Vegas east half, the protocol of vegas_test.cc (the model saw only the west
// half): SpaceNet centrelines buffered to 6 m, background beyond 12 m.
TEST(DefaultModel, HeldOutVegasEastRoads) {
  SURVEY_REQUIRE_DATA(image, "vegas/vegas_img0_rgb.tif");
  SURVEY_REQUIRE_DATA(roads, "vegas/vegas_img0_roads.geojson");
  raster::RasterReader reader(image);
  const int w = reader.info().width, h = reader.info().height;
  // Measured P 0.907 R 0.920 IoU 0.840 (one Gaussian per class: 0.911, 0.945,
  // 0.865).
  const ClassScore road = ScoreRoads(image, cv::Rect(w / 2, 0, w - w / 2, h), roads, 6.0, 12.0);
  EXPECT_GT(road.iou, 0.82);
}

}  // namespace
}  // namespace survey::classify
