// Road graphs from centrelines and the junctions derived from them.
#include "survey/eval/road_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace survey::eval {
namespace {

void ExpectPlusJunction(const RoadGraph& g, const Vec2& centre, double tolerance_m) {
  const std::vector<Junction> junctions = DeriveJunctions(g, 10.0);
  ASSERT_EQ(junctions.size(), 1u);
  const Junction& j = junctions[0];
  EXPECT_NEAR((j.position_m - centre).norm(), 0.0, tolerance_m);
  EXPECT_EQ(j.n_branches, 4);
  ASSERT_EQ(j.branch_azimuths_deg.size(), 4u);
  // Sorted in [0, 360): the north branch may come last as 359.9x.
  for (double expected : {0.0, 90.0, 180.0, 270.0}) {
    double best = 180.0;
    for (double a : j.branch_azimuths_deg) best = std::min(best, AngleDifferenceDeg(a, expected));
    EXPECT_LT(best, 0.5) << expected;
  }
}

TEST(RoadGraph, PlusWithSharedVertex) {
  const RoadGraph g = BuildRoadGraph(
      {{Vec2(-100, 0), Vec2(0, 0), Vec2(100, 0)}, {Vec2(0, -100), Vec2(0, 0), Vec2(0, 100)}}, 1.0);
  EXPECT_EQ(g.nodes_m.size(), 5u);
  EXPECT_EQ(g.edges.size(), 4u);
  EXPECT_NEAR(g.TotalLengthM(), 400.0, 1e-9);
  ExpectPlusJunction(g, Vec2(0, 0), 1e-12);
}

TEST(RoadGraph, PlusFromFourArmsWithJitteredEnds) {
  // Four arms whose inner ends lie within 1 m of each other merge into one
  // node at their mean; the branch chords over 10 m stay within 0.5 deg.
  const RoadGraph g = BuildRoadGraph({{Vec2(0.2, 0.1), Vec2(0, 100)},
                                      {Vec2(-0.1, 0.2), Vec2(100, 0)},
                                      {Vec2(0.1, -0.2), Vec2(0, -100)},
                                      {Vec2(-0.2, -0.1), Vec2(-100, 0)}},
                                     1.0);
  EXPECT_EQ(g.nodes_m.size(), 5u);
  ExpectPlusJunction(g, Vec2(0, 0), 0.01);
}

TEST(RoadGraph, CrossingWithoutVertexIsABridge) {
  const RoadGraph g =
      BuildRoadGraph({{Vec2(-100, 0), Vec2(100, 0)}, {Vec2(0, -100), Vec2(0, 100)}}, 1.0);
  EXPECT_EQ(g.nodes_m.size(), 4u);
  EXPECT_EQ(g.edges.size(), 2u);
  EXPECT_TRUE(DeriveJunctions(g, 10.0).empty());
}

TEST(RoadGraph, EndNearASegmentMakesATee) {
  // The stem ends 0.6 m from the through road: within the 1 m snap it is cut
  // there, and the node is the mean of (0, 0.6) and (0, 0).
  const RoadGraph g =
      BuildRoadGraph({{Vec2(-100, 0), Vec2(100, 0)}, {Vec2(0, 0.6), Vec2(0, 100)}}, 1.0);
  const std::vector<Junction> junctions = DeriveJunctions(g, 10.0);
  ASSERT_EQ(junctions.size(), 1u);
  EXPECT_NEAR(junctions[0].position_m.x(), 0.0, 1e-9);
  EXPECT_NEAR(junctions[0].position_m.y(), 0.3, 1e-9);
  EXPECT_EQ(junctions[0].n_branches, 3);
  ASSERT_EQ(junctions[0].branch_azimuths_deg.size(), 3u);
  // The through road's halves now run straight from (+-100, 0) to (0, 0.3):
  // their azimuths are 90 + atan(0.3 / 100) and 270 - atan(0.3 / 100).
  const double tilt_deg = std::atan2(0.3, 100.0) * 180.0 / M_PI;
  EXPECT_NEAR(junctions[0].branch_azimuths_deg[0], 0.0, 1e-9);
  EXPECT_NEAR(junctions[0].branch_azimuths_deg[1], 90.0 + tilt_deg, 1e-9);
  EXPECT_NEAR(junctions[0].branch_azimuths_deg[2], 270.0 - tilt_deg, 1e-9);
  // 1.5 m away it stays a dead end.
  const RoadGraph h =
      BuildRoadGraph({{Vec2(-100, 0), Vec2(100, 0)}, {Vec2(0, 1.5), Vec2(0, 100)}}, 1.0);
  EXPECT_TRUE(DeriveJunctions(h, 10.0).empty());
}

TEST(RoadGraph, ChainsMergeAndDenseLinesSurvive) {
  // Two pieces end to end are one edge.
  RoadGraph g = BuildRoadGraph({{Vec2(0, 0), Vec2(50, 0)}, {Vec2(50, 0), Vec2(100, 0)}}, 1.0);
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.nodes_m.size(), 2u);
  EXPECT_NEAR(g.edges[0].length_m, 100.0, 1e-9);
  // A line with vertices every 0.3 m (closer than the snap) is not collapsed.
  Polyline dense;
  for (int i = 0; i <= 100; ++i) dense.emplace_back(0.3 * i, 0.0);
  g = BuildRoadGraph({dense}, 1.0);
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_NEAR(g.edges[0].length_m, 30.0, 1e-9);
  EXPECT_EQ(g.edges[0].points_m.size(), 101u);
  // A line shorter than the snap distance disappears.
  EXPECT_TRUE(BuildRoadGraph({{Vec2(0, 0), Vec2(0.5, 0)}}, 1.0).edges.empty());
}

TEST(RoadGraph, ClosedRingIsOneLoop) {
  const RoadGraph g =
      BuildRoadGraph({{Vec2(0, 0), Vec2(100, 0), Vec2(100, 100), Vec2(0, 100), Vec2(0, 0)}}, 1.0);
  ASSERT_EQ(g.edges.size(), 1u);
  ASSERT_EQ(g.nodes_m.size(), 1u);
  EXPECT_EQ(g.edges[0].from, g.edges[0].to);
  EXPECT_EQ(g.Degree(0), 2);
  EXPECT_NEAR(g.edges[0].length_m, 400.0, 1e-9);
  EXPECT_TRUE(DeriveJunctions(g, 10.0).empty());
}

TEST(RoadGraph, LollipopJunction) {
  // A line that ends on its own start, 200 m further along (a cul-de-sac
  // loop): its start is within snap of its own far vertex, so it is a
  // 3-branch junction (the stem and both ends of the loop).
  const RoadGraph g = BuildRoadGraph(
      {{Vec2(0, -50), Vec2(0, 0), Vec2(50, 0), Vec2(50, 50), Vec2(0, 50), Vec2(0, 0.5)}}, 1.0);
  const std::vector<Junction> junctions = DeriveJunctions(g, 10.0);
  ASSERT_EQ(junctions.size(), 1u);
  EXPECT_EQ(junctions[0].n_branches, 3);
}

}  // namespace
}  // namespace survey::eval
