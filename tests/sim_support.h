// Synthetic scenes as classifier training/test images.
#pragma once

#include "survey/classify/training.h"
#include "survey/sim/scene.h"

namespace survey::testing {

// An epoch's image, labels and georeference as a TrainingImage (all valid).
inline classify::TrainingImage TrainingImageFromEpoch(const sim::Epoch& e, double gsd_m) {
  classify::TrainingImage ti;
  ti.image = sim::ImageOfEpoch(e, gsd_m);
  ti.gsd_m = gsd_m;
  ti.labels = e.labels;
  ti.source = e.name;
  return ti;
}

}  // namespace survey::testing
