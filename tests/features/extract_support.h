// Extraction of a real image with the bundled default model, as `survey
// extract` runs it, for the real-data tests.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <utility>

#include "survey/classify/default_model.h"
#include "survey/classify/radiometry.h"
#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"
#include "survey/raster/raster.h"

#include "test_support.h"

namespace survey::testing {

// Reads all of `path`, extracts with default options at its geodesic GSD
// with the bundled model of its band layout and GSD (or, with `as_layout`,
// mapped to that layout first: raster::MapToLayout); the image read is left
// in `image` when given. With `normalise`, the image is first brought to
// the model's training radiometry (classify/radiometry.h, as `survey
// extract --normalise`), the transform left in `transform` when given.
inline features::ExtractResult ExtractWithDefaultModel(
    const std::string& path,
    raster::Image* image = nullptr,
    std::optional<raster::BandLayout> as_layout = std::nullopt,
    classify::NormaliseMode normalise = classify::NormaliseMode::kOff,
    classify::RadiometricTransform* transform = nullptr) {
  raster::RasterReader reader(path);
  raster::Image read = reader.ReadAll();
  if (as_layout) raster::MapToLayout(&read, *as_layout);
  const double gsd = read.georef.GsdMetres(read.colour.cols, read.colour.rows);
  const classify::Model& model = classify::DefaultModel(read.layout, gsd, path);
  if (normalise != classify::NormaliseMode::kOff) {
    classify::NormaliseOptions o;
    o.mode = normalise;
    const classify::RadiometricTransform t = classify::NormaliseToModel(model, &read, o, path);
    if (transform) *transform = t;
  }
  features::NetworkExtractor extractor(model, features::ExtractOptions{});
  features::ExtractResult r;
  extractor.Extract(read, gsd, &r);
  if (image) *image = std::move(read);
  return r;
}

// The hand-drawn streets of the Joplin mosaics (tests/data/README.md).
inline std::string JoplinRoadsPath() {
  return std::string(SURVEY_SOURCE_DIR) + "/tests/data/joplin_roads.geojson";
}

// `network` scored against the truth centrelines at `truth_path` as `survey
// eval` scores an extraction: written as GeoJSON to NAME.geojson in `dir`
// and read back (junction indices are the network's intersection order).
inline eval::EvaluationReport ScoreNetwork(const features::RoadNetwork& network,
                                           const raster::GeoRef& georef,
                                           const std::string& truth_path,
                                           const TempDir& dir,
                                           const std::string& name,
                                           const eval::EvaluationOptions& options = {}) {
  const std::string pred = dir.Path(name + ".geojson");
  std::ofstream(pred) << features::NetworkToGeoJson(network, georef);
  return eval::EvaluateFiles({pred, truth_path, ""}, options);
}

// Floors under an evaluation's headline figures: junction F1, centreline
// completeness and correctness, APLS.
struct HeadlineFloors {
  double f1 = 0.0, completeness = 0.0, correctness = 0.0, apls = 0.0;
};
inline void ExpectFloors(const eval::EvaluationReport& r, const HeadlineFloors& floors) {
  EXPECT_GE(r.junctions.f1, floors.f1);
  EXPECT_GE(r.centrelines.completeness, floors.completeness);
  EXPECT_GE(r.centrelines.correctness, floors.correctness);
  EXPECT_GE(r.apls.apls, floors.apls);
}

// One line of an evaluation's headline figures, prefixed by `what`; the radii
// printed are those of `options`, the ones the report was scored with.
inline void PrintEvaluation(const std::string& what,
                            const eval::EvaluationReport& r,
                            const eval::EvaluationOptions& options = {}) {
  std::printf(
      "%s: junctions %d truth, %d extracted, %d matched (P %.3f R %.3f F1 %.3f, same branch "
      "count %.3f, median error %.1f m) at %g m; centrelines %.0f m truth, %.0f m extracted: "
      "completeness %.3f correctness %.3f quality %.3f at %g m; APLS %.3f (gt->prop %.3f, "
      "prop->gt %.3f)\n",
      what.c_str(),
      r.junctions.truth_count,
      r.junctions.pred_count,
      r.junctions.matched,
      r.junctions.precision,
      r.junctions.recall,
      r.junctions.f1,
      r.junctions.branch_count_agreement,
      r.junctions.median_position_error_m,
      options.junctions.radius_m,
      r.centrelines.truth_length_m,
      r.centrelines.pred_length_m,
      r.centrelines.completeness,
      r.centrelines.correctness,
      r.centrelines.quality,
      options.centrelines.buffer_m,
      r.apls.apls,
      r.apls.gt_to_prop.score,
      r.apls.prop_to_gt.score);
}

}  // namespace survey::testing
