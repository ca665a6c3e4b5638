// The named steps of DescribeNetwork (features/network_steps.h) on
// hand-made graphs and lines.
#include "survey/features/network_steps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace survey::features {
namespace {

raster::GeoTransform NorthUp(double gsd_m) {
  raster::GeoTransform t;  // y map = -y pixel
  t.gt = {1000.0, gsd_m, 0.0, 2000.0, 0.0, -gsd_m};
  return t;
}

// A straight chain of pixels from `a` towards `b` (inclusive), one per step
// along the longer axis.
std::vector<cv::Point> Chain(cv::Point a, cv::Point b) {
  std::vector<cv::Point> out;
  const int n = std::max(std::abs(b.x - a.x), std::abs(b.y - a.y));
  for (int i = 0; i <= n; ++i) {
    out.emplace_back(a.x + (b.x - a.x) * i / n, a.y + (b.y - a.y) * i / n);
  }
  return out;
}

// A junction node 0 at `centre` with straight branches to end nodes at the
// given offsets.
roads::RoadGraph Star(cv::Point centre, const std::vector<cv::Point>& offsets) {
  roads::RoadGraph g;
  g.nodes.push_back({roads::NodeKind::kJunction, cv::Point2d(centre), {}});
  for (const cv::Point& o : offsets) {
    const int end = static_cast<int>(g.nodes.size());
    g.nodes.push_back({roads::NodeKind::kEnd, cv::Point2d(centre + o), {}});
    roads::GraphBranch b;
    b.from = 0;
    b.to = end;
    b.pixels = Chain(centre, centre + o);
    g.nodes[0].branches.push_back(static_cast<int>(g.branches.size()));
    g.nodes[end].branches.push_back(static_cast<int>(g.branches.size()));
    g.branches.push_back(b);
  }
  return g;
}

BranchLine Line(cv::Point2d mean, cv::Point2d dir, double width_m = 10.0, int road = 0) {
  BranchLine l;
  l.mean_px = mean;
  l.dir_px = dir / cv::norm(dir);
  l.width_m = width_m;
  l.road = road;
  for (int k = -2; k <= 2; ++k) l.window.push_back(mean + k * l.dir_px);
  return l;
}

TEST(NetworkSteps, IntersectionsOnlyForJunctionNodes) {
  const roads::RoadGraph g = Star({50, 50}, {{40, 0}, {0, 40}, {-40, 0}});
  RoadNetwork net;
  const std::vector<int> of = IntersectionsOfJunctions(g, NorthUp(0.5), &net);
  ASSERT_EQ(net.intersections.size(), 1u);
  EXPECT_EQ(of, (std::vector<int>{0, -1, -1, -1}));
  EXPECT_EQ(net.intersections[0].position_px, cv::Point2d(50, 50));
  // The pixel centre (50.5, 50.5) at 0.5 m.
  EXPECT_DOUBLE_EQ(net.intersections[0].position_map.x, 1025.25);
  EXPECT_DOUBLE_EQ(net.intersections[0].position_map.y, 1974.75);
}

TEST(NetworkSteps, DescribeRoadWidthIsTheMedianAndEndsAreTheIntersections) {
  roads::GraphBranch b;
  b.from = 0;
  b.to = 1;
  b.pixels = Chain({10, 20}, {90, 20});
  cv::Mat dist(40, 100, CV_32FC1, cv::Scalar(6.0f));  // 12 px wide: 6 m at 0.5 m
  dist.at<float>(20, 30) = 50.0f;                     // one outlier, not the median
  const Road r = DescribeRoad(b, 7, {3, -1}, dist, NorthUp(0.5), 0.5, {});
  EXPECT_EQ(r.id, 7);
  EXPECT_DOUBLE_EQ(r.width_m, 6.0);
  EXPECT_NEAR(r.length_m, 40.0, 0.5);
  EXPECT_EQ(r.from_intersection, 3);
  EXPECT_EQ(r.to_intersection, -1);
  EXPECT_GE(r.nodes_px.size(), 2u);
  EXPECT_EQ(r.centreline_map.size(), r.centreline_px.size());
  // Without a distance transform: width 0.
  EXPECT_EQ(DescribeRoad(b, 0, {0, 1}, cv::Mat(), NorthUp(0.5), 0.5, {}).width_m, 0.0);
}

TEST(NetworkSteps, BranchLinesPointAwayAndStartPastTheRoadWidth) {
  // East, south (image down), west arms of 60 px at 0.5 m.
  const roads::RoadGraph g = Star({100, 100}, {{60, 0}, {0, 60}, {-60, 0}});
  cv::Mat dist(200, 200, CV_32FC1, cv::Scalar(8.0f));  // 16 px = 8 m roads
  DescribeOptions o;                                   // window 5-20 m = 10-40 px of arc
  const std::vector<BranchLine> lines = BranchLines(g, 0, {100, 100}, dist, 0.5, o);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NEAR(lines[0].dir_px.x, 1.0, 1e-9);
  EXPECT_NEAR(lines[1].dir_px.y, 1.0, 1e-9);
  EXPECT_NEAR(lines[2].dir_px.x, -1.0, 1e-9);
  EXPECT_EQ(lines[1].road, 1);
  EXPECT_DOUBLE_EQ(lines[0].width_m, 8.0);
  // The window starts at 1.5 road widths (24 px), beyond the 10 px of
  // azimuth_from_m, and is 30 px long.
  EXPECT_EQ(lines[0].window.front(), cv::Point2d(124, 100));
  EXPECT_EQ(lines[0].window.back(), cv::Point2d(154, 100));
  // Without widths the window starts at azimuth_from_m.
  EXPECT_EQ(BranchLines(g, 0, {100, 100}, cv::Mat(), 0.5, o)[0].window.front(),
            cv::Point2d(110, 100));
}

TEST(NetworkSteps, ThroughLinesJoinOppositeBranches) {
  const std::vector<BranchLine> lines = {
      Line({110, 100}, {1, 0}), Line({100, 110}, {0, 1}), Line({90, 101}, {-1, 0.05})};
  const std::vector<BranchLine> out = ThroughLines(lines);
  ASSERT_EQ(out.size(), 2u);  // east + west as one, south alone
  EXPECT_EQ(out[0].window.size(), 10u);
  EXPECT_NEAR(std::abs(out[0].dir_px.x), 1.0, 0.01);
  EXPECT_EQ(out[1].mean_px, cv::Point2d(100, 110));
  // Two branches 30 degrees off opposite stay apart.
  const std::vector<BranchLine> bent = {Line({110, 100}, {1, 0}), Line({90, 105}, {-1, 0.58})};
  EXPECT_EQ(ThroughLines(bent).size(), 2u);
}

TEST(NetworkSteps, CorrectJunctionMovesATeeToItsLinesAndNoFurther) {
  // Through road along y = 100, stem along x = 100; the skeleton's junction
  // 3 px down the stem.
  const std::vector<BranchLine> tee = {
      Line({120, 100}, {1, 0}), Line({80, 100}, {-1, 0}), Line({100, 130}, {0, 1})};
  cv::Point2d p(100, 103);
  EXPECT_TRUE(CorrectJunction(tee, 0.5, 8.0, &p));
  EXPECT_NEAR(p.x, 100.0, 1e-9);
  EXPECT_NEAR(p.y, 100.0, 1e-9);
  // A move over max_correction_m is refused (3 px = 1.5 m).
  p = {100, 103};
  EXPECT_FALSE(CorrectJunction(tee, 0.5, 1.0, &p));
  EXPECT_EQ(p, cv::Point2d(100, 103));
  // Two lines, or all parallel ones, do not fix a point.
  p = {100, 103};
  EXPECT_FALSE(CorrectJunction({tee[0], tee[2]}, 0.5, 8.0, &p));
  const std::vector<BranchLine> parallel = {
      Line({120, 100}, {1, 0}), Line({80, 100}, {-1, 0}), Line({130, 101}, {1, 0})};
  EXPECT_FALSE(CorrectJunction(parallel, 0.5, 8.0, &p));
  // A line missing the junction by more than half its road width is left
  // out: with the stem 10 px (5 m) off, only the through road remains.
  const std::vector<BranchLine> off = {
      Line({120, 100}, {1, 0}), Line({80, 100}, {-1, 0}), Line({110, 130}, {0, 1}, 8.0)};
  p = {100, 103};
  EXPECT_FALSE(CorrectJunction(off, 0.5, 8.0, &p));
}

TEST(NetworkSteps, DescriptorsSortedWithCyclicGaps) {
  // West, north (image up), east-south-east lines: map azimuths 270, 0, ~116.6.
  const std::vector<BranchLine> lines = {Line({80, 100}, {-1, 0}, 6.0, 10),
                                         Line({100, 80}, {0, -1}, 7.0, 11),
                                         Line({120, 110}, {2, 1}, 8.0, 12)};
  Intersection in;
  SetBranchDescriptors(lines, NorthUp(0.5), false, &in);
  ASSERT_EQ(in.n_branches, 3);
  EXPECT_NEAR(in.branch_azimuths_deg[0], 0.0, 1e-9);
  EXPECT_NEAR(in.branch_azimuths_deg[1], 90.0 + std::atan(0.5) * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(in.branch_azimuths_deg[2], 270.0, 1e-9);
  EXPECT_EQ(in.road_ids, (std::vector<int>{11, 12, 10}));
  EXPECT_EQ(in.branch_widths_m, (std::vector<double>{7.0, 8.0, 6.0}));
  double total = 0.0;
  for (double g : in.angle_gaps_deg) total += g;
  EXPECT_NEAR(total, 360.0, 1e-9);
  EXPECT_NEAR(in.angle_gaps_deg[2], 90.0, 1e-9);  // 270 -> 360
  // In degrees of longitude at 60 N, an east step of one degree is half as
  // long as a north one: a (1, 1) degree direction is at atan(0.5).
  raster::GeoTransform geographic;
  geographic.gt = {10.0, 1e-5, 0.0, 60.0, 0.0, -1e-5};
  Intersection g;
  SetBranchDescriptors({Line({0, 0}, {1, -1})}, geographic, true, &g);
  EXPECT_NEAR(g.branch_azimuths_deg[0], std::atan(0.5) * 180.0 / M_PI, 0.01);
}

TEST(NetworkSteps, SnapRoadEndsMovesOnlyEndsAtIntersections) {
  RoadNetwork net;
  Intersection in;
  in.position_px = {5, 5};
  in.position_map = {50, 50};
  net.intersections = {in};
  Road r;
  r.centreline_px = {{4, 4}, {10, 10}, {20, 20}};
  r.centreline_map = r.centreline_px;
  r.nodes_px = {{4, 4}, {20, 20}};
  r.nodes_map = r.nodes_px;
  r.from_intersection = 0;
  r.to_intersection = -1;
  net.roads = {r, Road{}};
  SnapRoadEnds(&net);
  EXPECT_EQ(net.roads[0].centreline_px.front(), cv::Point2d(5, 5));
  EXPECT_EQ(net.roads[0].centreline_map.front(), cv::Point2d(50, 50));
  EXPECT_EQ(net.roads[0].nodes_map.front(), cv::Point2d(50, 50));
  EXPECT_EQ(net.roads[0].centreline_px[1], cv::Point2d(10, 10));
  EXPECT_EQ(net.roads[0].centreline_px.back(), cv::Point2d(20, 20));
  EXPECT_EQ(net.roads[0].nodes_px.back(), cv::Point2d(20, 20));
  EXPECT_TRUE(net.roads[1].centreline_px.empty());
}

}  // namespace
}  // namespace survey::features
