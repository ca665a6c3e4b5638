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

// A textured frame whose size is not a multiple of the vector width.
raster::Image Noise(int w, int h) {
  raster::Image im;
  im.layout = raster::BandLayout::kRgb;
  im.colour = cv::Mat(h, w, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(im.colour, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(im.colour, im.colour, cv::Size(0, 0), 1.2);
  im.valid = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  return im;
}

// Rows handed out in any order equal the planes of Compute() (the column sums
// of the local variance slide only between consecutive rows).
TEST(Features, RowsInAnyOrderEqualPlanes) {
  const raster::Image im = Noise(203, 77);
  FeatureExtractor fx(FeatureOptions{});
  FeatureStack s;
  fx.Compute(im, 0.3, &s);
  fx.Prepare(im, 0.3);
  ASSERT_EQ(static_cast<int>(fx.names().size()), s.size());
  std::vector<std::vector<float>> row(s.size(), std::vector<float>(im.colour.cols));
  std::vector<float*> dst;
  for (auto& r : row) dst.push_back(r.data());
  for (int r : {40, 0, 76, 75, 74, 13, 14, 15, 16, 3}) {
    fx.ComputeRow(r, dst.data());
    for (int k = 0; k < s.size(); ++k) {
      for (int x = 0; x < im.colour.cols; ++x) {
        ASSERT_EQ(row[k][x], s.planes[k].at<float>(r, x)) << s.names[k] << " row " << r;
      }
    }
  }
}

// The local variance against box filters of OpenCV (the reflected borders
// included), and the Lab planes against BgrToLab.
TEST(Features, LocalVarianceAndLabAgreeWithReferences) {
  const raster::Image im = Noise(203, 77);
  FeatureExtractor fx(FeatureOptions{});
  FeatureStack s;
  fx.Compute(im, 0.3, &s);  // window 2 m / 0.3 m: 7 pixels
  cv::Mat l, a, b, l8;
  l.create(im.colour.size(), CV_32F);
  a.create(im.colour.size(), CV_32F);
  b.create(im.colour.size(), CV_32F);
  BgrToLab(im.colour, &l, &a, &b, &l8);
  EXPECT_EQ(cv::norm(l, s.planes[Index(s, "L")], cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a, s.planes[Index(s, "a")], cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(b, s.planes[Index(s, "b")], cv::NORM_INF), 0.0);
  cv::Mat mean, mean2;
  cv::boxFilter(l8, mean, CV_64F, cv::Size(7, 7), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::sqrBoxFilter(l8, mean2, CV_64F, cv::Size(7, 7), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::Mat var = mean2 - mean.mul(mean);
  cv::Mat ref;
  cv::log(cv::max(var, 0.0) + 1.0, ref);
  ref.convertTo(ref, CV_32F);
  EXPECT_LT(cv::norm(ref, s.planes[Index(s, "log_var_L")], cv::NORM_INF), 1e-3);
}

}  // namespace
}  // namespace survey::classify

namespace survey::classify {
namespace {

// A tile's features must not depend on how large the tile is: a window that
// starts on a multiple of 16 pixels (raster::TileGrid's alignment) gets the
// whole image's features away from its borders, whatever its width and
// height (odd sizes included: the pyramid levels' widths are then not the
// image's over 2^level, which cv::resize's mapping depended on).
TEST(Features, WindowOnTheAlignmentGridHasTheWholeImagesFeatures) {
  cv::Mat gray(517, 611, CV_8UC1);
  cv::RNG rng(11);
  rng.fill(gray, cv::RNG::NORMAL, 128, 40);
  cv::GaussianBlur(gray, gray, cv::Size(0, 0), 2.0);
  raster::Image whole;
  cv::cvtColor(gray, whole.colour, cv::COLOR_GRAY2BGR);
  whole.valid = cv::Mat(gray.size(), CV_8UC1, cv::Scalar(255));
  // 0.3 m: the 4 m and 8 m wavelengths (13 and 27 px) run at 1/4 and 1/8.
  FeatureExtractor fx(FeatureOptions{});
  FeatureStack all, part;
  fx.Compute(whole, 0.3, &all);
  const cv::Rect window(96, 48, 333, 301);  // odd sizes, origin on the 16 px grid
  raster::Image crop;
  crop.colour = whole.colour(window).clone();
  crop.valid = whole.valid(window).clone();
  fx.Compute(crop, 0.3, &part);
  ASSERT_EQ(all.size(), part.size());
  const int margin = 80;  // past every filter's reach from the window's borders
  const cv::Rect inner(margin, margin, window.width - 2 * margin, window.height - 2 * margin);
  for (int k = 0; k < all.size(); ++k) {
    const cv::Mat a = all.planes[k](window)(inner), b = part.planes[k](inner);
    EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 1e-5) << all.names[k];
  }
}

}  // namespace
}  // namespace survey::classify
