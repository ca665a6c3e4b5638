// Synthetic scenes as classifier training/test images.
#pragma once

#include "survey/classify/training.h"
#include "survey/sim/scene.h"

namespace survey::testing {

// An epoch's image, labels and georeference as a TrainingImage (all valid).
inline classify::TrainingImage TrainingImageFromEpoch(const sim::Epoch& e, double gsd_m) {
  classify::TrainingImage ti;
  ti.image.layout = raster::BandLayout::kRgb;
  ti.image.colour = e.image;
  ti.image.valid = cv::Mat(e.image.size(), CV_8UC1, cv::Scalar(255));
  ti.image.georef = e.georef;
  ti.image.gsd_m = gsd_m;
  ti.gsd_m = gsd_m;
  ti.labels = e.labels;
  ti.source = e.name;
  return ti;
}

}  // namespace survey::testing
