// A tile's coverage for the store (store/coverage.h): which cells of its core
// had usable pixels and how much of them the classifier called road, so
// survey diff can tell "not observed" from "removed".
#pragma once

#include <opencv2/core.hpp>

#include "survey/geo/georegistration.h"
#include "survey/store/coverage.h"

namespace survey::ingest {

// Cell size of the coverage grid, metres (converted with the GSD, >= 1 px).
constexpr double kCoverageCellM = 8.0;

// `core` is the tile's core in the frame of `geo` (the ingest window);
// `window_tl` the top-left of the pixels read (valid: CV_8UC1, 255 = valid,
// that size); `labels` the classifier's codes (classify/classes.h) at
// 1 / label_scale of the read pixels, or empty when nothing was classified
// (then every valid pixel counts as usable, with no road). A pixel is usable
// when valid and classified (label not nodata and not rejected).
store::TileCoverage CoverageOfTile(const cv::Rect& core,
                                   const cv::Point& window_tl,
                                   const cv::Mat& valid,
                                   const cv::Mat& labels,
                                   int label_scale,
                                   double gsd_m,
                                   const geo::Georegistration& geo);

}  // namespace survey::ingest
