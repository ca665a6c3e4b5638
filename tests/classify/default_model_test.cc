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

TEST(DefaultModel, LoadsAndSuitsRgb) {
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

  // Gray and RGB+NIR imagery have bundled models of their own.
  EXPECT_TRUE(HasDefaultModel(raster::BandLayout::kRgbNir));
  EXPECT_TRUE(HasDefaultModel(raster::BandLayout::kGray));
  EXPECT_THROW(LoadModelOrDefault("/nonexistent/model.yml", raster::BandLayout::kRgb), InputError);
  EXPECT_EQ(LoadModelOrDefault("", raster::BandLayout::kRgb).dims(), model.dims());
}

// One bundled model per band layout, the gray one per GSD range: each is
// of its layout, its features suit the GSDs it is picked for (Gabor
// wavelengths >= 2.5 px at the coarsest, features.h), and it is parsed once.
TEST(DefaultModel, OnePerBandLayoutAndGsd) {
  struct Case {
    raster::BandLayout layout;
    double gsd_m;
    const char* file;
  };
  const Case cases[] = {{raster::BandLayout::kRgb, 0.3, "default_rgb.yaml"},
                        {raster::BandLayout::kGray, 0.5, "default_gray.yaml"},
                        {raster::BandLayout::kGray, 1.0, "default_gray.yaml"},
                        {raster::BandLayout::kGray, 5.0, "default_gray_coarse.yaml"},
                        {raster::BandLayout::kGray, 10.0, "default_gray_coarse.yaml"},
                        {raster::BandLayout::kRgbNir, 5.0, "default_rgbn.yaml"}};
  for (const Case& c : cases) {
    const Model& m = DefaultModel(c.layout, c.gsd_m, "image");
    EXPECT_EQ(m.layout, c.layout) << c.file;
    EXPECT_EQ(m.feature_names, FeatureNames(m.features, c.layout)) << c.file;
    for (double w : m.features.gabor_wavelengths_m) EXPECT_GE(w / c.gsd_m, 2.5) << c.file;
    EXPECT_EQ(&m, &DefaultModel(c.layout, c.gsd_m)) << "parsed once";
    const std::string_view yaml = DefaultModelYaml(c.layout, c.gsd_m);
    EXPECT_NE(yaml.find(std::string("band_layout: ") + raster::BandLayoutName(c.layout)),
              std::string_view::npos)
        << c.file;
    int named = 0;
    for (const BundledModel& b : BundledModels())
      named += yaml == b.yaml && b.file == std::string(c.file);
    EXPECT_EQ(named, 1) << c.file;
  }
  EXPECT_NE(&DefaultModel(raster::BandLayout::kGray, 0.5),
            &DefaultModel(raster::BandLayout::kGray, 10.0));
  EXPECT_EQ(&DefaultModel(raster::BandLayout::kGray), &DefaultModel(raster::BandLayout::kGray, 0.5))
      << "GSD unknown: the finest";
}

// A model of another band layout: the documented mappings apply (rgbn image,
// rgb model: bands 1-3; colour image, gray model: the luma), the rest is a
// one-line error naming both layouts.
TEST(DefaultModel, BandLayoutMappingsAndErrors) {
  raster::Image rgbn;
  rgbn.layout = raster::BandLayout::kRgbNir;
  rgbn.colour = cv::Mat(4, 4, CV_8UC3, cv::Scalar(60, 90, 120));
  rgbn.nir = cv::Mat(4, 4, CV_8UC1, cv::Scalar(200));
  rgbn.valid = cv::Mat(4, 4, CV_8UC1, cv::Scalar(255));
  const Model& rgb_model = DefaultModel(raster::BandLayout::kRgb);
  raster::Image image = rgbn;
  const std::string note = rgb_model.FitImage(&image, "naip.tif");
  EXPECT_EQ(image.layout, raster::BandLayout::kRgb);
  EXPECT_NE(note.find("bands 1-3"), std::string::npos) << note;
  EXPECT_NE(note.find("naip.tif"), std::string::npos) << note;
  EXPECT_EQ(rgb_model.FitImage(&image, "naip.tif"), "") << "nothing to map";
  EXPECT_THROW(rgb_model.CheckCompatible(raster::BandLayout::kRgbNir, "naip.tif"),
               IncompatibleError)
      << "the classifier itself takes only its own layout";

  const Model& gray_model = DefaultModel(raster::BandLayout::kGray, 0.5);
  image = rgbn;
  EXPECT_NE(gray_model.FitImage(&image, "naip.tif").find("luma"), std::string::npos);
  EXPECT_EQ(image.layout, raster::BandLayout::kGray);

  // Gray imagery, RGB+NIR model: nothing to map from.
  const Model& rgbn_model = DefaultModel(raster::BandLayout::kRgbNir);
  for (const raster::BandLayout from : {raster::BandLayout::kGray, raster::BandLayout::kRgb}) {
    try {
      rgbn_model.CheckCanFit(from, "pan.tif");
      FAIL() << "no mapping to rgbn";
    } catch (const IncompatibleError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      EXPECT_NE(m.find("pan.tif"), std::string::npos) << m;
      EXPECT_NE(m.find(std::string("'") + raster::BandLayoutName(from) + "'"), std::string::npos)
          << m;
      EXPECT_NE(m.find("'rgbn'"), std::string::npos) << m;
    }
  }
  image = rgbn;
  raster::MapToLayout(&image, raster::BandLayout::kGray);
  EXPECT_THROW(rgb_model.FitImage(&image, "pan.tif"), IncompatibleError);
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
