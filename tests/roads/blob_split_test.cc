// Road strips inside wide blobs (blob_split.h) on drawn masks with exact
// expected outcomes: a road along a lot keeps the road and not the lot, a
// wide straight road is kept whole, a square lot gives nothing, a divided
// road loses its median; the same metric geometry at 1 m and 0.5 m pixels.
#include "survey/roads/blob_split.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "survey/util/error.h"

namespace survey::roads {
namespace {

// A 400 m x 400 m frame of pixels px_m wide, all non-road.
cv::Mat Frame(double px_m) {
  const int n = static_cast<int>(std::lround(400.0 / px_m));
  return cv::Mat::zeros(n, n, CV_8UC1);
}

// Fills the rectangle [x0, x1] x [y0, y1] (metres) on `mask`.
void Fill(cv::Mat* mask, double px_m, double x0, double y0, double x1, double y1) {
  cv::rectangle(
      *mask,
      cv::Point(static_cast<int>(std::lround(x0 / px_m)), static_cast<int>(std::lround(y0 / px_m))),
      cv::Point(static_cast<int>(std::lround(x1 / px_m)) - 1,
                static_cast<int>(std::lround(y1 / px_m)) - 1),
      cv::Scalar(255),
      cv::FILLED);
}

int Count(const cv::Mat& a, const cv::Mat& b) { return cv::countNonZero(a & b); }

class BlobSplit : public ::testing::TestWithParam<double> {};

TEST_P(BlobSplit, RoadAlongALotKeepsTheRoadOnly) {
  const double px = GetParam();
  // A 10 m street across the frame; a 50 m x 30 m lot on its south side.
  cv::Mat road = Frame(px), street = Frame(px), lot = Frame(px);
  Fill(&street, px, 0, 195, 400, 205);
  Fill(&lot, px, 170, 205, 220, 235);
  road = street | lot;
  const cv::Mat strips = FindRoadStrips(road, lot | street, px, StripOptions{});
  // All of the street (its ends at the frame's border, so nothing is lost
  // to the averaging there), none of the lot.
  EXPECT_EQ(Count(strips, street), cv::countNonZero(street));
  EXPECT_EQ(Count(strips, lot), 0);
}

TEST_P(BlobSplit, WideStraightRoadIsOneStrip) {
  const double px = GetParam();
  // A 30 m road at 20 deg across the whole frame: wider than a road for the
  // blob test (24 m), but 6 times as long as wide.
  cv::Mat road = Frame(px);
  const double c = 200.0 / px, half = 300.0 / px;
  const cv::RotatedRect band(
      cv::Point2f(c, c), cv::Size2f(2 * half, 30.0 / px), static_cast<float>(-20.0));
  cv::Point2f corners[4];
  band.points(corners);
  std::vector<cv::Point> poly;
  for (const cv::Point2f& p : corners) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::fillConvexPoly(road, poly, cv::Scalar(255));
  const cv::Mat strips = FindRoadStrips(road, road, px, StripOptions{});
  // Where the road leaves the frame its profiles across run into the frame's
  // border and are not bounded: score the road 60 m or more inside. Seen
  // 2.5 deg askew (the nearest of the 16 directions is 22.5 deg), the
  // averaged fraction softens the edges over 100 m x sin(2.5 deg) = 4.4 m:
  // the strip is the road's middle 80 % at least, and all of its middle.
  cv::Mat inner = Frame(px);
  Fill(&inner, px, 60, 60, 340, 340);
  cv::Mat core = Frame(px);
  const cv::RotatedRect middle(
      cv::Point2f(c, c), cv::Size2f(2 * half, 20.0 / px), static_cast<float>(-20.0));
  middle.points(corners);
  poly.clear();
  for (const cv::Point2f& p : corners) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::fillConvexPoly(core, poly, cv::Scalar(255));
  core &= inner;
  inner &= road;
  EXPECT_GE(Count(strips, inner), 0.8 * cv::countNonZero(inner));
  EXPECT_EQ(Count(strips, core), cv::countNonZero(core));
  EXPECT_EQ(cv::countNonZero(strips & ~road), 0);
}

TEST_P(BlobSplit, SquareLotIsNoStrip) {
  const double px = GetParam();
  cv::Mat road = Frame(px);
  Fill(&road, px, 150, 150, 250, 250);  // 100 m x 100 m
  EXPECT_EQ(cv::countNonZero(FindRoadStrips(road, road, px, StripOptions{})), 0);
  // A lot of bays between planted islands: 30 m x 100 m bays are road-wide
  // and bounded, but only 3.3 times as long as wide (min_elongation 6).
  cv::Mat bays = road.clone(), islands = Frame(px);
  Fill(&islands, px, 180, 150, 183, 250);
  Fill(&islands, px, 213, 150, 216, 250);
  bays.setTo(0, islands);
  EXPECT_EQ(cv::countNonZero(FindRoadStrips(bays, bays, px, StripOptions{})), 0);
}

TEST_P(BlobSplit, DividedRoadLosesItsMedian) {
  const double px = GetParam();
  // Two 12 m carriageways across the frame, between them a 3 m median the
  // classifier sees in 4 m pieces every 8 m (half of it non-road).
  cv::Mat road = Frame(px), median = Frame(px);
  Fill(&road, px, 0, 185, 400, 212);
  Fill(&median, px, 0, 197, 400, 200);
  for (double x = 0; x < 400; x += 8) {
    cv::Mat piece = Frame(px);
    Fill(&piece, px, x, 197, x + 4, 200);
    road.setTo(0, piece);
  }
  const cv::Mat strips = FindRoadStrips(road, road, px, StripOptions{});
  EXPECT_EQ(Count(strips, median), 0);
  EXPECT_EQ(cv::countNonZero(strips), cv::countNonZero(road & ~median));
}

INSTANTIATE_TEST_SUITE_P(PixelSizes, BlobSplit, ::testing::Values(1.0, 0.5));

TEST(BlobSplitOptions, CheckNamesTheOption) {
  StripOptions o;
  o.edge_fractions = {0.9, 1.2};
  EXPECT_THROW(o.Check(), OptionError);
  o = StripOptions{};
  o.clean_fraction = 0.85;  // below the highest edge fraction
  EXPECT_THROW(o.Check(), OptionError);
  o = StripOptions{};
  o.min_width_m = 50.0;  // above max_width_m
  EXPECT_THROW(o.Check(), OptionError);
  EXPECT_NO_THROW(StripOptions{}.Check());
}

}  // namespace
}  // namespace survey::roads
