// The separable Gabor bank (features.h) against the definition computed
// directly: each complex 2D kernel made zero-mean, applied with cv::filter2D
// in double, its energy box-filtered, averaged (and max over min for the
// anisotropy), for 2 to 8 orientations. Wavelengths of 4 and 5 pixels run at
// full resolution, so no pyramid sits between the two. Sizes off the bank's
// 64-column blocks, and smaller than one block.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "survey/classify/features.h"

#include "isa_support.h"

namespace survey::classify {
namespace {

// |g_o * L|^2 box-filtered, for orientation theta, wavelength lambda pixels.
cv::Mat ReferenceEnergy(const cv::Mat& l, double lambda, double theta) {
  const double sigma = 0.5 * lambda;
  const int radius = static_cast<int>(std::ceil(2.5 * sigma)), n = 2 * radius + 1;
  std::vector<double> g(n);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    g[i] = std::exp(-0.5 * (i - radius) * (i - radius) / (sigma * sigma));
    sum += g[i];
  }
  for (double& v : g) v /= sum;
  const double u = 2 * CV_PI / lambda * std::cos(theta), v = 2 * CV_PI / lambda * std::sin(theta);
  cv::Mat re(n, n, CV_64F), im(n, n, CV_64F);
  double dc_re = 0.0, dc_im = 0.0;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const double phase = u * (x - radius) + v * (y - radius), envelope = g[x] * g[y];
      re.at<double>(y, x) = envelope * std::cos(phase);
      im.at<double>(y, x) = envelope * std::sin(phase);
      dc_re += re.at<double>(y, x);
      dc_im += im.at<double>(y, x);
    }
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      re.at<double>(y, x) -= dc_re * g[x] * g[y];  // zero mean: the DC times the envelope
      im.at<double>(y, x) -= dc_im * g[x] * g[y];
    }
  }
  cv::Mat fre, fim, energy, smooth;
  cv::filter2D(l, fre, CV_64F, re, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT_101);
  cv::filter2D(l, fim, CV_64F, im, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT_101);
  energy = fre.mul(fre) + fim.mul(fim);
  const int box = std::max(3, static_cast<int>(std::lround(lambda)) | 1);
  cv::boxFilter(
      energy, smooth, CV_64F, cv::Size(box, box), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  return smooth;
}

// Once per kernel version (survey/util/isa.h).
class GaborKernels : public testing::IsaTest {};

TEST_P(GaborKernels, EqualTheDirectFilters) {
  cv::RNG rng(5);
  int compared = 0;
  for (const cv::Size size : {cv::Size(40, 37), cv::Size(131, 70)}) {
    cv::Mat gray(size, CV_8UC1);
    rng.fill(gray, cv::RNG::NORMAL, 120, 50);
    cv::GaussianBlur(gray, gray, cv::Size(0, 0), 0.8);
    // An oriented grating over the noise, for a strong anisotropy.
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const double t = (x * 0.8 + y * 0.6) * 2 * CV_PI / 4.0;
        uint8_t& p = gray.at<uint8_t>(y, x);
        p = cv::saturate_cast<uint8_t>(0.5 * p + 60 + 50 * std::sin(t));
      }
    }
    raster::Image image;
    image.layout = raster::BandLayout::kGray;
    image.colour = gray;
    cv::Mat l;
    gray.convertTo(l, CV_64F);
    for (int orientations = 2; orientations <= 8; ++orientations) {
      FeatureOptions options;
      options.gabor_wavelengths_m = {4.0, 5.0};
      options.gabor_orientations = orientations;
      FeatureExtractor fx(options);
      FeatureStack s;
      fx.Compute(image, 1.0, &s);  // 4 and 5 pixels: full resolution
      ASSERT_EQ(s.names[2], "gabor_4m");
      ASSERT_EQ(s.names[3], "gabor_5m");
      ASSERT_EQ(s.names[4], "gabor_aniso");
      cv::Mat emax, emin;
      for (int k = 0; k < 2; ++k) {
        const double lambda = options.gabor_wavelengths_m[k];
        cv::Mat mean = cv::Mat::zeros(size, CV_64F);
        for (int o = 0; o < orientations; ++o) {
          const cv::Mat e = ReferenceEnergy(l, lambda, CV_PI * o / orientations);
          mean += e / orientations;
          if (k == 0) {
            emax = o == 0 ? e.clone() : cv::max(emax, e);
            emin = o == 0 ? e.clone() : cv::min(emin, e);
          }
        }
        cv::Mat feature, got;
        cv::log(mean + 1.0, feature);
        s.planes[2 + k].convertTo(got, CV_64F);
        // log(1 + E): an absolute error is a relative one of 1 + E.
        EXPECT_LT(cv::norm(feature, got, cv::NORM_INF), 2e-5)
            << size << " orientations " << orientations << " lambda " << lambda;
        ++compared;
      }
      cv::Mat aniso, got;
      cv::log((emax + 1.0) / (emin + 1.0), aniso);
      s.planes[4].convertTo(got, CV_64F);
      EXPECT_LT(cv::norm(aniso, got, cv::NORM_INF), 2e-5)
          << size << " orientations " << orientations;
      double most;
      cv::minMaxLoc(aniso, nullptr, &most);
      EXPECT_GT(most, 1.0) << "the grating is oriented";
    }
  }
  EXPECT_EQ(compared, 28);
}
SURVEY_ISA_TEST_SUITE(GaborKernels);

}  // namespace
}  // namespace survey::classify
