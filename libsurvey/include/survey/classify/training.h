// Training the maximum-likelihood model from labelled images (seed section
// 3.1: 3-5 training images per class). Labels are rasters of survey label
// codes (classes.h) aligned with their image; vector labels are rasterised
// first (labels.h).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "survey/classify/model.h"
#include "survey/raster/raster.h"

namespace survey::classify {

struct TrainingImage {
  raster::Image image;
  cv::Mat labels;      // CV_8UC1 label codes, same size as the image
  double gsd_m = 0.0;  // metres per pixel, > 0
  std::string source;  // recorded in the model, e.g. "scene.tif + labels.tif"
};

struct TrainOptions {
  FeatureOptions features;
  // Samples per class per image; larger label sets are subsampled on a
  // regular deterministic stride. [1000, 10^8]
  int64_t max_samples_per_class = 200000;
  // Fewer samples than this for a class (after erosion) is refused; 0 means
  // 10 x the feature dimension.
  int64_t min_samples_per_class = 0;
  // Label regions are eroded by this many pixels before sampling, to keep
  // mixed edge pixels out of the class statistics when labels are drawn
  // loosely. Off by default: with exact labels the mixed pixels belong in the
  // statistics (synthetic road IoU 0.906 with 0, 0.876 with 1). [0, 10]
  int erode_px = 0;
  // Gaussians per class (model.h): 1 is the paper's model; K > 1 fits each
  // class as a K-component mixture by EM (deterministic k-means++ start, full
  // covariances, the same ridge), for classes that are several materials
  // (asphalt and concrete roads, roofs and soil). A class with fewer than
  // 5 K x min samples keeps fewer components. [1, 4]
  int components = 1;
  bool road_uses_frequency = false;      // see model.h
  bool uniform_priors = false;           // else priors = sample proportions
  double rejection_probability = 0.999;  // (0, 1]; 1 disables rejection
  // Ridge added to each covariance: ridge_relative * trace / D + 1e-4, so a
  // class with a degenerate feature (constant colour) still trains.
  double ridge_relative = 1e-3;

  void Check() const;  // throws OptionError
};

struct TrainReport {
  std::vector<std::pair<ClassCode, int64_t>> samples;  // per trained class
  std::vector<std::pair<ClassCode, int64_t>> labelled_pixels;
};

// Throws InputError for an empty label set (fewer than two classes with
// samples), a class with too few samples, images of different band layouts,
// or labels of the wrong size.
Model Train(const std::vector<TrainingImage>& images,
            const TrainOptions& options,
            TrainReport* report = nullptr);

}  // namespace survey::classify
