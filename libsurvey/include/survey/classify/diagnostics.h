// Diagnostics of a classification (`survey classify --report`, the extract
// log): the label fractions, and how far each class's pixels lie from the
// model (adapt.h DomainReport, on a pixel sample), with the adaptation when
// there was one.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "survey/classify/adapt.h"
#include "survey/classify/classes.h"
#include "survey/classify/model.h"
#include "survey/classify/radiometry.h"
#include "survey/raster/raster.h"

namespace survey::classify {

struct Diagnostics {
  // Of the valid (not kNodata) pixels, one per class of kClasses, in order.
  std::vector<std::pair<ClassCode, double>> fractions;
  double unclassified = 0.0;  // kUnclassified, of the valid pixels
  DomainReport domain;
  const AdaptReport* adaptation = nullptr;  // not owned; null without adaptation
  // The radiometric normalisation applied first; not owned, null without one.
  const RadiometricTransform* normalisation = nullptr;

  // The fraction of `code` (0 for a code not in kClasses).
  double Fraction(ClassCode code) const;
  // One JSON object: "class_fractions" (and "unclassified"), "domain",
  // "normalisation" and "adaptation" when there were.
  std::string Json() const;
  // One line: "classes road 15.0% ..., unclassified 0.2%; out of domain
  // (median d2 / chi-square median): road x1.0 ...".
  std::string Summary() const;
};

// The diagnostics of `labels` (CV_8UC1 classes of `image` at `gsd_m`, as
// classified by `model`, adapted or not). The domain figures are the
// adaptation's (after it when applied, before it when it fell back); without
// one, `model` against a sample of 8192 pixels of `image` (the whole-image
// feature work again).
Diagnostics Diagnose(const Model& model,
                     const raster::Image& image,
                     double gsd_m,
                     const cv::Mat& labels,
                     const AdaptReport* adaptation);

}  // namespace survey::classify
