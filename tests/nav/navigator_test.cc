#include "survey/nav/navigator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "survey/util/error.h"

namespace survey::nav {
namespace {

GroundRoad Polyline(const std::vector<Eigen::Vector2d>& nodes) {
  GroundRoad road;
  for (size_t i = 1; i < nodes.size(); ++i) {
    for (int k = 0; k < 20; ++k) {
      road.centreline_ne_m.push_back(nodes[i - 1] + (nodes[i] - nodes[i - 1]) * (k / 20.0));
    }
  }
  road.centreline_ne_m.push_back(nodes.back());
  road.width_m = 8.0;
  return road;
}

GroundIntersection Junction(double n, double e, int branches) {
  GroundIntersection j;
  j.position_ne_m = {n, e};
  for (int i = 0; i < branches; ++i) j.branch_azimuths_deg.push_back(i * 360.0 / branches);
  return j;
}

GroundFeatures Shifted(const GroundFeatures& f, const Eigen::Vector2d& shift) {
  GroundFeatures out = f;
  for (auto& j : out.intersections) j.position_ne_m += shift;
  for (auto& r : out.roads) {
    for (auto& p : r.centreline_ne_m) p += shift;
  }
  return out;
}

TEST(RegisterGroundFeatures, RecoversAKnownShiftFromJunctionsAndRoads) {
  GroundFeatures previous;
  previous.intersections = {Junction(0, 0, 4), Junction(80, 10, 3)};
  previous.roads = {Polyline({{-60, 0}, {0, 0}, {80, 10}, {140, 10}}),
                    Polyline({{0, -70}, {0, 0}, {5, 60}})};
  const Eigen::Vector2d shift(1.3, -0.8);
  const Registration r = RegisterGroundFeatures(previous, Shifted(previous, shift), {});
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.dof, 2);
  EXPECT_NEAR((r.shift_ne_m - shift).norm(), 0.0, 0.02);
  EXPECT_GT(r.pairs, 10);
  EXPECT_LT(std::sqrt(r.covariance_m2.trace()), 0.5);
}

TEST(RegisterGroundFeatures, StraightRoadConstrainsOnlyAcrossItself) {
  GroundFeatures previous;
  // A road running north-east, no junctions.
  previous.roads = {Polyline({{-100, -100}, {100, 100}})};
  const Eigen::Vector2d across = Eigen::Vector2d(1, -1).normalized();
  const Eigen::Vector2d along = Eigen::Vector2d(1, 1).normalized();
  const Registration r =
      RegisterGroundFeatures(previous, Shifted(previous, 1.5 * across + 2.0 * along), {});
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.dof, 1);
  EXPECT_NEAR(std::abs(r.direction_ne.dot(across)), 1.0, 1e-6);
  EXPECT_NEAR(r.shift_ne_m.dot(across), 1.5, 0.02);
  EXPECT_NEAR(r.shift_ne_m.dot(along), 0.0, 1e-6);
}

TEST(RegisterGroundFeatures, NothingInCommonIsNoRegistration) {
  GroundFeatures previous;
  previous.roads = {Polyline({{0, 0}, {100, 0}})};
  GroundFeatures current;
  current.roads = {Polyline({{0, 50}, {100, 50}})};
  EXPECT_FALSE(RegisterGroundFeatures(previous, current, {}).ok);
  EXPECT_FALSE(RegisterGroundFeatures(GroundFeatures{}, GroundFeatures{}, {}).ok);
}

TEST(NavigatorOptions, AreChecked) {
  NavigatorOptions o;
  EXPECT_NO_THROW(o.Check());
  o.registration.gate_m = -1.0;
  EXPECT_THROW(o.Check(), OptionError);
  o = NavigatorOptions{};
  o.baro_sigma_m = 0.0;
  EXPECT_THROW(o.Check(), OptionError);
  o = NavigatorOptions{};
  o.fix_correlation_weight = -0.5;
  EXPECT_THROW(o.Check(), OptionError);
  o.fix_correlation_weight = 11.0;
  EXPECT_THROW(o.Check(), OptionError);
  o.fix_correlation_weight = 0.25;
  EXPECT_NO_THROW(o.Check());
  o.fix_white_fraction = 0.0;
  EXPECT_THROW(o.Check(), OptionError);
  o.fix_white_fraction = 1.5;
  EXPECT_THROW(o.Check(), OptionError);
  o.fix_white_fraction = 1.0;
  o.fix_shift_sigma_m = -1.0;
  EXPECT_THROW(o.Check(), OptionError);
  o.fix_shift_sigma_m = 0.0;
  EXPECT_NO_THROW(o.Check());
}

}  // namespace
}  // namespace survey::nav
