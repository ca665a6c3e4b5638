// Extraction of a real image with the bundled default model, as `survey
// extract` runs it, for the real-data tests.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <utility>

#include "survey/classify/default_model.h"
#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"
#include "survey/raster/raster.h"

namespace survey::testing {

// Reads all of `path`, extracts with default options at its geodesic GSD
// with the bundled model of its band layout and GSD (or, with `as_layout`,
// mapped to that layout first: raster::MapToLayout); the image read is left
// in `image` when given.
inline features::ExtractResult ExtractWithDefaultModel(
    const std::string& path,
    raster::Image* image = nullptr,
    std::optional<raster::BandLayout> as_layout = std::nullopt) {
  raster::RasterReader reader(path);
  raster::Image read = reader.ReadAll();
  if (as_layout) raster::MapToLayout(&read, *as_layout);
  const double gsd = read.georef.GsdMetres(read.colour.cols, read.colour.rows);
  features::NetworkExtractor extractor(classify::DefaultModel(read.layout, gsd, path),
                                       features::ExtractOptions{});
  features::ExtractResult r;
  extractor.Extract(read, gsd, &r);
  if (image) *image = std::move(read);
  return r;
}

// One line of an evaluation's headline figures, prefixed by `what`.
inline void PrintEvaluation(const std::string& what, const eval::EvaluationReport& r) {
  std::printf(
      "%s: junctions %d truth, %d extracted, %d matched (P %.3f R %.3f F1 %.3f, same branch "
      "count %.3f, median error %.1f m) at 8 m; centrelines %.0f m truth, %.0f m extracted: "
      "completeness %.3f correctness %.3f quality %.3f at 3 m; APLS %.3f (gt->prop %.3f, "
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
      r.centrelines.truth_length_m,
      r.centrelines.pred_length_m,
      r.centrelines.completeness,
      r.centrelines.correctness,
      r.centrelines.quality,
      r.apls.apls,
      r.apls.gt_to_prop.score,
      r.apls.prop_to_gt.score);
}

}  // namespace survey::testing
