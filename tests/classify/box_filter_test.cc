// The box filter (box_filter.h) against cv::boxFilter (normalised,
// BORDER_REFLECT) bit for bit: random images with large and small values,
// kernel sizes 3 to 11, sizes on and off the four-column stride, images
// smaller than the kernel, and a reused output.
#include "survey/classify/box_filter.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "survey/util/error.h"

#include "isa_support.h"
#include "mat_support.h"

namespace survey::classify {
namespace {

// Once per kernel version (survey/util/isa.h).
class BoxFilterKernels : public testing::IsaTest {};

TEST_P(BoxFilterKernels, EqualOpenCv) {
  cv::RNG rng(99);
  int compared = 0;
  const cv::Size sizes[] = {{2, 2}, {5, 40}, {13, 11}, {64, 48}, {129, 97}, {512, 384}};
  for (const cv::Size size : sizes) {
    for (int k : {3, 5, 7, 9, 11}) {
      for (double range : {1.0, 1e7}) {
        cv::Mat src(size, CV_32FC1);
        rng.fill(src, cv::RNG::UNIFORM, 0.0, range);
        cv::Mat expected, got;
        cv::boxFilter(
            src, expected, CV_32F, cv::Size(k, k), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
        BoxFilterReflect(src, k, &got);
        EXPECT_TRUE(testing::BitIdentical(got, expected))
            << size.width << "x" << size.height << " k " << k;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 60);
}
SURVEY_ISA_TEST_SUITE(BoxFilterKernels);

TEST(BoxFilterReflect, ReusesTheOutputAndRefusesInPlace) {
  cv::Mat src(30, 40, CV_32FC1);
  cv::randu(src, 0.0, 100.0);
  cv::Mat out(30, 40, CV_32FC1, cv::Scalar(-1.0f));
  const void* data = out.data;
  BoxFilterReflect(src, 5, &out);
  EXPECT_EQ(out.data, data);
  cv::Mat expected;
  cv::boxFilter(src, expected, CV_32F, cv::Size(5, 5), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  EXPECT_TRUE(testing::BitIdentical(out, expected));
  EXPECT_THROW(BoxFilterReflect(src, 5, &src), Error);
  EXPECT_THROW(BoxFilterReflect(src, 4, &out), Error);
}

}  // namespace
}  // namespace survey::classify
