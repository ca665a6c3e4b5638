// APLS on graph pairs whose value is derived by hand.
#include "survey/eval/apls.h"

#include <gtest/gtest.h>

#include <cmath>

#include "survey/util/error.h"

namespace survey::eval {
namespace {

RoadGraph Graph(const std::vector<Polyline>& lines) { return BuildRoadGraph(lines, 1.0); }

std::vector<double> EdgePositions(const std::vector<GraphPoint>& points) {
  std::vector<double> s;
  for (const GraphPoint& p : points) {
    if (p.node < 0) s.push_back(p.s_m);
  }
  return s;
}

TEST(Apls, ControlPointScheduleFollowsTheReference) {
  // create_graph_midpoints with spacing 50: none below 37.5 m, the midpoint
  // up to 50 m, else linspace(0, L, ceil(L / 50) + 1)[1:-1].
  auto positions = [](double length) {
    return EdgePositions(ControlPoints(Graph({{Vec2(0, 0), Vec2(length, 0)}}), 50.0));
  };
  EXPECT_TRUE(positions(30.0).empty());
  EXPECT_EQ(positions(40.0), std::vector<double>({20.0}));
  EXPECT_EQ(positions(50.0), std::vector<double>({25.0}));
  EXPECT_EQ(positions(120.0), std::vector<double>({40.0, 80.0}));
  EXPECT_EQ(positions(200.0), std::vector<double>({50.0, 100.0, 150.0}));
  // Nodes come first.
  const auto cps = ControlPoints(Graph({{Vec2(0, 0), Vec2(200, 0)}}), 50.0);
  ASSERT_EQ(cps.size(), 5u);
  EXPECT_EQ(cps[0].node, 0);
  EXPECT_EQ(cps[1].node, 1);
  EXPECT_NEAR(cps[3].position_m.x(), 100.0, 1e-12);
}

TEST(Apls, IdenticalGraphsScoreOne) {
  // A 3 x 3 block grid with 100 m blocks.
  std::vector<Polyline> lines;
  for (int k = 0; k <= 3; ++k) {
    lines.push_back({Vec2(0, 100 * k), Vec2(100, 100 * k), Vec2(200, 100 * k), Vec2(300, 100 * k)});
    lines.push_back({Vec2(100 * k, 0), Vec2(100 * k, 100), Vec2(100 * k, 200), Vec2(100 * k, 300)});
  }
  const RoadGraph g = Graph(lines);
  const AplsScores s = ComputeApls(g, g, {});
  EXPECT_NEAR(s.apls, 1.0, 1e-12);
  EXPECT_NEAR(s.gt_to_prop.score, 1.0, 1e-12);
  EXPECT_NEAR(s.prop_to_gt.score, 1.0, 1e-12);
  // The 4 corners have degree 2 and are merged away: 12 nodes, 16 edges of
  // 100 m with their midpoint and 4 corner edges of 200 m with 3 points.
  EXPECT_EQ(s.gt_to_prop.control_points, 40);
  EXPECT_EQ(s.gt_to_prop.snapped, 40);
  EXPECT_EQ(s.gt_to_prop.paths, 40 * 39);
}

TEST(Apls, EmptyProposalScoresZero) {
  const RoadGraph truth = Graph({{Vec2(0, 0), Vec2(200, 0)}});
  const AplsScores s = ComputeApls(truth, RoadGraph{}, {});
  EXPECT_EQ(s.apls, 0.0);
  EXPECT_EQ(s.gt_to_prop.score, 0.0);
  EXPECT_EQ(s.gt_to_prop.paths, 20);  // every truth pair counts, each scores 0
  EXPECT_EQ(s.prop_to_gt.paths, 0);
}

TEST(Apls, GapInTheMiddle) {
  // Truth: a straight road x in [0, 200]. Control points at x = 0, 50, 100,
  // 150, 200 (nodes, then linspace(0, 200, 5)[1:-1]).
  // Proposal: [0, 50] and [150, 200] (a 100 m gap); each 50 m piece gets its
  // midpoint, so its control points are x = 0, 50, 25 and 150, 200, 175.
  //
  // gt -> prop: x = 100 is 50 m from the proposal (> 4 m): unsnapped; the
  // others snap onto proposal nodes. Of the 5 * 4 = 20 ordered pairs (all
  // >= 50 m long): 8 involve x = 100 and score 0; (0, 50), (50, 0),
  // (150, 200), (200, 150) have equal lengths and score 1; the 8 pairs across
  // the gap have no proposal path and score 0. C = 4 / 20 = 0.2.
  //
  // prop -> gt: all 6 control points lie on the truth. Only pairs connected
  // in the proposal are scored: 3 * 2 per piece = 12, all of lengths 25 or
  // 50 m equal in the truth: C = 12 / 12 = 1.
  //
  // APLS = harmonic mean = 2 * 0.2 * 1 / 1.2 = 1 / 3.
  const RoadGraph truth = Graph({{Vec2(0, 0), Vec2(200, 0)}});
  const RoadGraph prop = Graph({{Vec2(0, 0), Vec2(50, 0)}, {Vec2(150, 0), Vec2(200, 0)}});
  const AplsScores s = ComputeApls(truth, prop, {});
  EXPECT_EQ(s.gt_to_prop.control_points, 5);
  EXPECT_EQ(s.gt_to_prop.snapped, 4);
  EXPECT_EQ(s.gt_to_prop.paths, 20);
  EXPECT_NEAR(s.gt_to_prop.score, 0.2, 1e-12);
  EXPECT_EQ(s.prop_to_gt.control_points, 6);
  EXPECT_EQ(s.prop_to_gt.paths, 12);
  EXPECT_NEAR(s.prop_to_gt.score, 1.0, 1e-12);
  EXPECT_NEAR(s.apls, 1.0 / 3.0, 1e-12);
}

TEST(Apls, DetourMakesThePathLonger) {
  // Truth: x in [0, 100]; control points x = 0, 50, 100.
  // Proposal: (0, 0) -> (50, 30) -> (100, 0), length Lp = 2 sqrt(50^2 + 30^2)
  // = 116.62 m; its bend is no node, its control points are the two ends and
  // linspace(0, Lp, 4)[1:-1]: s = Lp / 3 and 2 Lp / 3, at (33.3, 20) and
  // (66.7, 20), 20 m off the truth.
  //
  // gt -> prop: (50, 0) is 25.7 m from the proposal: unsnapped. Pairs: 6;
  // the 4 with x = 50 score 0; (0, 100) both ways: 1 - (Lp - 100) / 100.
  // C1 = 2 (1 - (Lp - 100) / 100) / 6.
  // prop -> gt: 4 control points, 12 pairs, only the two ends snap:
  // (end, end) both ways score 1 - (Lp - 100) / Lp. C2 = 2 (100 / Lp) / 12.
  const double lp = 2.0 * std::hypot(50.0, 30.0);
  const double c1 = 2.0 * (1.0 - (lp - 100.0) / 100.0) / 6.0;
  const double c2 = 2.0 * (1.0 - (lp - 100.0) / lp) / 12.0;
  const RoadGraph truth = Graph({{Vec2(0, 0), Vec2(100, 0)}});
  const RoadGraph prop = Graph({{Vec2(0, 0), Vec2(50, 30), Vec2(100, 0)}});
  const AplsScores s = ComputeApls(truth, prop, {});
  EXPECT_EQ(s.gt_to_prop.snapped, 2);
  EXPECT_EQ(s.prop_to_gt.control_points, 4);
  EXPECT_EQ(s.prop_to_gt.snapped, 2);
  EXPECT_NEAR(s.gt_to_prop.score, c1, 1e-12);
  EXPECT_NEAR(s.prop_to_gt.score, c2, 1e-12);
  EXPECT_NEAR(s.apls, 2.0 * c1 * c2 / (c1 + c2), 1e-12);
  EXPECT_NEAR(s.apls, 0.18877, 1e-4);
}

TEST(Apls, SnapRadius) {
  // A copy offset sideways by 3 m: every control point snaps onto the other
  // road at the same x, so every path has the same length (APLS = 1). At 5 m
  // nothing snaps (APLS = 0).
  const RoadGraph truth = Graph({{Vec2(0, 0), Vec2(200, 0)}});
  EXPECT_NEAR(ComputeApls(truth, Graph({{Vec2(0, 3), Vec2(200, 3)}}), {}).apls, 1.0, 1e-12);
  const AplsScores far = ComputeApls(truth, Graph({{Vec2(0, 5), Vec2(200, 5)}}), {});
  EXPECT_EQ(far.apls, 0.0);
  EXPECT_EQ(far.gt_to_prop.snapped, 0);
}

TEST(Apls, MinimumPathLength) {
  // Truth [0, 40]: control points 0, 40 and the midpoint 20. With a 25 m
  // minimum only (0, 40) and (40, 0) are scored.
  const RoadGraph truth = Graph({{Vec2(0, 0), Vec2(40, 0)}});
  AplsOptions o;
  o.min_path_m = 25.0;
  EXPECT_EQ(AplsOneWay(truth, truth, o).paths, 2);
  o.min_path_m = 10.0;
  EXPECT_EQ(AplsOneWay(truth, truth, o).paths, 6);
}

TEST(Apls, SamplingIsDeterministic) {
  const RoadGraph truth = Graph({{Vec2(0, 0), Vec2(1000, 0)}});
  const RoadGraph prop = Graph({{Vec2(0, 0), Vec2(600, 0)}, {Vec2(700, 0), Vec2(1000, 0)}});
  AplsOptions o;
  o.max_control_points = 7;  // of 2 + 19
  const AplsScores a = ComputeApls(truth, prop, o);
  const AplsScores b = ComputeApls(truth, prop, o);
  EXPECT_TRUE(a.gt_to_prop.sampled);
  EXPECT_EQ(a.gt_to_prop.control_points, 7);
  EXPECT_EQ(a.apls, b.apls);
  EXPECT_GT(a.apls, 0.0);
  EXPECT_LT(a.apls, 1.0);
  o.max_control_points = 1;
  EXPECT_THROW(ComputeApls(truth, prop, o), OptionError);
}

// The reference's duplicate handling (apls.h): a truth whose two lines share
// the segment (100, 0) -> (103, 0) scores, with every copy removed, exactly
// as the truth cut there; with one copy kept, as the clean network.
TEST(Apls, DuplicateSegmentCutsTheTruthAsTheReferenceDoes) {
  const std::vector<Polyline> truth_lines = {{Vec2(0, 0), Vec2(100, 0), Vec2(103, 0), Vec2(200, 0)},
                                             {Vec2(100, 100), Vec2(100, 0), Vec2(103, 0)}};
  const std::vector<Polyline> cut_lines = {
      {Vec2(0, 0), Vec2(100, 0)}, {Vec2(103, 0), Vec2(200, 0)}, {Vec2(100, 100), Vec2(100, 0)}};
  const std::vector<Polyline> prop_lines = {{Vec2(0, 0), Vec2(200, 0)},
                                            {Vec2(100, 100), Vec2(100, 0)}};
  AplsOptions o;
  ASSERT_EQ(o.duplicates, DuplicateEdges::kRemoveAll);  // the reference's, by default
  const RoadGraph prop = BuildRoadGraph(prop_lines, 1.0, o.duplicates);
  const AplsScores reference = ComputeApls(BuildRoadGraph(truth_lines, 1.0, o.duplicates), prop, o);
  const AplsScores cut = ComputeApls(BuildRoadGraph(cut_lines, 1.0, o.duplicates), prop, o);
  EXPECT_NEAR(reference.apls, cut.apls, 1e-12);
  EXPECT_NEAR(reference.gt_to_prop.score, cut.gt_to_prop.score, 1e-12);
  EXPECT_NEAR(reference.prop_to_gt.score, cut.prop_to_gt.score, 1e-12);
  // Truth pairs across the gap are not connected in the truth, so not scored:
  // what is left matches. Proposal pairs across it find no truth path.
  EXPECT_NEAR(reference.gt_to_prop.score, 1.0, 1e-9);
  EXPECT_LT(reference.prop_to_gt.score, 0.7);

  o.duplicates = DuplicateEdges::kKeepOne;
  const AplsScores fixed = ComputeApls(
      BuildRoadGraph(truth_lines, 1.0, o.duplicates), BuildRoadGraph(prop_lines, 1.0), o);
  EXPECT_NEAR(fixed.apls, 1.0, 1e-9);
}

}  // namespace
}  // namespace survey::eval
