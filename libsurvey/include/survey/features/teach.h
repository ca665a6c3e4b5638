// Structure as a teacher (issue 14): road geometry does not depend on the
// sensor, colour does. On imagery the model was not trained on, the road
// class often takes in something road-coloured (dry lawns, desert soil) and
// colour-only EM (classify/adapt.h) cannot tell which part of it is road.
// The road filter's shape tests can: per round,
//   1. classify the image with the current model;
//   2. filter the road class (roads/filter.h): components that pass its
//      tests (area, elongated or branching, blobs wider than a road cut),
//      whose mean width (pixels over skeleton pixels) is road-wide
//      (min_width_m to max_width_m) and whose skeleton is long enough to be
//      connected road (min_length_m), are confident road;
//   3. pixels of confident road are labelled road, pixels farther than
//      far_m from any confident road are labelled not road, the rest
//      (edges, road-coloured compact blobs next to roads) unlabelled;
//   4. the model given to TeachFromStructure (the prior) is re-estimated by
//      semi-supervised MAP EM (classify::Adapt with AdaptSample::allowed)
//      on a sample of the labelled pixels: road entries from the confident
//      road only, greenery, water and background from the far pixels only,
//      so what the prior called road far from every road-shaped component
//      (the lawns) goes to the other classes;
// and the next round classifies with the re-estimated model. The result is
// refused, the prior kept with a warning, when a round finds too little
// confident road (min_road_fraction of the valid pixels) or the adaptation
// refuses (its safeguards: collapse, merge, non-convergence).
//
// Self-training (TeachOptions::retrain, `--teach-retrain`), for a model
// whose road class has taken the wrong material (the model trained without
// Joplin calls Joplin 2009's dry lawns road and its streets background):
// each round's confident road is the road-shaped components of whichever
// class other than greenery and water is most road-shaped (the largest
// share of its pixels in components passing step 2's tests), and step 4 is
// a weak-label training (classify/weak_labels.h: road from the confident
// road, the far pixels' classes the current model's most likely among the
// others, retrain_samples per class) instead of the bounded EM, so the road
// class can move to another material altogether. The model returned is the
// one, of the given model and each round's, whose own road class is most
// road-shaped (the same share, with at least min_road_fraction of the
// pixels road-shaped, and no class the given model found collapsed as
// adapt.min_class_mass defines it; one more classification after the last
// round):
// rounds that make the road class less road-like are not kept, and when no
// round beats the given model it is returned with a warning. README
// "Adaptation to new imagery" has the measurements.
//
// It runs in features, the layer that may see both the classifier and the
// road filter (README "The layer rule"). It is a per-image stage of the
// extractor (ExtractOptions::teach), off by default (README "Adaptation to
// new imagery" has the measurements).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "survey/classify/adapt.h"
#include "survey/classify/classes.h"
#include "survey/classify/model.h"
#include "survey/raster/raster.h"
#include "survey/roads/filter.h"
#include "survey/util/json_writer.h"

namespace survey::features {

struct TeachOptions {
  bool enabled = false;
  int rounds = 2;              // [1, 5]
  double min_width_m = 3.0;    // a confident component's mean width, (0, 50]
  double max_width_m = 20.0;   // [min_width_m, 100]
  double min_length_m = 40.0;  // its skeleton length, [0, 10000]
  // Edge pixels over skeleton pixels: about 2 for a road with clean
  // kerbs, more for ragged regions. [1, 100]
  double max_edge_ratio = 3.0;
  double far_m = 12.0;  // not road beyond this from confident road, (0, 500]
  // Fewer confident road pixels than this fraction of the valid ones: the
  // round is refused. [0, 0.5)
  double min_road_fraction = 0.002;
  // The semi-supervised EM: the labels hold the classes apart, so the
  // bounds are wider than --adapt's (the road class may have to move far
  // from what the prior called road).
  classify::AdaptOptions adapt = DefaultAdapt();
  // Self-training (above): seed from the most road-shaped class, retrain,
  // keep the most road-shaped round.
  bool retrain = false;
  // Samples per class of each retraining. [1000, 10^8]
  int64_t retrain_samples = 10000;
  static constexpr int kRetrainRounds = 4;  // `--teach-retrain`'s default

  static classify::AdaptOptions DefaultAdapt() {
    classify::AdaptOptions a;
    a.max_samples = 16384;
    a.max_shift = 8.0;
    return a;
  }
  void Check() const;  // throws OptionError naming the option
};

struct TeachRound {
  int64_t confident_road_px = 0;  // working pixels
  int64_t not_road_px = 0;
  int components = 0;                 // confident road components
  double road_fraction_before = 0.0;  // road class share of the valid pixels
  classify::AdaptReport adaptation;   // the EM's (not with retrain)
  // Retrain: the class the confident road came from, and the share of the
  // road class's pixels that are road-shaped under the round's model.
  classify::ClassCode seed_class = classify::kRoad;
  double road_shape_share = 0.0;
};

struct TeachReport {
  bool applied = false;  // false: the prior is returned (warning says why)
  std::vector<TeachRound> rounds;
  // Retrain: the model kept, 0 the given one, k the one after round k; and
  // the road-shaped share of the last round's model (scored after it).
  bool self_trained = false;  // TeachOptions::retrain
  int kept_round = 0;
  // Retrain: models not kept because a class the given model found (at
  // least adapt.min_class_mass of the pixels) fell under half that.
  int collapsed_rounds = 0;
  double last_road_shape_share = 0.0;
  std::string warning;  // one line, empty when applied
  void WriteJson(JsonWriter* json) const;
  std::string Summary() const;  // one line
};

// The confident-road mask (CV_8UC1, 255) of a road-filter result at `gsd_m`
// under `options`' width and length tests (step 2 above); `components`, if
// given, receives how many components passed.
cv::Mat ConfidentRoad(const roads::FilterResult& filter,
                      double gsd_m,
                      const TeachOptions& options,
                      int* components = nullptr);

// The road-shaped components of class `code` of `labels` (classes.h
// codes): `code` filtered as the road class and tested as ConfidentRoad.
cv::Mat RoadShapedOfClass(const cv::Mat& labels,
                          classify::ClassCode code,
                          double gsd_m,
                          const roads::FilterOptions& filter,
                          const TeachOptions& options,
                          int* components = nullptr);

// Steps 1-4 for options.rounds rounds on `image` (at the GSD the extractor
// classifies at). Deterministic. Throws as classify::ImageClassifier.
classify::Model TeachFromStructure(const classify::Model& model,
                                   const raster::Image& image,
                                   double gsd_m,
                                   const roads::FilterOptions& filter,
                                   const TeachOptions& options,
                                   TeachReport* report = nullptr);

}  // namespace survey::features
