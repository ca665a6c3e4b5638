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

namespace survey::eval {
namespace {

// Two lines running through the same two vertices (100, 0) -> (103, 0), as
// SpaceNet Vegas img0's features 7 and 20 do over 2.55 m.
const std::vector<Polyline> kSharedSegment = {
    {Vec2(0, 0), Vec2(100, 0), Vec2(103, 0), Vec2(200, 0)},
    {Vec2(100, 100), Vec2(100, 0), Vec2(103, 0)}};

int EdgesBetween(const RoadGraph& g, const Vec2& a, const Vec2& b) {
  int n = 0;
  for (const RoadGraph::Edge& e : g.edges) {
    const Vec2& p = g.nodes_m[e.from];
    const Vec2& q = g.nodes_m[e.to];
    if (((p - a).norm() < 1e-9 && (q - b).norm() < 1e-9) ||
        ((p - b).norm() < 1e-9 && (q - a).norm() < 1e-9)) {
      ++n;
    }
  }
  return n;
}

TEST(RoadGraph, DuplicateEdgesKeptOneOrRemoved) {
  const Vec2 a(100, 0), b(103, 0);
  const RoadGraph all = BuildRoadGraph(kSharedSegment, 1.0, DuplicateEdges::kKeepAll);
  EXPECT_EQ(EdgesBetween(all, a, b), 2);
  EXPECT_EQ(all.removed_duplicates, 0);
  EXPECT_NEAR(all.TotalLengthM(), 200.0 + 100.0 + 3.0, 1e-9);

  const RoadGraph one = BuildRoadGraph(kSharedSegment, 1.0, DuplicateEdges::kKeepOne);
  EXPECT_EQ(EdgesBetween(one, a, b), 1);
  EXPECT_EQ(one.removed_duplicates, 1);
  EXPECT_NEAR(one.TotalLengthM(), 300.0, 1e-9);
  // (103, 0) keeps its node although it now joins only two edges.
  EXPECT_EQ(one.nodes_m.size(), all.nodes_m.size());

  const RoadGraph none = BuildRoadGraph(kSharedSegment, 1.0, DuplicateEdges::kRemoveAll);
  EXPECT_EQ(EdgesBetween(none, a, b), 0);
  EXPECT_EQ(none.removed_duplicates, 2);
  EXPECT_NEAR(none.TotalLengthM(), 297.0, 1e-9);
  EXPECT_EQ(none.nodes_m.size(), all.nodes_m.size());
  // The junction derivation's graph (the default) keeps both copies.
  EXPECT_EQ(BuildRoadGraph(kSharedSegment, 1.0).edges.size(), all.edges.size());
}

TEST(RoadGraph, OnlyExactCopiesAreDuplicates) {
  // The second line's vertices are 0.3 m off: joined into the same nodes by
  // the 1 m snap, but not identical input geometry, so not a duplicate (the
  // reference would not even connect them).
  const std::vector<Polyline> near = {{Vec2(0, 0), Vec2(100, 0), Vec2(103, 0), Vec2(200, 0)},
                                      {Vec2(100, 100), Vec2(100, 0.3), Vec2(103, 0.3)}};
  const RoadGraph g = BuildRoadGraph(near, 1.0, DuplicateEdges::kRemoveAll);
  EXPECT_EQ(g.removed_duplicates, 0);
  // Reversed copies are duplicates, segment by segment: (50, 10) is a shared
  // vertex, so each line is two edges, and it stays a node.
  const std::vector<Polyline> reversed = {{Vec2(0, 0), Vec2(50, 10), Vec2(100, 0)},
                                          {Vec2(100, 0), Vec2(50, 10), Vec2(0, 0)}};
  const RoadGraph one = BuildRoadGraph(reversed, 1.0, DuplicateEdges::kKeepOne);
  EXPECT_EQ(one.removed_duplicates, 2);
  ASSERT_EQ(one.edges.size(), 2u);
  for (const RoadGraph::Edge& e : one.edges) EXPECT_NE(e.from, e.to);  // no loop of copies
  EXPECT_NEAR(one.TotalLengthM(), PolylineLength(reversed[0]), 1e-9);
  const RoadGraph none = BuildRoadGraph(reversed, 1.0, DuplicateEdges::kRemoveAll);
  EXPECT_TRUE(none.edges.empty());
  EXPECT_TRUE(none.nodes_m.empty());  // nodes left without edges are dropped
}

}  // namespace
}  // namespace survey::eval
