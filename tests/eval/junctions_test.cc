// Junction matching, branch counts and azimuth errors on hand-computed cases.
#include "survey/eval/junctions.h"

#include <gtest/gtest.h>

#include <cmath>

#include "survey/util/error.h"

namespace survey::eval {
namespace {

Junction J(double x, double y, std::vector<double> azimuths = {}, int n = -2) {
  Junction j;
  j.position_m = Vec2(x, y);
  j.n_branches = n == -2 ? static_cast<int>(azimuths.size()) : n;
  j.branch_azimuths_deg = std::move(azimuths);
  return j;
}

TEST(Junctions, OneOfThreeTooFar) {
  // Predictions 1 m, 2 m and 10 m from their truths: at 8 m two match, so
  // P = R = F1 = 2/3; position errors 1 and 2 m (median = mean = 1.5).
  const std::vector<Junction> truth = {J(0, 0), J(100, 0), J(0, 100)};
  const std::vector<Junction> pred = {J(1, 0), J(100, 2), J(0, 110)};
  JunctionScores s = ScoreJunctions(truth, pred, {});
  EXPECT_EQ(s.matched, 2);
  EXPECT_DOUBLE_EQ(s.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.recall, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.f1, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.median_position_error_m, 1.5);
  EXPECT_DOUBLE_EQ(s.mean_position_error_m, 1.5);
  JunctionMatchOptions wide;
  wide.radius_m = 12.0;
  s = ScoreJunctions(truth, pred, wide);
  EXPECT_EQ(s.matched, 3);
  EXPECT_DOUBLE_EQ(s.median_position_error_m, 2.0);
}

TEST(Junctions, GreedyByDistanceAndDeterministicTies) {
  // P0 at x = 4 is 4 m from T0 and 2 m from T1; P1 at x = 9 is 3 m from T1.
  // Greedy takes (T1, P0) first (2 m), then (T0, P1) is 9 m > 8: one match,
  // although an optimal assignment would find two.
  std::vector<Junction> truth = {J(0, 0), J(6, 0)};
  std::vector<Junction> pred = {J(4, 0), J(9, 0)};
  JunctionScores s = ScoreJunctions(truth, pred, {});
  ASSERT_EQ(s.matched, 1);
  EXPECT_EQ(s.matches[0].truth, 1);
  EXPECT_EQ(s.matches[0].pred, 0);
  // A prediction equidistant from two truths goes to the lower index.
  truth = {J(0, 0), J(10, 0)};
  pred = {J(5, 0)};
  s = ScoreJunctions(truth, pred, {});
  ASSERT_EQ(s.matched, 1);
  EXPECT_EQ(s.matches[0].truth, 0);
}

TEST(Junctions, BranchCountsAndAzimuths) {
  // Pair 0: 4 branches each; sorted prediction [91, 181, 268, 359] pairs
  // cyclically with [0, 90, 180, 270] as 359-0, 91-90, 181-180, 268-270:
  // errors 1, 1, 1, 2 -> median 1, mean 1.25, largest 2 (not < 2).
  // Pair 1: 3 vs 4 branches: counted in branch_count_pairs, not in azimuths.
  // Pair 2: prediction count unknown: not counted at all.
  const std::vector<Junction> truth = {
      J(0, 0, {0, 90, 180, 270}), J(100, 0, {0, 120, 240}), J(200, 0, {0, 90, 180})};
  const std::vector<Junction> pred = {
      J(0, 0, {359, 91, 181, 268}), J(100, 0, {0, 90, 180, 270}), J(200, 0, {}, -1)};
  JunctionScores s = ScoreJunctions(truth, pred, {});
  EXPECT_EQ(s.matched, 3);
  EXPECT_EQ(s.branch_count_pairs, 2);
  EXPECT_DOUBLE_EQ(s.branch_count_agreement, 0.5);
  EXPECT_EQ(s.azimuth_pairs, 1);
  EXPECT_EQ(s.azimuth_branches, 4);
  EXPECT_NEAR(s.median_azimuth_error_deg, 1.0, 1e-9);
  EXPECT_NEAR(s.mean_azimuth_error_deg, 1.25, 1e-9);
  EXPECT_DOUBLE_EQ(s.azimuth_within_tolerance, 0.0);
  JunctionMatchOptions loose;
  loose.azimuth_tolerance_deg = 2.5;
  EXPECT_DOUBLE_EQ(ScoreJunctions(truth, pred, loose).azimuth_within_tolerance, 1.0);
}

TEST(Junctions, CyclicPairingWrapsAround) {
  // Sorted a = [80, 170, 260, 350], b = [10, 100, 190, 280]: shift 0 gives
  // 70 deg errors, shift 1 (80-100, ..., 350-10) gives 20 deg each.
  const std::vector<double> e = BranchAzimuthErrors({350, 80, 170, 260}, {10, 100, 190, 280});
  ASSERT_EQ(e.size(), 4u);
  for (double x : e) EXPECT_NEAR(x, 20.0, 1e-9);
  const std::vector<double> f = BranchAzimuthErrors({10, 100, 190}, {190.5, 99, 11 + 360});
  EXPECT_NEAR(f[0], 1.0, 1e-9);
  EXPECT_NEAR(f[1], 1.0, 1e-9);
  EXPECT_NEAR(f[2], 0.5, 1e-9);
  EXPECT_THROW(BranchAzimuthErrors({1, 2}, {1}), CheckError);
}

TEST(Junctions, UndefinedRatiosAndOptions) {
  JunctionScores s = ScoreJunctions({J(0, 0)}, {}, {});
  EXPECT_TRUE(std::isnan(s.precision));
  EXPECT_DOUBLE_EQ(s.recall, 0.0);
  EXPECT_TRUE(std::isnan(s.f1));
  EXPECT_TRUE(std::isnan(s.median_position_error_m));
  s = ScoreJunctions({J(0, 0)}, {J(50, 0)}, {});
  EXPECT_DOUBLE_EQ(s.f1, 0.0);
  EXPECT_DOUBLE_EQ(Median({3, 1, 2, 10}), 2.5);
  JunctionMatchOptions bad;
  bad.radius_m = -1.0;
  EXPECT_THROW(ScoreJunctions({}, {}, bad), OptionError);
}

}  // namespace
}  // namespace survey::eval
