// Training from weak labels (issue 14): a model for a new region from road
// centrelines alone (an OpenStreetMap export, say), without drawing the
// other classes. Lines are buffered to road (a line's width_m property, else
// 2 x road_half_width_m) and pixels farther than far_m from every road are
// known not to be road; polygons with a 'class' property, if the file has
// any, label their class as in training (labels.h). The far pixels' classes
// come from a prior model (the bundled default for the imagery's band
// layout, or one given): each takes the prior's most likely class among
// greenery, water and background (road excluded: one step of
// classification EM started at the prior). The model is then trained on
// those labels as `survey train` trains (training.h; the prior's features,
// components and road treatment). Pixels near a road but off its buffer
// (verges, driveways, parking) are not sampled.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "survey/classify/adapt.h"
#include "survey/classify/model.h"
#include "survey/classify/training.h"
#include "survey/raster/raster.h"

namespace survey::classify {

struct WeakLabelOptions {
  // Half the road width painted around a line without width_m. (0, 50]
  double road_half_width_m = 3.0;
  // Pixels farther than this from every road pixel are not road. (0, 1000]
  // 15 m measured best of 8, 15 and 25 on Joplin 2009 (README).
  double far_m = 15.0;
  // Training samples per class (TrainOptions::max_samples_per_class); the
  // structure teacher's retraining (features/teach.h) takes fewer, for
  // cost. [1000, 10^8]
  int64_t max_samples_per_class = 200000;

  void Check() const;  // throws OptionError naming the option
};

// Per pixel the ClassBit set (adapt.h) the centreline file says a pixel may
// be of (0 = unknown), at `size` over `georef`'s grid. Throws InputError as
// RasterizeVectorLabels does, or when the file has no feature.
cv::Mat WeakLabelsFromCentrelines(const std::string& path,
                                  const raster::GeoRef& georef,
                                  cv::Size size,
                                  double gsd_m,
                                  const WeakLabelOptions& options);

struct WeakImage {
  raster::Image image;  // of the prior's band layout
  cv::Mat allowed;      // WeakLabelsFromCentrelines
  double gsd_m = 0.0;
  std::string source;  // recorded in the model
};

// The model trained on the images' weak labels (see above). Throws
// InputError when an image has no road pixel under its centrelines, the
// prior has no class but road, or training refuses (training.h).
Model TrainFromWeakLabels(const Model& prior,
                          const std::vector<WeakImage>& images,
                          const WeakLabelOptions& options,
                          TrainReport* report = nullptr);

}  // namespace survey::classify
