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

#include <cstdint>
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
//
// Two ways to get the features: Compute() fills whole planes (training,
// inspection); Prepare() then ComputeRow() for each row hands them out a row
// at a time (the classifier, which uses each row once: whole float planes of
// a 1024x768 frame are 3 MB each, and writing then reading them costs more
// than computing them). Compute() is Prepare() plus ComputeRow() for every
// row, so both ways give identical values.
class FeatureExtractor {
 public:
  explicit FeatureExtractor(const FeatureOptions& options);

  // `gsd_m` > 0 is the image's metres per pixel (OptionError otherwise).
  // Throws IncompatibleError if a Gabor wavelength falls under 2.5 pixels at
  // this GSD, or the variance window exceeds 255 pixels (the options, hence
  // the model, do not suit the imagery).
  void Compute(const raster::Image& image, double gsd_m, FeatureStack* out);

  // The whole-image work: 8-bit L, its pyramid and the Gabor bank at reduced
  // resolution. Throws as Compute(). Keeps a (shared, not deep) reference to
  // the image's pixels until the next Prepare().
  void Prepare(const raster::Image& image, double gsd_m);
  // Of the prepared image: feature names (intensity ones first), the number of
  // intensity features, the size.
  const std::vector<std::string>& names() const { return names_; }
  int intensity_count() const { return intensity_count_; }
  cv::Size size() const { return size_; }
  // Row `r` in [0, size().height) of every feature of the prepared image:
  // dst[k] (k < names().size()) receives size().width floats.
  void ComputeRow(int r, float* const* dst);
  // Every row of the prepared image into whole planes (Compute() without
  // the Prepare()).
  void ComputePlanes(FeatureStack* out);

  // Buffers of the Gabor filter bank (kept between calls).
  struct GaborScratch {
    cv::Mat padded, rb, rc, rs, blur, emax, emin, box;
  };

 private:
  // A frequency feature at reduced resolution, bilinearly upsampled as
  // cv::resize(INTER_LINEAR) does: each low-resolution row is first
  // interpolated to the full width (`wide`), then a full-resolution row is
  // the blend of two wide rows.
  struct LowResPlane {
    cv::Mat low;     // CV_32F at the decimated size
    cv::Mat wide;    // CV_32F, low.rows x image width
    int factor = 1;  // image pixels per low sample (2^pyramid level)
  };
  void Widen(LowResPlane* p);

  FeatureOptions options_;
  // The prepared image.
  cv::Mat colour_, nir_;
  raster::BandLayout layout_ = raster::BandLayout::kRgb;
  cv::Size size_;
  std::vector<std::string> names_;
  int intensity_count_ = 0;
  int variance_window_ = 3;
  int sums_row_ = -2;  // row whose column sums col_sum_ holds
  // Reused buffers.
  cv::Mat l8_;
  std::vector<cv::Mat> energies_;
  GaborScratch scratch_;
  std::vector<cv::Mat> gabor_level_;
  cv::Mat pyramid_rows_;
  cv::Mat aniso_;
  std::vector<LowResPlane> frequency_;        // wavelengths, then anisotropy
  std::vector<int> wide_x0_;                  // Widen(): left source column ...
  std::vector<float> wide_fx_;                // ... and weight of the right one
  std::vector<uint32_t> col_sum_, col_sum2_;  // ComputeRow() scratch
  std::vector<uint32_t> win_sum_, win_sum2_;
  std::vector<float> row_l_;
};

}  // namespace survey::classify
