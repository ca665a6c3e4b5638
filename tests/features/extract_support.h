// Extraction of a real image with the bundled default model, as `survey
// extract` runs it, for the real-data tests.
#pragma once

#include <string>
#include <utility>

#include "survey/classify/default_model.h"
#include "survey/features/extract.h"
#include "survey/raster/raster.h"

namespace survey::testing {

// Reads all of `path`, extracts with default options at its geodesic GSD;
// the image read is left in `image` when given.
inline features::ExtractResult ExtractWithDefaultModel(const std::string& path,
                                                       raster::Image* image = nullptr) {
  raster::RasterReader reader(path);
  raster::Image read = reader.ReadAll();
  const double gsd = read.georef.GsdMetres(read.colour.cols, read.colour.rows);
  features::NetworkExtractor extractor(classify::DefaultModel(read.layout, path),
                                       features::ExtractOptions{});
  features::ExtractResult r;
  extractor.Extract(read, gsd, &r);
  if (image) *image = std::move(read);
  return r;
}

}  // namespace survey::testing
