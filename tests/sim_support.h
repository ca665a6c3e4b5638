// Synthetic scenes as classifier training/test images.
#pragma once

#include <cstdint>
#include <vector>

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

// The model the extraction tests share: trained on the first years of the
// scenes of seeds 101-103 (the paper's 3-5 images); held-out scenes use other
// seeds. Built once per process.
inline const classify::Model& ModelOfSeeds101To103() {
  static const classify::Model model = [] {
    std::vector<classify::TrainingImage> training;
    for (uint64_t seed : {101, 102, 103}) {
      sim::SceneOptions o;
      o.seed = seed;
      o.years = 1;
      training.push_back(TrainingImageFromEpoch(sim::GenerateScene(o).epochs[0], o.gsd_m));
    }
    return classify::Train(training, classify::TrainOptions{});
  }();
  return model;
}

}  // namespace survey::testing
