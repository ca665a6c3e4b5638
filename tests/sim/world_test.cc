// The flight world: the suburb with a lake and a forest carved out, and
// truth that agrees with the carving.
#include "survey/sim/world.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "survey/util/error.h"

namespace survey::sim {
namespace {

const FlightWorld& SmallWorld() {
  static const FlightWorld world = [] {
    SceneOptions o = FlightWorldOptions();
    o.width_m = 1500.0;
    o.height_m = 1000.0;
    o.gsd_m = 1.0;
    return GenerateFlightWorld(o);
  }();
  return world;
}

bool Inside(const cv::Point2d& p, const std::vector<cv::Point2d>& outline) {
  std::vector<cv::Point2f> contour(outline.begin(), outline.end());
  return cv::pointPolygonTest(contour, cv::Point2f(p), false) >= 0;
}

TEST(FlightWorld, NoRoadsInTheLakeOrTheForest) {
  const FlightWorld& w = SmallWorld();
  ASSERT_EQ(w.scene.epochs.size(), 2u);
  for (const Epoch& e : w.scene.epochs) {
    EXPECT_GT(e.junctions.size(), 20u);
    for (const TruthJunction& j : e.junctions) {
      EXPECT_FALSE(Inside({j.x_m, j.y_m}, w.lake_m)) << e.name << " junction " << j.id;
      EXPECT_FALSE(Inside({j.x_m, j.y_m}, w.forest_m)) << e.name << " junction " << j.id;
    }
    for (const TruthRoad& r : e.roads) {
      for (const cv::Point2d& p : r.centreline_m) {
        EXPECT_FALSE(Inside(p, w.lake_m)) << e.name << " road " << r.id;
        EXPECT_FALSE(Inside(p, w.forest_m)) << e.name << " road " << r.id;
      }
    }
  }
}

TEST(FlightWorld, LakeIsWaterAndForestGreenery) {
  const FlightWorld& w = SmallWorld();
  const Epoch& e = w.scene.epochs[1];
  // Label shares inside each outline (1 m pixels; the misregistration of
  // year 2 moves the content by under 1.5 m).
  auto share = [&](const std::vector<cv::Point2d>& outline, uint8_t label) {
    int n = 0, hit = 0;
    for (int y = 0; y < e.labels.rows; y += 3) {
      for (int x = 0; x < e.labels.cols; x += 3) {
        double mx = 0, my = 0;
        e.georef.map_from_pixel.MapFromPixel(x + 0.5, y + 0.5, &mx, &my);
        if (!Inside({mx - e.shift_x_m, my - e.shift_y_m}, outline)) continue;
        ++n;
        hit += e.labels.at<uint8_t>(y, x) == label;
      }
    }
    return n ? static_cast<double>(hit) / n : 0.0;
  };
  EXPECT_GT(share(w.lake_m, kTruthWater) + share(w.lake_m, kTruthGlare), 0.97);
  EXPECT_GT(share(w.forest_m, kTruthGreenery), 0.99);
  // The lake is about 0.28 of the width across: crossed for over 8 s at 50 m/s
  // even in this small world.
  double x0 = 1e300, x1 = -1e300;
  for (const auto& p : w.lake_m) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
  EXPECT_GT(x1 - x0, 0.24 * 1500.0);
}

TEST(FlightWorld, RejectsASmallScene) {
  SceneOptions o = FlightWorldOptions();
  o.width_m = 1000.0;
  EXPECT_THROW(GenerateFlightWorld(o), OptionError);
}

}  // namespace
}  // namespace survey::sim
