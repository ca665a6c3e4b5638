// Per-pixel features for the maximum-likelihood classifier (seed section 3.1).
//
// Intensity features (full resolution):
//   L, a, b         CIELab colour (sRGB, D65) of the 8-bit image, in OpenCV's
//                   8-bit scaling: L in [0, 255], a and b offset by 128; gray
//                   images give L = the gray value
//   log_var_L       log(1 + var(L)) over a square window of variance_window_m
//   ndvi            (NIR - R) / (NIR + R + 1), RGB+NIR images only
// Frequency features (computed at reduced resolution, bilinearly upsampled):
//   gabor_<w>m      log(1 + E) of the Gabor energy E at wavelength w metres,
//                   averaged over `gabor_orientations` orientations and
//                   smoothed over one wavelength
//   gabor_aniso     log((max_o E + 1) / (min_o E + 1)) over orientations at the
//                   shortest wavelength: high for oriented texture
//                   (markings, road edges), low for isotropic (trees, water)
//
// The Gabor filters have an isotropic Gaussian envelope (sigma = 0.5
// wavelength), so each complex kernel is separable for any orientation:
//   g(x, y) = G(x) e^{i u x} * G(y) e^{i v y},  (u, v) = 2 pi / w (cos t, sin t).
// Each wavelength is filtered at the power-of-two decimation that brings it to
// 3-6 pixels, so cost hardly depends on GSD.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "survey/raster/raster.h"
#include "survey/util/error.h"

namespace survey::classify {

struct FeatureOptions {
  double variance_window_m = 2.0;                     // (0, 50]
  std::vector<double> gabor_wavelengths_m{4.0, 8.0};  // 1-4 values in (0, 200]
  int gabor_orientations = 4;                         // [2, 8]

  // Throws OptionError naming the option and its allowed range.
  void Check() const;
};

// Feature planes of one image: planes[i] is CV_32FC1 at the image size.
// The first `intensity_count` planes are intensity features, the rest
// frequency features; `names` gives each plane's name.
struct FeatureStack {
  std::vector<cv::Mat> planes;
  std::vector<std::string> names;
  int intensity_count = 0;
  int size() const { return static_cast<int>(planes.size()); }
};

// CIELab planes (CV_32FC1, OpenCV's 8-bit scaling) and L rounded to CV_8UC1
// of an 8-bit BGR image; l, a and b must be allocated at the image size.
// Agrees with cv::cvtColor(COLOR_BGR2Lab) to about two 8-bit units (OpenCV
// interpolates a table).
void BgrToLab(const cv::Mat& bgr, cv::Mat* l, cv::Mat* a, cv::Mat* b, cv::Mat* l8);

// Names of the features computed for a band layout, intensity ones first.
std::vector<std::string> FeatureNames(const FeatureOptions& options,
                                      raster::BandLayout layout,
                                      int* intensity_count = nullptr);

// Computes features; keeps its buffers between calls, so reuse one extractor
// per thread for a stream of frames of the same size. Not thread-safe.
class FeatureExtractor {
 public:
  explicit FeatureExtractor(const FeatureOptions& options);

  // `gsd_m` > 0 is the image's metres per pixel (OptionError otherwise).
  // Throws IncompatibleError if a Gabor wavelength falls under 2.5 pixels at
  // this GSD (the options, hence the model, do not suit the imagery).
  void Compute(const raster::Image& image, double gsd_m, FeatureStack* out);

  // Buffers of the Gabor filter bank (kept between calls).
  struct GaborScratch {
    cv::Mat padded, rc, rs, blur, mean, emax, emin;
    std::vector<float> re, im;
  };

 private:
  FeatureOptions options_;
  // Reused buffers.
  cv::Mat l8_, mean_, mean2_;
  std::vector<cv::Mat> energies_;
  GaborScratch scratch_;
  std::vector<cv::Mat> gabor_level_;
  cv::Mat aniso_;
};

}  // namespace survey::classify
