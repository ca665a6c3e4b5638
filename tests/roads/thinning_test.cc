#include "survey/roads/thinning.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include "road_masks.h"

namespace survey::roads {
namespace {

TEST(Thinning, EqualsOpenCvZhangSuen) {
  for (uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    cv::Mat m = testing::RandomRoadMask(seed);
    if (seed > 4) {
      // A width that is no multiple of 8 (nor 64), any non-zero value set.
      m = m(cv::Rect(seed, 3, 203 + 64 * (seed - 5), 281)) / 37;
    }
    cv::Mat ours = Thin(m);
    cv::Mat reference;
    // OpenCV pads nothing: compare away from the image border.
    cv::Mat padded;
    cv::copyMakeBorder(m, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
    cv::ximgproc::thinning(padded != 0, reference, cv::ximgproc::THINNING_ZHANGSUEN);
    reference = reference(cv::Rect(1, 1, m.cols, m.rows));
    EXPECT_EQ(cv::countNonZero(ours != reference), 0) << "seed " << seed;
    EXPECT_GT(cv::countNonZero(ours), 100);
  }
}

// Salt-and-pepper masks hold every 3 x 3 neighbourhood many times over, so
// each case of the bitwise conditions is compared.
TEST(Thinning, EqualsOpenCvZhangSuenOnNoise) {
  for (int seed = 0; seed < 4; ++seed) {
    cv::Mat noise(157 + 40 * seed, 131 + 64 * seed, CV_8UC1);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    const cv::Mat m = noise < 96 + 32 * seed;  // 38 % to 75 % set
    cv::Mat padded, reference;
    cv::copyMakeBorder(m, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
    cv::ximgproc::thinning(padded, reference, cv::ximgproc::THINNING_ZHANGSUEN);
    reference = reference(cv::Rect(1, 1, m.cols, m.rows));
    const cv::Mat ours = Thin(m);
    EXPECT_EQ(cv::countNonZero(ours != reference), 0) << "seed " << seed;
    EXPECT_GT(cv::countNonZero(ours), 100);
    EXPECT_LT(cv::countNonZero(ours), cv::countNonZero(m));
  }
}

TEST(Thinning, LineBecomesOnePixelWide) {
  cv::Mat m(60, 200, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, {20, 25}, {180, 34}, cv::Scalar(255), -1);
  cv::Mat s = Thin(m);
  for (int x = 40; x < 160; ++x) EXPECT_EQ(cv::countNonZero(s.col(x)), 1) << x;
  // Centred to within a pixel.
  cv::Mat col = s.col(100);
  cv::Point p;
  cv::minMaxLoc(col, nullptr, nullptr, nullptr, &p);
  EXPECT_NEAR(p.y, 29.5, 1.0);
  EXPECT_EQ(cv::countNonZero(Thin(cv::Mat::zeros(10, 10, CV_8UC1))), 0);
}

}  // namespace
}  // namespace survey::roads
