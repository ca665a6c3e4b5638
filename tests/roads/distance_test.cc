// The chamfer distance (distance.h) against cv::distanceTransform (DIST_L2,
// DIST_MASK_3) bit for bit: random masks of several densities and sizes,
// drawn roads, no background at all, no foreground at all, one pixel.
#include "survey/roads/distance.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mat_support.h"

namespace survey::roads {
namespace {

void ExpectSame(const cv::Mat& mask) {
  cv::Mat expected, got;
  cv::distanceTransform(mask, expected, cv::DIST_L2, cv::DIST_MASK_3);
  ChamferDistance(mask, &got);
  EXPECT_TRUE(testing::BitIdentical(got, expected)) << mask.cols << "x" << mask.rows;
}

TEST(ChamferDistance, EqualsOpenCv) {
  cv::RNG rng(42);
  double largest = 0.0;
  // One pixel, a row, a column, off and on the eight-byte stride, a frame.
  const cv::Size sizes[] = {{1, 1}, {9, 1}, {1, 9}, {17, 33}, {130, 70}, {1024, 768}};
  for (const cv::Size size : sizes) {
    for (double density : {0.1, 0.6, 0.97}) {
      cv::Mat noise(size, CV_32F);
      rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
      cv::Mat mask = noise < density;
      for (int k = 0; k < 6; ++k) {
        cv::line(mask,
                 cv::Point(rng.uniform(0, size.width), rng.uniform(0, size.height)),
                 cv::Point(rng.uniform(0, size.width), rng.uniform(0, size.height)),
                 cv::Scalar(255),
                 rng.uniform(1, 40));
      }
      ExpectSame(mask);
      cv::Mat d;
      ChamferDistance(mask, &d);
      double lo, hi;
      cv::minMaxLoc(d, &lo, &hi);
      largest = std::max(largest, hi);
    }
    ExpectSame(cv::Mat::zeros(size, CV_8UC1));
    ExpectSame(cv::Mat(size, CV_8UC1, cv::Scalar(255)));
  }
  // Not all trivially small distances.
  EXPECT_GT(largest, 10.0);
}

TEST(ChamferDistance, ReusesTheOutput) {
  cv::Mat mask = cv::Mat::zeros(50, 60, CV_8UC1);
  cv::rectangle(mask, cv::Rect(10, 10, 30, 20), cv::Scalar(255), cv::FILLED);
  cv::Mat d(50, 60, CV_32FC1, cv::Scalar(-1.0f));
  const void* data = d.data;
  ChamferDistance(mask, &d);
  EXPECT_EQ(d.data, data);
  cv::Mat expected;
  cv::distanceTransform(mask, expected, cv::DIST_L2, cv::DIST_MASK_3);
  EXPECT_TRUE(testing::BitIdentical(d, expected));
}

}  // namespace
}  // namespace survey::roads
