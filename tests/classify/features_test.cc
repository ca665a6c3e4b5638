#include "survey/classify/features.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace survey::classify {
namespace {

raster::Image Grating(int size, double wavelength_px, double angle_rad) {
  raster::Image im;
  im.layout = raster::BandLayout::kRgb;
  cv::Mat gray(size, size, CV_8UC1);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double t =
          (x * std::cos(angle_rad) + y * std::sin(angle_rad)) * 2 * CV_PI / wavelength_px;
      gray.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(128 + 60 * std::sin(t));
    }
  }
  cv::cvtColor(gray, im.colour, cv::COLOR_GRAY2BGR);
  im.valid = cv::Mat(size, size, CV_8UC1, cv::Scalar(255));
  return im;
}

int Index(const FeatureStack& s, const std::string& name) {
  for (int i = 0; i < s.size(); ++i) {
    if (s.names[i] == name) return i;
  }
  return -1;
}

float Centre(const cv::Mat& m) { return m.at<float>(m.rows / 2, m.cols / 2); }

TEST(Features, NamesPerLayout) {
  FeatureOptions o;
  int ni = 0;
  EXPECT_EQ(FeatureNames(o, raster::BandLayout::kRgb, &ni).size(), 7u);
  EXPECT_EQ(ni, 4);
  EXPECT_EQ(FeatureNames(o, raster::BandLayout::kGray, &ni).size(), 5u);
  EXPECT_EQ(ni, 2);
  EXPECT_EQ(FeatureNames(o, raster::BandLayout::kRgbNir, &ni).size(), 8u);
  EXPECT_EQ(ni, 5);
}

TEST(Features, ConstantImageHasNoVarianceNorTexture) {
  raster::Image im;
  im.colour = cv::Mat(128, 160, CV_8UC3, cv::Scalar(90, 100, 110));
  im.valid = cv::Mat(128, 160, CV_8UC1, cv::Scalar(255));
  FeatureExtractor fx(FeatureOptions{});
  FeatureStack s;
  fx.Compute(im, 0.5, &s);
  ASSERT_EQ(s.size(), 7);
  for (const auto& p : s.planes) EXPECT_EQ(p.size(), im.colour.size());
  double mn, mx;
  cv::minMaxLoc(s.planes[Index(s, "log_var_L")], &mn, &mx);
  EXPECT_LT(mx, 1e-3);
  cv::minMaxLoc(s.planes[Index(s, "gabor_aniso")], &mn, &mx);
  EXPECT_LT(mx, 0.05);
}

TEST(Features, GaborRespondsToItsWavelengthAndOrientation) {
  FeatureOptions o;
  o.gabor_wavelengths_m = {4.0, 16.0};
  FeatureExtractor fx(o);
  FeatureStack s;
  // 4 m grating at 0.5 m GSD = 8 px.
  fx.Compute(Grating(256, 8.0, 0.3), 0.5, &s);
  const float e4 = Centre(s.planes[Index(s, "gabor_4m")]);
  const float e16 = Centre(s.planes[Index(s, "gabor_16m")]);
  EXPECT_GT(e4, e16 + 2.0f) << "energy at the grating's wavelength must dominate";
  EXPECT_GT(Centre(s.planes[Index(s, "gabor_aniso")]), 1.0f) << "a grating is oriented";

  // Isotropic noise: low anisotropy.
  raster::Image noise;
  cv::Mat gray(256, 256, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(gray, cv::RNG::NORMAL, 128, 30);
  cv::GaussianBlur(gray, gray, cv::Size(0, 0), 1.5);
  cv::cvtColor(gray, noise.colour, cv::COLOR_GRAY2BGR);
  fx.Compute(noise, 0.5, &s);
  EXPECT_LT(Centre(s.planes[Index(s, "gabor_aniso")]), 1.0f);
}

TEST(Features, RejectsDegenerateWavelengths) {
  FeatureExtractor fx(FeatureOptions{});
  FeatureStack s;
  raster::Image im = Grating(64, 8, 0);
  EXPECT_THROW(fx.Compute(im, 10.0, &s), IncompatibleError);  // 4 m = 0.4 px
  EXPECT_THROW(fx.Compute(im, 0.0, &s), OptionError);
  FeatureOptions bad;
  bad.gabor_orientations = 1;
  EXPECT_THROW(bad.Check(), OptionError);
}

}  // namespace
}  // namespace survey::classify

namespace survey::classify {
namespace {

TEST(Features, LabMatchesOpenCv) {
  cv::Mat bgr(64, 67, CV_8UC3);  // odd width: the scalar tail too
  cv::randu(bgr, 0, 256);
  bgr.at<cv::Vec3b>(0, 0) = {0, 0, 0};
  bgr.at<cv::Vec3b>(0, 1) = {255, 255, 255};
  cv::Mat l(bgr.size(), CV_32F), a(bgr.size(), CV_32F), b(bgr.size(), CV_32F), l8;
  BgrToLab(bgr, &l, &a, &b, &l8);
  cv::Mat ref;
  cv::cvtColor(bgr, ref, cv::COLOR_BGR2Lab);
  std::vector<cv::Mat> planes;
  cv::split(ref, planes);
  const cv::Mat ours[3] = {l, a, b};
  for (int c = 0; c < 3; ++c) {
    cv::Mat r;
    planes[c].convertTo(r, CV_32F);
    EXPECT_LE(cv::norm(ours[c], r, cv::NORM_INF), 2.5) << "channel " << c;
  }
  EXPECT_EQ(l8.at<uint8_t>(0, 1), 255);
  EXPECT_EQ(l8.at<uint8_t>(0, 0), 0);
}

}  // namespace
}  // namespace survey::classify
