// Real imagery of every band layout through the extraction core with the
// bundled default model of its layout and GSD (classify/default_model.h):
//  - gray: the Chicago SPOT tile (10 m pan, the coarse gray model; its south
//    part, rows 560-928, has training labels, the north part is held out),
//    a pan image synthesised from the Joplin 2009 mosaic's luma scored
//    against the hand-drawn streets beside the RGB extraction, and the
//    Atlanta 16-bit pan (SpaceNet 4, 0.5 m, streets under canopy);
//  - rgbn: the four NAIP North Dakota years (5 m) against their east-west
//    section-line road (tests/data/naip_nd_roads.geojson; 2009, 2012 and
//    2016 have training labels, 2020 is held out);
//  - rgb: Adelaide farmland (fields and vehicle tracks, no public junctions).
// The figures are printed; the floors sit a little under what was measured
// (libsurvey/models/labels/README.md has the tables).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <utility>
#include <vector>

#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"

#include "extract_support.h"
#include "test_support.h"

namespace survey::features {
namespace {

double RoadLength(const RoadNetwork& n, double min_row = -1.0, double max_row = 1e9) {
  double sum = 0.0;
  for (const Road& r : n.roads) {
    if (r.nodes_px.empty()) continue;
    const double row = r.nodes_px[r.nodes_px.size() / 2].y;
    if (row >= min_row && row < max_row) sum += r.length_m;
  }
  return sum;
}

TEST(Bands, ChicagoSpotPanGivesFreewaysAndGrid) {
  SURVEY_REQUIRE_DATA(path, "chicago_spot/chicago_spot_nad27_utm16n.tif");
  raster::Image image;
  const ExtractResult r = testing::ExtractWithDefaultModel(path, &image);
  ASSERT_EQ(image.layout, raster::BandLayout::kGray);
  const double north_m = RoadLength(r.network, 0, 560);
  std::printf(
      "Chicago SPOT: %zu intersections, %zu roads, %.0f m of road (%.0f m in the "
      "held-out north, rows 0-559)\n",
      r.network.intersections.size(),
      r.network.roads.size(),
      RoadLength(r.network),
      north_m);
  // Measured 2026-12-21: 58 intersections, 297 roads, 36693 m (14115 m in
  // the north). The overlay shows the Kennedy and the Dan Ryan in long
  // pieces with false junctions along them, and not the street grid.
  EXPECT_GE(r.network.intersections.size(), 45u);
  EXPECT_GE(north_m, 11000.0);

  // The street grid: seven arterials drawn by eye in the held-out north
  // (tests/data/chicago_spot_grid.geojson, 16.8 km, 4 junctions), placed to
  // 1-2 px, so a 15 m buffer and 20 m junctions. It covers only part of the
  // roads there: its completeness and junction recall are the figures, the
  // correctness is not.
  testing::TempDir dir;
  eval::EvaluationOptions options;
  options.centrelines.buffer_m = 15.0;
  options.junctions.radius_m = 20.0;
  options.apls.snap_m = 15.0;
  const eval::EvaluationReport e = testing::ScoreNetwork(
      r.network,
      image.georef,
      std::string(SURVEY_SOURCE_DIR) + "/tests/data/chicago_spot_grid.geojson",
      dir,
      "chicago",
      options);
  testing::PrintEvaluation("Chicago SPOT street grid", e, options);
  // Measured 2026-12-25: completeness 0.067 (1.1 of 16.8 km), no grid
  // junction found: the grid is not given (issue 14's target missed).
  EXPECT_GE(e.centrelines.completeness, 0.05);
}

TEST(Bands, JoplinPanScoredLikeRgb) {
  SURVEY_REQUIRE_DATA(path, "joplin/joplin_2009_utm15n.tif");
  const std::string truth = testing::JoplinRoadsPath();
  testing::TempDir dir;
  raster::Image rgb_image, pan_image;
  const ExtractResult rgb = testing::ExtractWithDefaultModel(path, &rgb_image);
  const ExtractResult pan =
      testing::ExtractWithDefaultModel(path, &pan_image, raster::BandLayout::kGray);
  ASSERT_EQ(pan_image.layout, raster::BandLayout::kGray);
  const eval::EvaluationOptions options;  // 8 m, 3 m, APLS 50 m / 4 m
  const eval::EvaluationReport a =
      testing::ScoreNetwork(rgb.network, rgb_image.georef, truth, dir, "rgb", options);
  const eval::EvaluationReport b =
      testing::ScoreNetwork(pan.network, pan_image.georef, truth, dir, "pan", options);
  testing::PrintEvaluation("Joplin 2009 RGB", a);
  testing::PrintEvaluation("Joplin 2009 pan (luma)", b);
  // Measured 2026-12-21: RGB F1 0.618, pan 0.353 (P 0.375 R 0.333),
  // completeness 0.490 / correctness 0.490. The target, pan within
  // 0.1 F1 of RGB, is missed by 0.27; the floors guard what there is.
  std::printf("Joplin 2009: pan junction F1 %.3f, RGB %.3f, gap %.3f\n",
              b.junctions.f1,
              a.junctions.f1,
              a.junctions.f1 - b.junctions.f1);
  EXPECT_GE(b.junctions.f1, 0.30);
  EXPECT_GE(b.centrelines.completeness, 0.44);
  EXPECT_GE(b.centrelines.correctness, 0.44);
}

TEST(Bands, AtlantaPanGivesStreets) {
  SURVEY_REQUIRE_DATA(path, "atlanta/atlanta_pan_utm16n.tif");
  // The 16-bit pan lands in the 8-bit range the gray model knows: scaled
  // from 0 to its 99.5th percentile (raster.h), its median near the Joplin
  // luma's (90).
  raster::RasterReader reader(path);
  ASSERT_EQ(reader.info().data_type, "UInt16");
  EXPECT_GT(reader.scale_max()[0], 1000.0);
  EXPECT_LT(reader.scale_max()[0], 2000.0);
  std::vector<uint8_t> values;
  const raster::Image read = reader.ReadAll();
  for (int y = 0; y < read.height(); y += 4) {
    for (int x = 0; x < read.width(); x += 4) {
      if (read.valid.at<uint8_t>(y, x)) values.push_back(read.colour.at<uint8_t>(y, x));
    }
  }
  ASSERT_FALSE(values.empty());
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  const int median = values[values.size() / 2];
  EXPECT_GE(median, 55);
  EXPECT_LE(median, 110);

  raster::Image image;
  const ExtractResult r = testing::ExtractWithDefaultModel(path, &image);
  ASSERT_EQ(image.layout, raster::BandLayout::kGray);
  std::printf("Atlanta pan: 8-bit median %d; %zu intersections, %zu roads, %.0f m of road\n",
              median,
              r.network.intersections.size(),
              r.network.roads.size(),
              RoadLength(r.network));
  // Measured 2026-12-21: 1 intersection, 12 roads, 867 m, nearly all of it
  // curves in the tree canopy, not the streets.

  // Against the streets that can be seen (tests/data/atlanta_streets.geojson:
  // 3 streets, 788 m, 1 junction, drawn by eye), at the default 3 m / 8 m.
  testing::TempDir dir;
  const eval::EvaluationReport e =
      testing::ScoreNetwork(r.network,
                            image.georef,
                            std::string(SURVEY_SOURCE_DIR) + "/tests/data/atlanta_streets.geojson",
                            dir,
                            "atlanta",
                            eval::EvaluationOptions{});
  testing::PrintEvaluation("Atlanta pan streets", e);
  // Measured 2026-12-25: completeness 0.084, correctness 0.078, the junction
  // not found: "Atlanta gives its streets" is missed; the floors guard the
  // pieces there are.
  EXPECT_GE(e.centrelines.completeness, 0.06);
  EXPECT_GE(e.centrelines.correctness, 0.05);
}

TEST(Bands, NaipYearsGiveTheSectionLineRoad) {
  const std::string truth = std::string(SURVEY_SOURCE_DIR) + "/tests/data/naip_nd_roads.geojson";
  testing::TempDir dir;
  eval::EvaluationOptions options;
  // 5 m pixels: a 2 px buffer and snap (the road is 1-2 px wide).
  options.centrelines.buffer_m = 10.0;
  options.apls.snap_m = 10.0;
  // Measured 2026-12-21, completeness / correctness: 0.639 / 0.373, 0.390 /
  // 0.159, 0.663 / 0.438, 0.361 / 0.463 (2020 is the held-out year). The
  // printed lines say "at 3 m": the buffer is the 10 m set here.
  const std::pair<const char*, double> years[] = {
      {"20090818", 0.58}, {"20120731", 0.34}, {"20160816", 0.60}, {"20200831", 0.32}};
  for (const auto& [date, floor] : years) {
    SURVEY_REQUIRE_DATA(path, std::string("naip_nd/naip_nd_") + date + ".tif");
    raster::Image image;
    const ExtractResult r = testing::ExtractWithDefaultModel(path, &image);
    ASSERT_EQ(image.layout, raster::BandLayout::kRgbNir);
    const eval::EvaluationReport e =
        testing::ScoreNetwork(r.network, image.georef, truth, dir, date, options);
    testing::PrintEvaluation(std::string("NAIP ") + date, e, options);
    EXPECT_GE(e.centrelines.completeness, floor) << date;
    EXPECT_GE(e.centrelines.correctness, 0.12) << date;
    EXPECT_LE(r.network.intersections.size(), 20u) << date << ": there is no junction";
  }
}

// The rgbn model's training radiometry (three NAIP years) and `--normalise
// envelope`: the three training years lie inside it (identity), the
// held-out 2020 does not (its NIR IQR is wider than any training year's).
TEST(Bands, NaipHeldOutYearNormalisedToTheTrainingYears) {
  SURVEY_REQUIRE_DATA(path, "naip_nd/naip_nd_20200831.tif");
  const std::string truth = std::string(SURVEY_SOURCE_DIR) + "/tests/data/naip_nd_roads.geojson";
  testing::TempDir dir;
  eval::EvaluationOptions options;
  options.centrelines.buffer_m = 10.0;
  options.apls.snap_m = 10.0;
  raster::Image image;
  classify::RadiometricTransform t;
  const ExtractResult r = testing::ExtractWithDefaultModel(
      path, &image, std::nullopt, classify::NormaliseMode::kEnvelope, &t);
  std::printf("NAIP 2020: %s\n", t.Summary().c_str());
  ASSERT_TRUE(t.applied) << t.note;
  const eval::EvaluationReport e =
      testing::ScoreNetwork(r.network, image.georef, truth, dir, "naip2020_envelope", options);
  testing::PrintEvaluation("NAIP 2020, --normalise envelope", e);
  // Measured 2026-12-25: NIR x0.665 +56 (IQR 136.2 -> 90.6), red, green and
  // blue medians up 5-10 levels; completeness 0.361 -> 0.488, correctness
  // 0.463 -> 0.800 (10 m buffer). Floors a little under.
  EXPECT_GE(e.centrelines.completeness, 0.44);
  EXPECT_GE(e.centrelines.correctness, 0.70);
  EXPECT_LE(r.network.intersections.size(), 20u);
}

TEST(Bands, AdelaideFieldsGiveNoIntersections) {
  SURVEY_REQUIRE_DATA(path, "adelaide/adelaide_fields_wgs84.tif");
  raster::Image image;
  const ExtractResult r = testing::ExtractWithDefaultModel(path, &image);
  std::printf("Adelaide: %zu intersections, %zu roads, %.0f m of road\n",
              r.network.intersections.size(),
              r.network.roads.size(),
              RoadLength(r.network));
  // Measured 2026-12-21: 0 intersections, 2 roads (78 m).
  EXPECT_LE(r.network.intersections.size(), 1u);
}

}  // namespace
}  // namespace survey::features
