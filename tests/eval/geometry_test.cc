#include "survey/eval/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

namespace survey::eval {
namespace {

TEST(LocalFrame, RoundTripAndMetricScale) {
  const LocalFrame frame(-115.17, 36.24);
  const Vec2 origin = frame.EnuFromLonLat(-115.17, 36.24);
  EXPECT_NEAR(origin.norm(), 0.0, 1e-9);
  // 0.01 deg of latitude at 36.24 N is 1109.6 m on WGS84: meridian radius
  // M = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5 = 6357.73 km, times 0.01 pi / 180.
  const Vec2 north = frame.EnuFromLonLat(-115.17, 36.25);
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  EXPECT_NEAR(north.y(), 1109.6, 0.5);
  // East: 0.01 deg of longitude is N cos(phi) 0.01 pi / 180 = 898.9 m, with
  // N = a / (1 - e^2 sin^2 phi)^0.5 = 6385.61 km.
  const Vec2 east = frame.EnuFromLonLat(-115.16, 36.24);
  EXPECT_NEAR(east.x(), 898.9, 0.5);
  // The parallel curves away from the tangent plane: y = x^2 tan(phi) / 2N.
  EXPECT_NEAR(east.y(), 898.9 * 898.9 * std::tan(36.24 * M_PI / 180.0) / (2 * 6385.61e3), 0.01);
  double lon = 0.0, lat = 0.0;
  frame.LonLatFromEnu(Vec2(123.0, -456.0), &lon, &lat);
  const Vec2 back = frame.EnuFromLonLat(lon, lat);
  EXPECT_NEAR(back.x(), 123.0, 1e-4);
  EXPECT_NEAR(back.y(), -456.0, 1e-4);
}

TEST(Geometry, AzimuthsAndAngles) {
  EXPECT_DOUBLE_EQ(AzimuthDeg(Vec2(0, 1)), 0.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(Vec2(1, 0)), 90.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(Vec2(0, -1)), 180.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(Vec2(-1, 0)), 270.0);
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(359.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(10.0, 190.0), 180.0);
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(-90.0, 270.0), 0.0);
  double t = -1.0;
  EXPECT_DOUBLE_EQ(PointSegmentDistance(Vec2(5, 3), Vec2(0, 0), Vec2(10, 0), &t), 3.0);
  EXPECT_DOUBLE_EQ(t, 0.5);
  EXPECT_DOUBLE_EQ(PointSegmentDistance(Vec2(13, 4), Vec2(0, 0), Vec2(10, 0), &t), 5.0);
  EXPECT_DOUBLE_EQ(t, 1.0);
  EXPECT_DOUBLE_EQ(PolylineLength({Vec2(0, 0), Vec2(3, 4), Vec2(3, 14)}), 15.0);
}

// The grid index must agree with brute force, including long segments that
// span many cells and queries just inside / outside the radius.
TEST(SegmentIndex, MatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 300.0);
  std::vector<Polyline> lines;
  for (int l = 0; l < 40; ++l) {
    Polyline p;
    const int n = 2 + l % 4;
    for (int i = 0; i < n; ++i) p.emplace_back(u(rng), u(rng));
    lines.push_back(p);
  }
  const double radius = 4.0;
  const SegmentIndex index(lines, radius);
  int found = 0;
  for (int q = 0; q < 3000; ++q) {
    const Vec2 p(u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity();
    for (const Polyline& line : lines) {
      for (size_t k = 0; k + 1 < line.size(); ++k) {
        best = std::min(best, PointSegmentDistance(p, line[k], line[k + 1]));
      }
    }
    const NearestSegment hit = index.Nearest(p, radius);
    ASSERT_EQ(hit.found, best <= radius) << q;
    if (hit.found) {
      ++found;
      EXPECT_NEAR(hit.distance_m, best, 1e-12);
      EXPECT_NEAR((hit.point_m - p).norm(), best, 1e-9);
    }
  }
  EXPECT_GT(found, 100);  // the test exercises hits, not only misses
}

TEST(SegmentIndex, FilterAndTies) {
  // Two identical segments: the tie goes to the lower polyline unless it is
  // filtered out.
  const std::vector<Polyline> lines = {{Vec2(0, 0), Vec2(10, 0)}, {Vec2(0, 0), Vec2(10, 0)}};
  const SegmentIndex index(lines, 1.0);
  EXPECT_EQ(index.Nearest(Vec2(5, 0.5), 1.0).polyline, 0);
  EXPECT_EQ(index.Nearest(Vec2(5, 0.5), 1.0, [](int l, int) { return l != 0; }).polyline, 1);
  EXPECT_FALSE(index.Nearest(Vec2(5, 1.5), 1.0).found);
}

// Cells west and south of the origin (negative indices) get keys of their own;
// the sanitizer build checks the key is computed without undefined shifts.
TEST(Geometry, GridCellKeysAreDistinctAroundTheOrigin) {
  std::set<int64_t> keys;
  for (int64_t ix : {-70000LL, -2LL, -1LL, 0LL, 1LL, 70000LL}) {
    for (int64_t iy : {-70000LL, -2LL, -1LL, 0LL, 1LL, 70000LL}) keys.insert(GridCellKey(ix, iy));
  }
  EXPECT_EQ(keys.size(), 36u);
  EXPECT_EQ(GridCellKey(-1, -1), static_cast<int64_t>(0xffffffffffffffffULL));
}

}  // namespace
}  // namespace survey::eval
