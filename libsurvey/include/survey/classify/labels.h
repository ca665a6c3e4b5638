// Vector training labels: features of any OGR vector file (GeoJSON usually),
// rasterised onto a georeferenced image's pixel grid.
//
// Each feature's class comes from its `class` property (road, greenery, water,
// background, or 1-4). Features without it are roads if they are lines, and
// refused otherwise. Lines are buffered to a width: the feature's `width_m`
// property, else VectorLabelOptions::line_width_m. Polygons are filled (holes
// kept). Classes are painted in the order background, greenery, water, road,
// so roads win where labels overlap.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "survey/raster/georef.h"

namespace survey::classify {

struct VectorLabelOptions {
  double line_width_m = 6.0;  // total buffer width of a line, (0, 100]
  // > 0: unlabelled pixels farther than this from every labelled pixel become
  // background samples (for label sets with roads only, e.g. SpaceNet);
  // unlabelled pixels closer stay unlabelled. <= 0: off.
  double background_beyond_m = -1.0;

  void Check() const;  // throws OptionError
};

// Returns a CV_8UC1 label raster (codes of classes.h, 0 = unlabelled) of the
// given size over `georef`'s grid. Throws InputError if the file cannot be
// read, the image is not georeferenced, or a feature has an unknown class.
cv::Mat RasterizeVectorLabels(const std::string& path,
                              const raster::GeoRef& georef,
                              cv::Size size,
                              double gsd_m,
                              const VectorLabelOptions& options,
                              int* feature_count = nullptr);

}  // namespace survey::classify
