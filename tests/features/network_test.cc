#include "survey/features/network.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "survey/roads/graph.h"
#include "survey/roads/thinning.h"

namespace survey::features {
namespace {

RoadNetwork Describe(const cv::Mat& mask, bool correct, double gsd_m = 0.5) {
  roads::RoadGraph g = roads::BuildRoadGraph(roads::Thin(mask));
  roads::PruneSpurs(&g, 10.0 / gsd_m, 20.0 / gsd_m);
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_3);
  raster::GeoTransform t;  // north up, y map = -y pixel
  t.gt = {0.0, gsd_m, 0.0, 0.0, 0.0, -gsd_m};
  DescribeOptions o;
  o.correct_junctions = correct;
  return DescribeNetwork(g, dist, t, gsd_m, o);
}

TEST(Network, TeeCorrectionReducesCentroidOffset) {
  // Through road along y = 99.5 (pixel centres), stem down from it at
  // x = 199.5; 24 px (12 m) wide roads with 16 px (8 m) kerb fillets at the
  // two inner corners, as real junctions have. The medial axis of such a T
  // meets the stem well below the crossing of the centrelines.
  cv::Mat m(400, 400, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, {0, 88}, {399, 111}, cv::Scalar(255), -1);
  cv::rectangle(m, {188, 100}, {211, 399}, cv::Scalar(255), -1);
  const int r = 16;
  cv::rectangle(m, {188 - r, 112}, {187, 111 + r}, cv::Scalar(255), -1);
  cv::circle(m, {188 - r, 112 + r}, r, cv::Scalar(0), -1);
  cv::rectangle(m, {212, 112}, {211 + r, 111 + r}, cv::Scalar(255), -1);
  cv::circle(m, {211 + r, 112 + r}, r, cv::Scalar(0), -1);
  const cv::Point2d truth(199.5, 99.5);
  RoadNetwork raw = Describe(m, false), fixed = Describe(m, true);
  ASSERT_EQ(raw.intersections.size(), 1u);
  ASSERT_EQ(fixed.intersections.size(), 1u);
  const double raw_error = cv::norm(raw.intersections[0].position_px - truth);
  const double fixed_error = cv::norm(fixed.intersections[0].position_px - truth);
  std::printf(
      "T-junction centroid offset: skeleton %.2f px, corrected %.2f px\n", raw_error, fixed_error);
  EXPECT_GT(raw_error, 2.0) << "the medial axis meets the stem below the crossing";
  EXPECT_LT(fixed_error, 1.5);
  EXPECT_LT(fixed_error, 0.5 * raw_error);
  // Azimuths: east 90, south 180, west 270 (map north = up the image),
  // within the 1-2 degrees a one-pixel skeleton of an even-width road allows
  // (it steps between the two middle columns).
  const auto& az = fixed.intersections[0].branch_azimuths_deg;
  ASSERT_EQ(az.size(), 3u);
  EXPECT_NEAR(az[0], 90.0, 2.0);
  EXPECT_NEAR(az[1], 180.0, 2.0);
  EXPECT_NEAR(az[2], 270.0, 2.0);
  EXPECT_NEAR(fixed.intersections[0].angle_gaps_deg[2], 180.0, 3.0);
  for (double w : fixed.intersections[0].branch_widths_m) EXPECT_NEAR(w, 12.0, 1.5);
}

TEST(Network, CrossStaysPutAndRoadsCarryNodes) {
  cv::Mat m(400, 400, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, {0, 190}, {399, 209}, cv::Scalar(255), -1);
  cv::rectangle(m, {190, 0}, {209, 399}, cv::Scalar(255), -1);
  RoadNetwork net = Describe(m, true);
  ASSERT_EQ(net.intersections.size(), 1u);
  EXPECT_LT(cv::norm(net.intersections[0].position_px - cv::Point2d(199.5, 199.5)), 1.5);
  EXPECT_EQ(net.intersections[0].n_branches, 4);
  ASSERT_EQ(net.roads.size(), 4u);
  for (const auto& r : net.roads) {
    EXPECT_GE(r.nodes_px.size(), 2u);
    EXPECT_NEAR(r.width_m, 10.0, 1.5);
    EXPECT_EQ(r.from_intersection == 0 || r.to_intersection == 0, true);
  }
}

TEST(Network, AzimuthConvention) {
  EXPECT_DOUBLE_EQ(AzimuthDeg(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(1, 0), 90.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(0, -1), 180.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(-1, 0), 270.0);
}

}  // namespace
}  // namespace survey::features
