// Real imagery: SpaceNet Las Vegas (0.3 m, EPSG:4326) with road centrelines.
// Train on the west half from the vector labels (centrelines buffered), classify
// the east half, and hold the road IoU above a measured floor.
#include <gtest/gtest.h>

#include <cstdio>

#include "survey/classify/classifier.h"
#include "survey/classify/evaluation.h"
#include "survey/classify/labels.h"
#include "survey/classify/training.h"

#include "test_support.h"

namespace survey::classify {
namespace {

// Measured 2026-12-14 (see the issue note): road P/R/IoU on the east half.
// The floor sits a few points under the measurement to absorb numeric noise.
constexpr double kRoadIouFloor = 0.80;

TEST(Vegas, TrainWestClassifyEastRoadIou) {
  SURVEY_REQUIRE_DATA(image_path, "vegas/vegas_img0_rgb.tif");
  SURVEY_REQUIRE_DATA(roads_path, "vegas/vegas_img0_roads.geojson");
  raster::RasterReader reader(image_path);
  const int w = reader.info().width, h = reader.info().height;
  const cv::Rect west(0, 0, w / 2, h), east(w / 2, 0, w - w / 2, h);

  VectorLabelOptions train_labels;
  train_labels.line_width_m = 4.0;          // well inside the carriageway
  train_labels.background_beyond_m = 12.0;  // from the buffer: past the arterial's edge
  TrainingImage ti;
  ti.image = reader.Read(west);
  ti.gsd_m = ti.image.gsd_m;
  // 2.7e-6 degree pixels at 36.2 N: 0.24 m east-west x 0.30 m north-south.
  ASSERT_NEAR(ti.gsd_m, 0.27, 0.01);
  ti.labels = RasterizeVectorLabels(
      roads_path, ti.image.georef, ti.image.colour.size(), ti.gsd_m, train_labels);
  ti.source = "vegas west";
  Model model = Train({ti}, TrainOptions{});

  raster::Image test = reader.Read(east);
  ImageClassifier classifier(model);
  cv::Mat labels;
  classifier.Classify(test, test.gsd_m, &labels);
  // Truth: road within 3 m of a centreline (a 6 m carriageway), background
  // farther than 12 m from that buffer, the band between unscored (wide roads
  // and parking aprons are asphalt there, but SpaceNet gives no widths).
  VectorLabelOptions truth_labels;
  truth_labels.line_width_m = 6.0;
  truth_labels.background_beyond_m = 12.0;
  cv::Mat truth =
      RasterizeVectorLabels(roads_path, test.georef, test.colour.size(), test.gsd_m, truth_labels);
  ClassificationReport report = EvaluateClassification(labels, truth);
  const ClassScore& road = report.score(kRoad);
  std::printf("vegas east half: road precision %.3f recall %.3f IoU %.3f (%lld truth px)\n",
              road.precision,
              road.recall,
              road.iou,
              static_cast<long long>(road.tp + road.fn));
  EXPECT_GT(road.iou, kRoadIouFloor);

  // For the record only: every pixel scored, all outside the 6 m buffer
  // counted as background (penalises every wide road and parking lot).
  truth_labels.background_beyond_m = 0.01;
  cv::Mat strict =
      RasterizeVectorLabels(roads_path, test.georef, test.colour.size(), test.gsd_m, truth_labels);
  const ClassScore strict_road = EvaluateClassification(labels, strict).score(kRoad);
  std::printf("vegas east half, strict truth: road precision %.3f recall %.3f IoU %.3f\n",
              strict_road.precision,
              strict_road.recall,
              strict_road.iou);
}

}  // namespace
}  // namespace survey::classify
