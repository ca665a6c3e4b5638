// Real imagery: SpaceNet Las Vegas (0.3 m, EPSG:4326), a 6-lane divided
// arterial along a strip mall whose parking lot covers most of the frame.
// The default model classifies the arterial, the lot and the mall's drives as
// one asphalt region; the filter cuts the lot and keeps the straight road
// strips inside it (roads/blob_split.h). Scored with the eval library
// (junctions at 8 m, centrelines at 3 m, APLS) against two truths:
//  - all 38 SpaceNet centrelines. SpaceNet counts parking aisles as roads
//    (road_type 6, "unclassified": 36 of the 38 lines, 3850 of 4464 m, all
//    the aisles and drives of the lot) and the filter rejects lots on
//    purpose, as the paper does, so most of this truth is out of reach;
//  - the arterial alone (road_type != 6: its two carriageways, 628 m).
// Nothing in the filter or in blob_split.h was tuned on this image beyond
// what its header says (the strip rule's thresholds were chosen looking at
// this scene's profiles and checked on the synthetic scenes and Joplin).
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"

#include "extract_support.h"
#include "test_support.h"

namespace survey::features {
namespace {

// The truth's lines that are not road_type 6, written to `out`.
void WriteArterialTruth(const std::string& truth, const std::string& out) {
  GDALAllRegister();
  GDALDatasetH in = GDALOpenEx(truth.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
  ASSERT_NE(in, nullptr);
  const char* argv[] = {"-f", "GeoJSON", "-where", "road_type <> '6'", nullptr};
  GDALVectorTranslateOptions* options =
      GDALVectorTranslateOptionsNew(const_cast<char**>(argv), nullptr);
  int error = 0;
  GDALDatasetH written = GDALVectorTranslate(out.c_str(), nullptr, 1, &in, options, &error);
  GDALVectorTranslateOptionsFree(options);
  ASSERT_NE(written, nullptr);
  GDALClose(written);
  GDALClose(in);
}

TEST(Vegas, ExtractedNetworkAgainstSpaceNetCentrelines) {
  SURVEY_REQUIRE_DATA(image_path, "vegas/vegas_img0_rgb.tif");
  SURVEY_REQUIRE_DATA(truth_path, "vegas/vegas_img0_roads.geojson");
  raster::Image image;
  const ExtractResult r = testing::ExtractWithDefaultModel(image_path, &image);

  testing::TempDir dir;
  const std::string arterial = dir.Path("vegas_arterial.geojson");
  WriteArterialTruth(truth_path, arterial);

  // 8 m, 3 m, APLS 50 m / 4 m
  const eval::EvaluationReport all =
      testing::ScoreNetwork(r.network, image.georef, truth_path, dir, "vegas_features");
  const eval::EvaluationReport art =
      testing::ScoreNetwork(r.network, image.georef, arterial, dir, "vegas_features");
  testing::PrintEvaluation("vegas, all 38 SpaceNet lines", all);
  testing::PrintEvaluation("vegas, arterial only", art);
  ASSERT_EQ(all.truth_lines, 38);
  ASSERT_EQ(art.truth_lines, 2);

  // Measured 2026-12-15 with the bundled three-Gaussian model (see the
  // road-network issue's note): all lines: 18 junctions extracted, 4 of 53
  // matched (P 0.222 R 0.075 F1 0.113), completeness 0.133 correctness 0.488
  // quality 0.115, APLS 0.028; arterial: completeness 0.450 correctness 0.249
  // quality 0.193, APLS 0.184. (With the one-Gaussian model the strip rule
  // was written against: all 0.165 / 0.609 / 0.163, APLS 0.054; arterial
  // 0.407 / 0.246 / 0.193, APLS 0.042.) Before the strip rule the frame gave
  // nothing (the whole asphalt region was cut as a lot). Floors a little
  // under the measurement. Low, and for known reasons: the lot's aisles are
  // rejected on purpose (the classifier does not see the stall lines, and the
  // bays between planted islands are 36 m wide and under 4 times as long);
  // the arterial's carriageways are split only where its raised median
  // shows, so along the painted turn lane in the west one centreline runs
  // 5-8 m from both SpaceNet lines, and the median's openings add rungs and
  // false junctions.
  EXPECT_GE(all.junctions.matched, 3);
  EXPECT_GE(all.junctions.precision, 0.15);
  EXPECT_GE(all.centrelines.completeness, 0.11);
  EXPECT_GE(all.centrelines.correctness, 0.42);
  EXPECT_GE(all.centrelines.quality, 0.10);
  EXPECT_GE(all.apls.apls, 0.02);
  EXPECT_GE(art.centrelines.completeness, 0.38);
  EXPECT_GE(art.centrelines.quality, 0.16);
  EXPECT_GE(art.apls.apls, 0.14);
}

}  // namespace
}  // namespace survey::features
