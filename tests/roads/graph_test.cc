#include "survey/roads/graph.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <string>
#include <thread>
#include <vector>

#include "survey/roads/thinning.h"

#include "road_masks.h"

namespace survey::roads {
namespace {

RoadGraph GraphOf(const cv::Mat& mask, double spur_px = 15.0) {
  RoadGraph g = BuildRoadGraph(Thin(mask));
  PruneSpurs(&g, spur_px, 10.0);
  return g;
}

int CountKind(const RoadGraph& g, NodeKind k) {
  return static_cast<int>(std::count_if(
      g.nodes.begin(), g.nodes.end(), [&](const GraphNode& n) { return n.kind == k; }));
}

TEST(RoadGraph, CrossHasOneFourWayJunction) {
  cv::Mat m(200, 200, CV_8UC1, cv::Scalar(0));
  cv::line(m, {10, 100}, {190, 100}, cv::Scalar(255), 12);
  cv::line(m, {100, 10}, {100, 190}, cv::Scalar(255), 12);
  RoadGraph g = GraphOf(m);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  EXPECT_EQ(CountKind(g, NodeKind::kEnd), 4);
  EXPECT_EQ(g.branches.size(), 4u);
  for (const auto& n : g.nodes) {
    if (n.kind != NodeKind::kJunction) continue;
    EXPECT_EQ(n.branches.size(), 4u);
    EXPECT_NEAR(n.position_px.x, 100, 2.0);
    EXPECT_NEAR(n.position_px.y, 100, 2.0);
  }
}

TEST(RoadGraph, TeeAndBranchChains) {
  cv::Mat m(200, 300, CV_8UC1, cv::Scalar(0));
  cv::line(m, {10, 60}, {290, 60}, cv::Scalar(255), 14);
  cv::line(m, {150, 60}, {150, 190}, cv::Scalar(255), 14);
  RoadGraph g = GraphOf(m);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  EXPECT_EQ(g.branches.size(), 3u);
  double total = 0;
  for (const auto& b : g.branches) {
    total += b.length_px;
    // Chains are 8-connected.
    for (size_t i = 1; i < b.pixels.size(); ++i) {
      EXPECT_LE(std::abs(b.pixels[i].x - b.pixels[i - 1].x), 1);
      EXPECT_LE(std::abs(b.pixels[i].y - b.pixels[i - 1].y), 1);
    }
  }
  // 280 px of through road plus about 130 px of stem, less thinning end losses.
  EXPECT_NEAR(total, 280 + 130, 30);
}

TEST(RoadGraph, LoopAndSpurs) {
  cv::Mat m(200, 200, CV_8UC1, cv::Scalar(0));
  cv::circle(m, {100, 100}, 60, cv::Scalar(255), 10);
  RoadGraph g = GraphOf(m);
  ASSERT_EQ(g.nodes.size(), 1u);
  EXPECT_EQ(g.nodes[0].kind, NodeKind::kLoop);
  ASSERT_EQ(g.branches.size(), 1u);
  EXPECT_NEAR(g.branches[0].length_px, 2 * M_PI * 60, 25);

  // A blob with bumps: spurs get pruned.
  cv::Mat r(120, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(r, {10, 50}, {290, 70}, cv::Scalar(255), -1);
  cv::rectangle(r, {100, 40}, {106, 50}, cv::Scalar(255), -1);  // a bump
  RoadGraph pruned = GraphOf(r, 25.0);                          // the bump's spur is about 18 px
  EXPECT_EQ(CountKind(pruned, NodeKind::kJunction), 0);
  EXPECT_EQ(pruned.branches.size(), 1u);
  EXPECT_TRUE(GraphOf(cv::Mat::zeros(10, 10, CV_8UC1)).nodes.empty());
}

}  // namespace
}  // namespace survey::roads

namespace survey::roads {
namespace {

TEST(RoadGraph, CloseJunctionsMerge) {
  // Two side streets meeting a main road 10 px apart on opposite sides: a
  // staggered crossing whose two T-junctions sit closer than a road width.
  cv::Mat m(300, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, {0, 140}, {299, 159}, cv::Scalar(255), -1);    // 20 px main road
  cv::rectangle(m, {135, 0}, {150, 150}, cv::Scalar(255), -1);    // from the north
  cv::rectangle(m, {145, 150}, {160, 299}, cv::Scalar(255), -1);  // to the south, 10 px east
  RoadGraph g = BuildRoadGraph(Thin(m));
  PruneSpurs(&g, 15.0, 10.0);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 2);
  cv::Mat dist;
  cv::distanceTransform(m, dist, cv::DIST_L2, cv::DIST_MASK_3);
  EXPECT_EQ(MergeCloseJunctions(&g, dist, 1.0), 1);
  PruneSpurs(&g, 15.0, 10.0);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  for (const auto& n : g.nodes) {
    if (n.kind == NodeKind::kJunction) {
      EXPECT_EQ(n.branches.size(), 4u);
    }
  }
  // Far-apart junctions stay.
  cv::Mat far(300, 400, CV_8UC1, cv::Scalar(0));
  cv::rectangle(far, {0, 140}, {399, 159}, cv::Scalar(255), -1);
  cv::rectangle(far, {100, 0}, {115, 150}, cv::Scalar(255), -1);
  cv::rectangle(far, {280, 150}, {295, 299}, cv::Scalar(255), -1);
  RoadGraph g2 = BuildRoadGraph(Thin(far));
  PruneSpurs(&g2, 15.0, 10.0);
  cv::distanceTransform(far, dist, cv::DIST_L2, cv::DIST_MASK_3);
  EXPECT_EQ(MergeCloseJunctions(&g2, dist, 1.0), 0);
  EXPECT_EQ(CountKind(g2, NodeKind::kJunction), 2);
}

}  // namespace
}  // namespace survey::roads

#include "survey/roads/join.h"

namespace survey::roads {
namespace {

// A skeleton drawn pixel by pixel from rows of '#' and '.'.
cv::Mat Pattern(const std::vector<std::string>& rows, int pad = 20) {
  cv::Mat m = cv::Mat::zeros(
      static_cast<int>(rows.size()) + 2 * pad, static_cast<int>(rows[0].size()) + 2 * pad, CV_8UC1);
  for (size_t y = 0; y < rows.size(); ++y) {
    for (size_t x = 0; x < rows[y].size(); ++x) {
      if (rows[y][x] == '#') {
        m.at<uint8_t>(static_cast<int>(y) + pad, static_cast<int>(x) + pad) = 255;
      }
    }
  }
  return m;
}

// Seen on synthetic scenes: Zhang-Suen left this crossing as a 2x2 block in
// which every pixel has crossing number 2; traced through, it became two
// bends and the junction was lost.
TEST(RoadGraph, CrossingLeftAsTwoByTwoBlockIsOneJunction) {
  const std::string v = ".........#..........";
  std::vector<std::string> rows(9, v);
  rows.push_back(".........###########");
  rows.push_back("###########.........");
  for (int i = 0; i < 9; ++i) rows.push_back("..........#.........");
  RoadGraph g = BuildRoadGraph(Pattern(rows));
  PruneSpurs(&g, 0.0, 0.0);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  for (const GraphNode& n : g.nodes) {
    if (n.kind == NodeKind::kJunction) {
      EXPECT_EQ(n.branches.size(), 4u);
    }
  }
}

// Seen on synthetic scenes: a 3-cycle beside a junction pixel. Walked as a
// loop it took the pixel the southern branch goes on from, stranding that
// branch at a dead end; the junction must keep its three branches.
TEST(RoadGraph, TinyCycleAtJunctionKeepsEveryBranch) {
  std::vector<std::string> rows(8, "........#........");
  rows.push_back(".......##........");
  rows.push_back(".......#.#.......");
  rows.push_back(".......#..#......");
  rows.push_back(".......#...#.....");
  rows.push_back(".......#....#####");
  for (int i = 0; i < 8; ++i) rows.push_back(".......#.........");
  RoadGraph g = BuildRoadGraph(Pattern(rows));
  PruneSpurs(&g, 2.0, 0.0);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  EXPECT_EQ(CountKind(g, NodeKind::kEnd), 3);
  for (const GraphNode& n : g.nodes) {
    if (n.kind == NodeKind::kJunction) {
      EXPECT_EQ(n.branches.size(), 3u);
    }
  }
}

// At 0.5 m: an 8 m street with 3 m driveways every 15 m (8 m long beyond the
// kerb) and one 7 m side street, a 25 m dead end. The spur rule must remove
// every driveway, keep the side street, and not peel the street's own end,
// which the driveways cut into short pieces.
TEST(RoadGraph, SpurRulePrunesDrivewaysAndKeepsSideStreets) {
  const double gsd = 0.5;
  cv::Mat mask = cv::Mat::zeros(300, 500, CV_8UC1);
  cv::rectangle(mask, cv::Rect(120, 142, 360, 16), cv::Scalar(255), cv::FILLED);  // 8 m
  // The western 50 m narrowed to 3.5 m by trees: each piece between two
  // driveways looks like a narrow spur once the one before it is gone.
  cv::rectangle(mask, cv::Rect(20, 147, 100, 7), cv::Scalar(255), cv::FILLED);
  for (int x = 45; x < 460; x += 30) {
    cv::rectangle(mask, cv::Rect(x, 150, 6, 24), cv::Scalar(255), cv::FILLED);  // 3 m wide
  }
  cv::rectangle(mask, cv::Rect(243, 92, 14, 50), cv::Scalar(255), cv::FILLED);  // 7 m x 25 m
  cv::Mat distance;
  cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_3);
  RoadGraph g = BuildRoadGraph(Thin(mask));
  SpurRule rule;
  rule.min_length_px = 10.0 / gsd;
  rule.min_width_px = 4.0 / gsd;
  rule.max_narrow_length_px = 30.0 / gsd;
  PruneSpurs(&g, distance, rule, 25.0 / gsd);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  EXPECT_EQ(CountKind(g, NodeKind::kEnd), 3);
  double west = 1e9;
  for (const GraphNode& n : g.nodes) west = std::min(west, n.position_px.x);
  EXPECT_LT(west, 30.0);  // the street's western end, not peeled
}

// A street running along the frame's border shows only part of its width:
// where the border is within a road width of a branch, its width is unknown,
// so the narrow-spur rule leaves it alone. The same 3 m wide stems away from
// the border are driveways and go.
TEST(RoadGraph, SpurRuleReadsNoWidthAlongTheFramesBorder) {
  const double gsd = 0.5;
  SpurRule rule;
  rule.min_length_px = 10.0 / gsd;
  rule.min_width_px = 4.0 / gsd;
  rule.max_narrow_length_px = 60.0 / gsd;
  // An 8 m street from the west and a north-south road 6 px (3 m) wide that
  // it meets, from 40 m north of it to the frame's south edge: at the east
  // border (a street half outside the frame: a T), or in the middle (two
  // driveways across the street).
  auto junctions_left = [&](int x) {
    cv::Mat mask = cv::Mat::zeros(200, 300, CV_8UC1);
    cv::rectangle(mask, cv::Rect(0, 140, 300, 16), cv::Scalar(255), cv::FILLED);
    cv::rectangle(mask, cv::Rect(x, 60, 6, 140), cv::Scalar(255), cv::FILLED);
    cv::Mat distance;
    cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_3);
    RoadGraph g = BuildRoadGraph(Thin(mask));
    PruneSpurs(&g, distance, rule, 25.0 / gsd);
    return CountKind(g, NodeKind::kJunction);
  };
  EXPECT_EQ(junctions_left(294), 1);  // along the border: a T, kept
  EXPECT_EQ(junctions_left(150), 0);  // driveways: pruned
}

// Junction x positions left after the spur rule of 0.5 m imagery (spurs under
// 10 m, narrow ones under 4 m up to 60 m) with the lane test at
// lane_width_m (0: off).
std::vector<double> JunctionsAfterLaneRule(const cv::Mat& mask, double lane_width_m) {
  const double gsd = 0.5;
  cv::Mat distance;
  cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_3);
  SpurRule rule;
  rule.min_length_px = 10.0 / gsd;
  rule.min_width_px = 4.0 / gsd;
  rule.max_narrow_length_px = 60.0 / gsd;
  rule.lane_width_px = lane_width_m / gsd;
  RoadGraph g = BuildRoadGraph(Thin(mask));
  PruneSpurs(&g, distance, rule, 25.0 / gsd);
  std::vector<double> x;
  for (const GraphNode& n : g.nodes) {
    if (n.kind == NodeKind::kJunction) x.push_back(n.position_px.x);
  }
  return x;
}

// A dead end narrower than one traffic lane over most of its length is no
// carriageway at any length (a tree line or driveway traced 85 m into the
// yards, a railway's ballast strip): with SpurRule::lane_width_px it goes,
// however far it reaches; a 6 m side street of the same length stays. Without
// the lane test both stay (they reach beyond max_narrow_length_px).
TEST(RoadGraph, SpurRulePrunesDeadEndsNarrowerThanALaneAtAnyLength) {
  cv::Mat mask = cv::Mat::zeros(400, 500, CV_8UC1);                               // 0.5 m pixels
  cv::rectangle(mask, cv::Rect(0, 142, 500, 16), cv::Scalar(255), cv::FILLED);    // 8 m
  cv::rectangle(mask, cv::Rect(120, 158, 4, 170), cv::Scalar(255), cv::FILLED);   // 2 m x 85 m
  cv::rectangle(mask, cv::Rect(350, 158, 12, 170), cv::Scalar(255), cv::FILLED);  // 6 m
  EXPECT_EQ(JunctionsAfterLaneRule(mask, 0.0).size(), 2u);
  const std::vector<double> kept = JunctionsAfterLaneRule(mask, 3.0);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_NEAR(kept[0], 356.0, 3.0);  // the side street's T
}

// A yard path circling a house (a 2 m wide ring, 85 m round, on a short
// stem off the street) is a loop on one node longer than the short-loop
// limit: it goes with the lane test, and its stem with it.
TEST(RoadGraph, SpurRulePrunesLoopsNarrowerThanALane) {
  cv::Mat mask = cv::Mat::zeros(300, 400, CV_8UC1);                             // 0.5 m pixels
  cv::rectangle(mask, cv::Rect(0, 200, 400, 16), cv::Scalar(255), cv::FILLED);  // 8 m
  cv::rectangle(mask, cv::Rect(198, 150, 4, 50), cv::Scalar(255), cv::FILLED);  // stem
  cv::circle(mask, {200, 123}, 27, cv::Scalar(255), 4);                         // 2 m ring
  EXPECT_GE(JunctionsAfterLaneRule(mask, 0.0).size(), 1u);
  EXPECT_TRUE(JunctionsAfterLaneRule(mask, 3.0).empty());
}

// T revision: a street that stops 6 m short of its cross street (the
// corner's kerb radius, a shadow) ends on it at a new junction; one that
// stops 6 m short of a parallel road does not.
TEST(Join, TipShortOfACrossStreetBecomesATee) {
  const double gsd = 0.5;
  cv::Mat mask = cv::Mat::zeros(300, 400, CV_8UC1);
  cv::rectangle(mask, cv::Rect(20, 200, 360, 16), cv::Scalar(255), cv::FILLED);  // cross street
  cv::rectangle(
      mask, cv::Rect(192, 20, 16, 168), cv::Scalar(255), cv::FILLED);  // stops 12 px short
  RoadGraph g = BuildRoadGraph(Thin(mask));
  PruneSpurs(&g, 10.0, 10.0);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 0);
  JoinOptions o;
  const JoinReport r = JoinBranches(&g, gsd, o);
  EXPECT_EQ(r.tees, 1);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  for (const GraphNode& n : g.nodes) {
    if (n.kind != NodeKind::kJunction) continue;
    EXPECT_EQ(n.branches.size(), 3u);
    EXPECT_NEAR(n.position_px.x, 200.0, 2.0);
    EXPECT_NEAR(n.position_px.y, 207.5, 2.0);
  }
  // Parallel: a road ending beside another one, pointing along it.
  cv::Mat parallel = cv::Mat::zeros(300, 400, CV_8UC1);
  cv::rectangle(parallel, cv::Rect(20, 200, 360, 16), cv::Scalar(255), cv::FILLED);
  cv::rectangle(parallel, cv::Rect(20, 170, 150, 14), cv::Scalar(255), cv::FILLED);
  RoadGraph p = BuildRoadGraph(Thin(parallel));
  PruneSpurs(&p, 10.0, 10.0);
  EXPECT_EQ(JoinBranches(&p, gsd, o).tees, 0);
  o.tee_length_m = 0.0;  // off
  RoadGraph g2 = BuildRoadGraph(Thin(mask));
  PruneSpurs(&g2, 10.0, 10.0);
  EXPECT_EQ(JoinBranches(&g2, gsd, o).tees, 0);
}

void ExpectSameGraph(const RoadGraph& a, const RoadGraph& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  ASSERT_EQ(a.branches.size(), b.branches.size());
  for (size_t n = 0; n < a.nodes.size(); ++n) {
    EXPECT_EQ(a.nodes[n].kind, b.nodes[n].kind) << n;
    EXPECT_EQ(a.nodes[n].position_px, b.nodes[n].position_px) << n;
    EXPECT_EQ(a.nodes[n].branches, b.nodes[n].branches) << n;
  }
  for (size_t i = 0; i < a.branches.size(); ++i) {
    EXPECT_EQ(a.branches[i].from, b.branches[i].from) << i;
    EXPECT_EQ(a.branches[i].to, b.branches[i].to) << i;
    EXPECT_EQ(a.branches[i].pixels, b.branches[i].pixels) << i;
    EXPECT_EQ(a.branches[i].length_px, b.branches[i].length_px) << i;
  }
}

// BuildRoadGraph keeps per-pixel state between calls (cleaned on the
// skeleton's pixels, node ids read only where flagged): graphs built one
// after another on one thread, of masks of two sizes, equal each built on a
// fresh thread.
TEST(RoadGraph, SameAfterOtherGraphsOnTheThread) {
  // A road, then the same road longer and crossed: the first one's end and
  // junction pixels are plain chain pixels of the second.
  std::vector<cv::Mat> skeletons;
  for (int end_x : {200, 380}) {
    cv::Mat m = cv::Mat::zeros(300, 400, CV_8UC1);
    cv::rectangle(m, cv::Rect(20, 100, end_x - 20, 12), cv::Scalar(255), cv::FILLED);
    cv::rectangle(m, cv::Rect(end_x == 200 ? 150 : 300, 20, 12, 200), cv::Scalar(255), cv::FILLED);
    skeletons.push_back(Thin(m));
  }
  for (uint64_t seed : {11, 12, 13, 14}) {
    cv::Mat m = testing::RandomRoadMask(seed);
    if (seed % 2) m = m(cv::Rect(7, 5, 301, 263)).clone();
    skeletons.push_back(Thin(m));
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (const cv::Mat& s : skeletons) {
      RoadGraph fresh;
      std::thread([&] { fresh = BuildRoadGraph(s); }).join();
      const RoadGraph here = BuildRoadGraph(s);
      EXPECT_GE(here.branches.size(), 4u);
      ExpectSameGraph(here, fresh);
    }
  }
}

// The T search keeps a pixel-owner buffer between calls: what one call
// leaves must not reach the next. A road across the later tip's gap, joined
// first, would leave owners there.
TEST(Join, TeeSearchIsTheSameAfterAnotherCall) {
  auto tee = [] {
    cv::Mat mask = cv::Mat::zeros(300, 400, CV_8UC1);
    cv::rectangle(mask, cv::Rect(20, 200, 360, 16), cv::Scalar(255), cv::FILLED);
    cv::rectangle(mask, cv::Rect(192, 20, 16, 168), cv::Scalar(255), cv::FILLED);
    RoadGraph g = BuildRoadGraph(Thin(mask));
    PruneSpurs(&g, 10.0, 10.0);
    return g;
  };
  RoadGraph fresh = tee();
  std::thread([&] { EXPECT_EQ(JoinBranches(&fresh, 0.5).tees, 1); }).join();
  cv::Mat decoy = cv::Mat::zeros(320, 450, CV_8UC1);
  cv::rectangle(decoy, cv::Rect(20, 190, 400, 7), cv::Scalar(255), cv::FILLED);
  cv::rectangle(decoy, cv::Rect(100, 20, 9, 280), cv::Scalar(255), cv::FILLED);
  RoadGraph first = BuildRoadGraph(Thin(decoy));
  PruneSpurs(&first, 10.0, 10.0);
  JoinBranches(&first, 0.5);
  RoadGraph again = tee();
  EXPECT_EQ(JoinBranches(&again, 0.5).tees, 1);
  ExpectSameGraph(again, fresh);
}

TEST(Join, OccludedRoadIsRejoinedOnMutualConfirmation) {
  // A road broken by a 20 px (10 m) occlusion, and a side road that ends
  // pointing at nothing.
  cv::Mat m(200, 400, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, {0, 95}, {170, 106}, cv::Scalar(255), -1);
  cv::rectangle(m, {190, 95}, {399, 106}, cv::Scalar(255), -1);
  RoadGraph g = BuildRoadGraph(Thin(m));
  PruneSpurs(&g, 10.0, 10.0);
  ASSERT_EQ(g.branches.size(), 2u);
  JoinReport r = JoinBranches(&g, 0.5);
  EXPECT_EQ(r.joins, 1);
  ASSERT_EQ(g.branches.size(), 1u);
  EXPECT_EQ(CountKind(g, NodeKind::kEnd), 2);
  EXPECT_NEAR(g.branches[0].length_px, 399 - 0, 25);

  // Two tips side by side, both pointing east (parallel offset roads): each
  // is outside the other's backward region, so no join.
  cv::Mat p(200, 400, CV_8UC1, cv::Scalar(0));
  cv::rectangle(p, {0, 50}, {170, 60}, cv::Scalar(255), -1);
  cv::rectangle(p, {0, 140}, {170, 150}, cv::Scalar(255), -1);
  RoadGraph g2 = BuildRoadGraph(Thin(p));
  PruneSpurs(&g2, 10.0, 10.0);
  EXPECT_EQ(JoinBranches(&g2, 0.5).joins, 0);

  // A gap beyond the search length stays open.
  cv::Mat far(200, 600, CV_8UC1, cv::Scalar(0));
  cv::rectangle(far, {0, 95}, {200, 106}, cv::Scalar(255), -1);
  cv::rectangle(far, {320, 95}, {599, 106}, cv::Scalar(255), -1);  // 60 m gap
  RoadGraph g3 = BuildRoadGraph(Thin(far));
  PruneSpurs(&g3, 10.0, 10.0);
  EXPECT_EQ(JoinBranches(&g3, 0.5).joins, 0);
}

}  // namespace
}  // namespace survey::roads

namespace survey::roads {
namespace {

// A hand-made graph: nodes at `positions`, branches as polylines through
// waypoints (first and last at their nodes), pixels 8-connected.
struct GraphBuilder {
  RoadGraph g;
  int Node(cv::Point p, NodeKind kind) {
    g.nodes.push_back({kind, cv::Point2d(p.x, p.y), {}});
    return static_cast<int>(g.nodes.size()) - 1;
  }
  void Branch(int from, int to, const std::vector<cv::Point>& waypoints) {
    GraphBranch b;
    b.from = from;
    b.to = to;
    for (size_t i = 0; i + 1 < waypoints.size(); ++i) {
      cv::LineIterator it(waypoints[i], waypoints[i + 1], 8);
      for (int k = 0; k < it.count; ++k, ++it) {
        if (k == 0 && !b.pixels.empty()) continue;
        b.pixels.push_back(it.pos());
      }
    }
    b.length_px = PolylineLength(b.pixels);
    const int id = static_cast<int>(g.branches.size());
    g.branches.push_back(b);
    g.nodes[from].branches.push_back(id);
    g.nodes[to].branches.push_back(id);
  }
};

TEST(RoadGraph, SplitCrossingMergesStaggeredTeesDoNot) {
  // Two 16 px roads crossing at (150, 150); thinning split the crossing into
  // two T's 28 px apart on the diagonal (longer than the road width at the
  // link's middle, 2 x 11.3 px): north+west at one, south+east at the other.
  cv::Mat mask(300, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, {0, 142}, {299, 157}, cv::Scalar(255), -1);
  cv::rectangle(mask, {142, 0}, {157, 299}, cv::Scalar(255), -1);
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  auto crossing = [] {
    GraphBuilder b;
    const int j1 = b.Node({140, 140}, NodeKind::kJunction);
    const int j2 = b.Node({160, 160}, NodeKind::kJunction);
    b.Branch(j1, j2, {{140, 140}, {160, 160}});
    b.Branch(j1, b.Node({150, 0}, NodeKind::kEnd), {{140, 140}, {150, 128}, {150, 0}});
    b.Branch(j1, b.Node({0, 150}, NodeKind::kEnd), {{140, 140}, {128, 150}, {0, 150}});
    b.Branch(j2, b.Node({150, 299}, NodeKind::kEnd), {{160, 160}, {150, 172}, {150, 299}});
    b.Branch(j2, b.Node({299, 150}, NodeKind::kEnd), {{160, 160}, {172, 150}, {299, 150}});
    return b.g;
  };
  RoadGraph g = crossing();
  EXPECT_EQ(MergeCloseJunctions(&g, dist, 1.0, 0.0), 0);  // off: the link is too long
  g = crossing();
  ASSERT_EQ(MergeCloseJunctions(&g, dist, 1.0, 2.0), 1);
  ASSERT_EQ(CountKind(g, NodeKind::kJunction), 1);
  for (const auto& n : g.nodes) {
    if (n.kind != NodeKind::kJunction) continue;
    EXPECT_EQ(n.branches.size(), 4u);
    EXPECT_NEAR(n.position_px.x, 150, 1.0);
    EXPECT_NEAR(n.position_px.y, 150, 1.0);
  }

  // Staggered T's on a 16 px road: a stem north at x = 120 and one south at
  // x = 150, the 30 px link shorter than 2 widths; the through road lines up
  // but the stems are 15 px from the link's middle: two junctions stay.
  cv::Mat road(300, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(road, {0, 142}, {299, 157}, cv::Scalar(255), -1);
  cv::rectangle(road, {112, 0}, {127, 150}, cv::Scalar(255), -1);
  cv::rectangle(road, {142, 150}, {157, 299}, cv::Scalar(255), -1);
  cv::distanceTransform(road, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  GraphBuilder s;
  const int j1 = s.Node({120, 150}, NodeKind::kJunction);
  const int j2 = s.Node({150, 150}, NodeKind::kJunction);
  s.Branch(j1, j2, {{120, 150}, {150, 150}});
  s.Branch(j1, s.Node({120, 0}, NodeKind::kEnd), {{120, 150}, {120, 0}});
  s.Branch(j1, s.Node({0, 150}, NodeKind::kEnd), {{120, 150}, {0, 150}});
  s.Branch(j2, s.Node({150, 299}, NodeKind::kEnd), {{150, 150}, {150, 299}});
  s.Branch(j2, s.Node({299, 150}, NodeKind::kEnd), {{150, 150}, {299, 150}});
  EXPECT_EQ(MergeCloseJunctions(&s.g, dist, 1.0, 2.0), 0);
  EXPECT_EQ(CountKind(s.g, NodeKind::kJunction), 2);
}

TEST(RoadGraph, SplitCrossingOfANarrowStreetOnAWideRoadMerges) {
  // A 10 px street (x 145-154) crossing a 24 px road (y 138-161), split by
  // thinning along the street: one T at (150, 114) in the street north of
  // the road (the road's east half bends up to it), one at the road's
  // middle (150, 150) with the west half and the street's south arm. The
  // link's middle (150, 132) lies in the street, 11 px wide there: the
  // 36 px link is over three of those widths, but under two of the road's
  // 23 px (twice the largest distance along the link). The road's halves
  // meet the crossing 6 px apart at the link's middle.
  cv::Mat mask(300, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, {0, 138}, {299, 161}, cv::Scalar(255), -1);
  cv::rectangle(mask, {145, 0}, {154, 299}, cv::Scalar(255), -1);
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  GraphBuilder b;
  const int j1 = b.Node({150, 114}, NodeKind::kJunction);
  const int j2 = b.Node({150, 150}, NodeKind::kJunction);
  b.Branch(j1, j2, {{150, 114}, {150, 150}});
  b.Branch(j1, b.Node({150, 0}, NodeKind::kEnd), {{150, 114}, {150, 0}});
  b.Branch(j1, b.Node({299, 144}, NodeKind::kEnd), {{150, 114}, {170, 144}, {299, 144}});
  b.Branch(j2, b.Node({150, 299}, NodeKind::kEnd), {{150, 150}, {150, 299}});
  b.Branch(j2, b.Node({0, 150}, NodeKind::kEnd), {{150, 150}, {0, 150}});
  ASSERT_EQ(MergeCloseJunctions(&b.g, dist, 1.0, 2.0), 1);
  ASSERT_EQ(CountKind(b.g, NodeKind::kJunction), 1);
  for (const auto& n : b.g.nodes) {
    if (n.kind == NodeKind::kJunction) {
      EXPECT_EQ(n.branches.size(), 4u);
    }
  }
}

}  // namespace
}  // namespace survey::roads
