// Binary morphology (morphology.h) against cv::morphologyEx on random 0/255
// masks: every op, discs, rectangles and crosses from 1 to 25 pixels, masks
// from one pixel to several words wide (widths on and off word boundaries;
// under 7 pixels across OpenCV itself is called),
// elements larger than the mask, sparse and dense masks, and the borders.
#include "survey/roads/morphology.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <string>

namespace survey::roads {
namespace {

cv::Mat RandomMask(cv::RNG& rng, int rows, int cols, double density) {
  cv::Mat noise(rows, cols, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat mask = noise < density;
  // Some blocks, so openings keep something and closings fill something.
  for (int k = 0; k < 3; ++k) {
    const cv::Point p(rng.uniform(0, cols), rng.uniform(0, rows));
    const cv::Size s(rng.uniform(1, cols + 1), rng.uniform(1, rows + 1));
    cv::rectangle(mask, cv::Rect(p, s), cv::Scalar(k == 2 ? 0 : 255), cv::FILLED);
  }
  return mask;
}

TEST(MorphologyBinary, EqualsOpenCv) {
  cv::RNG rng(20261215);
  const cv::MorphTypes ops[] = {cv::MORPH_DILATE, cv::MORPH_ERODE, cv::MORPH_CLOSE, cv::MORPH_OPEN};
  const cv::MorphShapes shapes[] = {cv::MORPH_ELLIPSE, cv::MORPH_RECT, cv::MORPH_CROSS};
  const cv::Size sizes[] = {{1, 1}, {7, 3}, {63, 5}, {64, 9}, {65, 30}, {130, 41}, {512, 384}};
  int compared = 0, differing_from_input = 0;
  for (const cv::Size size : sizes) {
    for (double density : {0.05, 0.5, 0.95}) {
      const cv::Mat mask = RandomMask(rng, size.height, size.width, density);
      for (const cv::MorphShapes shape : shapes) {
        for (int diameter : {1, 3, 5, 7, 11, 25}) {
          const cv::Mat kernel = cv::getStructuringElement(shape, cv::Size(diameter, diameter));
          for (const cv::MorphTypes op : ops) {
            cv::Mat expected, got;
            cv::morphologyEx(mask, expected, op, kernel);
            MorphologyBinary(mask, op, kernel, &got);
            ASSERT_EQ(got.size(), mask.size());
            ASSERT_EQ(got.type(), CV_8UC1);
            const std::string what = "op " + std::to_string(op) + " shape " +
                                     std::to_string(shape) + " diameter " +
                                     std::to_string(diameter) + " size " +
                                     std::to_string(size.width) + "x" + std::to_string(size.height);
            ASSERT_EQ(cv::countNonZero(got != expected), 0) << what;
            ++compared;
            differing_from_input += cv::countNonZero(got != mask) > 0;
          }
        }
      }
    }
  }
  EXPECT_EQ(compared, 7 * 3 * 3 * 6 * 4);
  // The comparisons are not all of identities.
  EXPECT_GT(differing_from_input, compared / 2);
}

TEST(MorphologyBinary, InPlaceAndOtherElements) {
  cv::RNG rng(7);
  const cv::Mat mask = RandomMask(rng, 50, 70, 0.3);
  // Not centred rows: OpenCV's own code does it, with the same result.
  cv::Mat odd = cv::Mat::zeros(3, 5, CV_8UC1);
  odd.at<uint8_t>(0, 4) = 1;
  odd.at<uint8_t>(1, 2) = 1;
  cv::Mat expected, got = mask.clone();
  cv::morphologyEx(mask, expected, cv::MORPH_DILATE, odd);
  MorphologyBinary(got, cv::MORPH_DILATE, odd, &got);
  EXPECT_EQ(cv::countNonZero(got != expected), 0);
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9));
  got = mask.clone();
  cv::morphologyEx(mask, expected, cv::MORPH_OPEN, disc);
  MorphologyBinary(got, cv::MORPH_OPEN, disc, &got);
  EXPECT_EQ(cv::countNonZero(got != expected), 0);
}

// Any non-zero byte is set (the packing into bits reads every bit of it).
TEST(MorphologyBinary, AnyNonZeroValueIsSet) {
  cv::RNG rng(11);
  const cv::Mat mask = RandomMask(rng, 61, 203, 0.4);
  cv::Mat values(mask.size(), CV_8UC1);
  rng.fill(values, cv::RNG::UNIFORM, 1, 256);
  values.setTo(0, mask == 0);  // 1..255 where set
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9));
  for (const cv::MorphTypes op : {cv::MORPH_DILATE, cv::MORPH_ERODE, cv::MORPH_CLOSE}) {
    cv::Mat expected, got;
    cv::morphologyEx(mask, expected, op, disc);
    MorphologyBinary(values, op, disc, &got);
    EXPECT_EQ(cv::countNonZero(got != expected), 0) << op;
  }
}

}  // namespace
}  // namespace survey::roads
