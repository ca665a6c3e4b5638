// Per-pixel maximum-likelihood classification with a trained Model (see
// model.h for the decision rule and the rejection threshold).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <vector>

#include "survey/classify/features.h"
#include "survey/classify/model.h"
#include "survey/raster/raster.h"

namespace survey::classify {

struct ClassifierOptions {
  // Classify the even pixels first; pixels whose 3x3 neighbourhood of coarse
  // samples agrees take that label, the rest (class borders) are classified
  // exactly. Differs from the exact result only inside structures under two
  // pixels wide (tests measure > 99% agreement). It needs random access to
  // the features, so ImageClassifier then computes whole planes instead of
  // working row by row, and on real 0.3 m imagery (Vegas) most pixels border
  // another class: it is slower there (BENCHMARKS.md), so it is off by
  // default.
  bool coarse_to_fine = false;
  // Passes of a 3x3 majority (mode) filter over the labels: a pixel takes the
  // code held by at least 5 of its 9 neighbourhood pixels, if any. Removes
  // single-pixel speckle (shadow flecks, lane paint); 0 = off. [0, 3]
  int majority_passes = 1;

  // Throws OptionError naming the option: --majority-passes in [0, 3].
  void Check() const;
};

// One 3x3 majority pass over CV_8UC1 codes (in place through `scratch`).
void MajorityFilter3x3(cv::Mat* labels, cv::Mat* scratch);

// Classifies feature stacks. Not thread-safe (keeps scratch buffers): one
// instance per thread.
class Classifier {
 public:
  // Throws IncompatibleError if a class covariance is not positive definite.
  explicit Classifier(const Model& model, const ClassifierOptions& options = {});

  // `valid` (CV_8UC1, 255 = classify) may be empty. Writes CV_8UC1 codes:
  // kNodata where !valid, kUnclassified where rejected, else a class code.
  void Classify(const FeatureStack& features, const cv::Mat& valid, cv::Mat* labels);

  // Row-wise use (ImageClassifier): ClassifyRow() labels one row of features
  // (x[k] points at `width` floats of feature k) with a class code or
  // kUnclassified; Finish() then applies the valid mask and the majority
  // passes to the whole label image. Classify() without coarse-to-fine is
  // ClassifyRow() for every row plus Finish().
  void ClassifyRow(const float* const* x, int width, uint8_t* labels);
  void Finish(const cv::Mat& valid, cv::Mat* labels);

  const Model& model() const { return model_; }
  const ClassifierOptions& options() const { return options_; }

  // The class terms laid out for the row kernels (defined in classifier.cc).
  struct PackedTerms;

 private:
  struct ClassTerms {
    ClassCode code;
    std::vector<float> mean;       // D
    std::vector<float> whitening;  // D x D lower triangular, row-major: W = L^-1
    float offset;                  // log det Sigma - 2 log P
  };
  Model model_;
  ClassifierOptions options_;
  std::vector<ClassTerms> terms_;
  float reject_d2_ = 0.0f;                     // +inf when rejection is off
  std::shared_ptr<const PackedTerms> packed_;  // terms_ for the row kernels
  std::vector<int> best_code_;                 // ClassifyRow() scratch
  std::vector<float> best_d2_;
  cv::Mat coarse_, coarse_min_, coarse_max_, majority_;  // scratch
};

// Feature extraction and classification of whole images with reused buffers:
// the per-frame entry point for tiles and camera frames. Not thread-safe (one
// per thread).
class ImageClassifier {
 public:
  explicit ImageClassifier(const Model& model, const ClassifierOptions& options = {});

  // Throws IncompatibleError if the image's band layout is not the model's,
  // OptionError if the GSD is not positive. Labels are CV_8UC1 codes.
  void Classify(const raster::Image& image, double gsd_m, cv::Mat* labels);

  // Features of the last image, as whole planes (computed on the first call
  // after Classify(), which itself works row by row).
  const FeatureStack& last_features() const;
  const Model& model() const { return classifier_.model(); }

 private:
  Classifier classifier_;
  mutable FeatureExtractor extractor_;
  mutable FeatureStack features_;
  mutable bool features_current_ = false;
  std::vector<float> rows_;  // one row of every feature
};

}  // namespace survey::classify
