// The named steps of FilterRoads (roads/filter.h): the blob cut, hole
// filling and dropping the road labels of what was not kept, each on a
// hand-drawn mask at 0.5 m.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "survey/classify/classes.h"
#include "survey/roads/filter.h"

namespace survey::roads {
namespace {

constexpr double kGsd = 0.5;

// 400 x 400 px (200 m): a 10 m wide road along row 100 and a 60 x 60 m lot
// fused to it below.
cv::Mat RoadWithLot() {
  cv::Mat m(400, 400, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, {0, 90}, {399, 109}, cv::Scalar(255), -1);
  cv::rectangle(m, {150, 110}, {269, 229}, cv::Scalar(255), -1);
  return m;
}

TEST(FilterSteps, CutWideBlobsRemovesTheLotKeepsTheRoad) {
  cv::Mat road = RoadWithLot();
  const cv::Mat before = road.clone();
  const cv::Mat blobs = CutWideBlobs(kGsd, FilterOptions{}, &road);
  ASSERT_EQ(blobs.size(), road.size());
  EXPECT_EQ(blobs.at<uint8_t>(170, 210), 255) << "the lot's centre is a blob";
  EXPECT_EQ(road.at<uint8_t>(170, 210), 0) << "and leaves the road mask";
  EXPECT_EQ(road.at<uint8_t>(100, 20), 255) << "the road far from the lot stays";
  EXPECT_EQ(blobs.at<uint8_t>(100, 20), 0);
  // Only road pixels are cut, and each cut pixel leaves the mask.
  EXPECT_EQ(cv::countNonZero(blobs & ~before), 0);
  EXPECT_EQ(cv::countNonZero(blobs & road), 0);
  EXPECT_EQ(cv::countNonZero(before), cv::countNonZero(road) + cv::countNonZero(blobs));
}

TEST(FilterSteps, CutWideBlobsKeepsAnElongatedWideRegion) {
  // 30 m wide (wider than max_road_width_m 24) but 180 m long: a wide road.
  cv::Mat road(400, 400, CV_8UC1, cv::Scalar(0));
  cv::rectangle(road, {20, 170}, {379, 229}, cv::Scalar(255), -1);
  const cv::Mat blobs = CutWideBlobs(kGsd, FilterOptions{}, &road);
  EXPECT_EQ(cv::countNonZero(blobs), 0);
}

TEST(FilterSteps, FillSmallHolesFillsOnlySmallInnerHolesOutsideBlobs) {
  cv::Mat road(200, 200, CV_8UC1, cv::Scalar(255));
  cv::rectangle(road, {20, 20}, {29, 29}, cv::Scalar(0), -1);      // 25 m2: filled
  cv::rectangle(road, {60, 60}, {89, 89}, cv::Scalar(0), -1);      // 225 m2: kept
  cv::rectangle(road, {0, 120}, {9, 129}, cv::Scalar(0), -1);      // on the frame: kept
  cv::rectangle(road, {150, 150}, {159, 159}, cv::Scalar(0), -1);  // small, but a blob
  cv::Mat blobs(road.size(), CV_8UC1, cv::Scalar(0));
  cv::rectangle(blobs, {150, 150}, {159, 159}, cv::Scalar(255), -1);
  cv::Mat with_blobs = road.clone();
  FillSmallHoles(kGsd, 60.0, blobs, &with_blobs);
  EXPECT_EQ(with_blobs.at<uint8_t>(25, 25), 255);
  EXPECT_EQ(with_blobs.at<uint8_t>(75, 75), 0);
  EXPECT_EQ(with_blobs.at<uint8_t>(125, 5), 0);
  EXPECT_EQ(with_blobs.at<uint8_t>(155, 155), 0);
  cv::Mat off = road.clone();
  FillSmallHoles(kGsd, 0.0, blobs, &off);
  EXPECT_EQ(cv::countNonZero(off != road), 0) << "max_hole_m2 0: unchanged";
}

TEST(FilterSteps, DropUnkeptRoadLabelsMakesThemBackground) {
  // 37 columns: the 16-pixel blocks and the tail.
  cv::Mat labels(3, 37, CV_8UC1, cv::Scalar(classify::kRoad));
  labels.at<uint8_t>(0, 0) = classify::kWater;
  labels.at<uint8_t>(2, 36) = classify::kWater;
  cv::Mat kept(labels.size(), CV_8UC1, cv::Scalar(0));
  kept.colRange(10, 20).setTo(255);
  kept.at<uint8_t>(1, 36) = 255;
  DropUnkeptRoadLabels(kept, &labels);
  for (int y = 0; y < labels.rows; ++y) {
    for (int x = 0; x < labels.cols; ++x) {
      const bool water = (y == 0 && x == 0) || (y == 2 && x == 36);
      const bool road = kept.at<uint8_t>(y, x) != 0;
      const int want = water ? classify::kWater : road ? classify::kRoad : classify::kBackground;
      EXPECT_EQ(labels.at<uint8_t>(y, x), want) << x << "," << y;
    }
  }
}

}  // namespace
}  // namespace survey::roads
