#include "survey/classify/weak_labels.h"

#include <algorithm>

#include "survey/classify/classifier.h"
#include "survey/classify/labels.h"
#include "survey/classify/training.h"
#include "survey/util/error.h"

namespace survey::classify {

void WeakLabelOptions::Check() const {
  if (!(road_half_width_m > 0.0 && road_half_width_m <= 50.0)) {
    throw OptionError(StrCat("road half width must be in (0, 50] m, got ", road_half_width_m));
  }
  if (!(far_m > 0.0 && far_m <= 1000.0)) {
    throw OptionError(StrCat("far distance must be in (0, 1000] m, got ", far_m));
  }
  if (max_samples_per_class < 1000 || max_samples_per_class > 100000000) {
    throw OptionError(
        StrCat("weak-label samples per class must be in [1000, 1e8], got ", max_samples_per_class));
  }
}

cv::Mat WeakLabelsFromCentrelines(const std::string& path,
                                  const raster::GeoRef& georef,
                                  cv::Size size,
                                  double gsd_m,
                                  const WeakLabelOptions& options) {
  options.Check();
  VectorLabelOptions v;
  v.line_width_m = 2.0 * options.road_half_width_m;
  v.background_beyond_m = options.far_m;
  int count = 0;
  const cv::Mat labels = RasterizeVectorLabels(path, georef, size, gsd_m, v, &count);
  if (count == 0) throw InputError(StrCat(path, ": no features"));
  // Far pixels came out as background: they may be any class but road.
  cv::Mat allowed = cv::Mat::zeros(size, CV_8UC1);
  allowed.setTo(kNotRoad, labels == kBackground);
  for (ClassCode c : {kRoad, kGreenery, kWater}) allowed.setTo(ClassBit(c), labels == c);
  return allowed;
}

Model TrainFromWeakLabels(const Model& prior,
                          const std::vector<WeakImage>& images,
                          const WeakLabelOptions& options,
                          TrainReport* report) {
  options.Check();
  if (images.empty()) throw InputError("weak-label training needs at least one image");
  // The other classes' labels: the prior's most likely class among them.
  Model others = prior;
  others.classes.clear();
  for (const ClassModel& c : prior.classes) {
    if (c.code != kRoad) others.classes.push_back(c);
  }
  if (others.classes.empty()) throw InputError("the prior model has no class but road");
  double sum = 0.0;
  for (const ClassModel& c : others.classes) sum += c.prior;
  for (ClassModel& c : others.classes) c.prior /= sum;
  ImageClassifier classify_others(others);
  std::vector<TrainingImage> labelled;
  for (const WeakImage& w : images) {
    prior.CheckCompatible(w.image.layout, w.source);
    if (cv::countNonZero(w.allowed == ClassBit(kRoad)) == 0) {
      throw InputError(StrCat(w.source, ": no road pixel under the centrelines"));
    }
    TrainingImage t;
    t.image = w.image;
    t.gsd_m = w.gsd_m;
    t.source = w.source;
    cv::Mat codes;
    classify_others.Classify(w.image, w.gsd_m, &codes);
    t.labels = cv::Mat::zeros(w.allowed.size(), CV_8UC1);
    codes.copyTo(t.labels, w.allowed == kNotRoad);
    t.labels.setTo(0, t.labels == kUnclassified);
    for (ClassCode c : kClasses) t.labels.setTo(c, w.allowed == ClassBit(c));
    labelled.push_back(std::move(t));
  }
  TrainOptions train;
  train.features = prior.features;
  train.road_uses_frequency = prior.road_uses_frequency;
  train.rejection_probability = prior.rejection_probability;
  for (ClassCode c : kClasses)
    train.components = std::max(train.components, prior.ComponentCount(c));
  train.components = std::min(train.components, 4);
  train.max_samples_per_class = options.max_samples_per_class;
  Model model = Train(labelled, train, report);
  model.training_sources.push_back(
      "weak labels: road from the centrelines, the other classes from the prior model of:");
  for (const auto& s : prior.training_sources) model.training_sources.push_back("  " + s);
  return model;
}

}  // namespace survey::classify
