// Pixel classification accuracy against a truth label raster.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>

#include "survey/classify/classes.h"

namespace survey::classify {

struct ClassScore {
  int64_t tp = 0, fp = 0, fn = 0;
  double precision = 0.0, recall = 0.0, iou = 0.0;  // NaN when undefined
};

// Confusion of truth classes (rows: road, greenery, water, background) and
// predictions (columns: the same four, then unclassified). Truth codes are
// mapped with TrainingClassOf; truth pixels that map to kNodata and predicted
// nodata pixels are not evaluated.
struct ClassificationReport {
  std::array<std::array<int64_t, kNumClasses + 1>, kNumClasses> confusion{};
  std::array<ClassScore, kNumClasses> scores;  // index = code - 1
  int64_t evaluated_pixels = 0;
  double overall_accuracy = 0.0;

  const ClassScore& score(ClassCode c) const { return scores[c - 1]; }
  // JSON object with per-class precision, recall, IoU and the confusion.
  std::string ToJson(int indent = 2) const;
};

// Throws CheckError if the sizes differ.
ClassificationReport EvaluateClassification(const cv::Mat& predicted, const cv::Mat& truth);

}  // namespace survey::classify
