// The classifier's adaptation (classify/adapt.h) on real imagery: the Joplin
// 2011 mosaic extracted with the bundled model adapted to it, scored against
// the hand-drawn streets (tests/data/joplin_roads.geojson) as
// joplin_test.cc scores the unadapted model. tools/loro.sh measures the
// leave-one-region-out case (a model trained without Joplin; README
// "Adaptation to new imagery").
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "survey/classify/adapt.h"
#include "survey/classify/default_model.h"
#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"
#include "survey/raster/raster.h"

#include "extract_support.h"
#include "test_support.h"

namespace survey::features {
namespace {

TEST(AdaptJoplin, AdaptedBundledModelOn2011) {
  SURVEY_REQUIRE_DATA(path, "joplin/joplin_2011_utm15n.tif");
  raster::RasterReader reader(path);
  const raster::Image image = reader.ReadAll();
  const double gsd = image.georef.GsdMetres(image.colour.cols, image.colour.rows);
  classify::AdaptReport report;
  const classify::Model model = classify::AdaptToImage(
      classify::DefaultModel(image.layout, path), image, gsd, classify::AdaptOptions{}, &report);
  std::printf("Joplin 2011: %s\n", report.Summary().c_str());
  ASSERT_TRUE(report.applied) << report.warning;
  NetworkExtractor extractor(model, ExtractOptions{});
  ExtractResult r;
  extractor.Extract(image, gsd, &r);
  testing::TempDir dir;
  const eval::EvaluationReport e =
      testing::ScoreNetwork(r.network, image.georef, testing::JoplinRoadsPath(), dir, "adapted");
  testing::PrintEvaluation("Joplin 2011, bundled model adapted", e);
  // Measured 2026-12-21 (tools/loro.sh): 20 of 27 matched, P 0.714 R 0.741
  // F1 0.727, completeness 0.756, correctness 0.735, APLS 0.342 (unadapted:
  // F1 0.754). Floors a little under.
  testing::ExpectFloors(e,
                        {/*f1=*/0.65, /*completeness=*/0.70, /*correctness=*/0.67, /*apls=*/0.29});
}

}  // namespace
}  // namespace survey::features
