#include "survey/roads/spline.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>

namespace survey::roads {
namespace {

// A circular arc of radius r px sampled on the pixel grid (rounded, as a
// thinned skeleton would be).
std::vector<cv::Point2d> PixelArc(double r, double from_rad, double to_rad) {
  std::vector<cv::Point2d> chain;
  const int n = static_cast<int>(std::ceil(r * (to_rad - from_rad)));
  for (int i = 0; i <= n; ++i) {
    const double a = from_rad + (to_rad - from_rad) * i / n;
    cv::Point2d p(std::round(200 + r * std::cos(a)), std::round(200 + r * std::sin(a)));
    if (chain.empty() || chain.back() != p) chain.push_back(p);
  }
  return chain;
}

TEST(Spline, ArcCurvatureAndNodes) {
  const double r = 100.0;  // px; 50 m at 0.5 m GSD
  Centreline c = FitCentreline(PixelArc(r, 0.0, M_PI / 2), 0.5);
  // Interior curvature magnitude ~ 1/r.
  for (size_t i = c.curvature_per_px.size() / 4; i < 3 * c.curvature_per_px.size() / 4; ++i) {
    EXPECT_NEAR(std::abs(c.curvature_per_px[i]), 1.0 / r, 0.2 / r) << i;
  }
  // Fitted points lie on the circle within half a pixel.
  for (const auto& p : c.samples_px) EXPECT_NEAR(cv::norm(p - cv::Point2d(200, 200)), r, 0.6);
  EXPECT_NEAR(c.length_px, r * M_PI / 2, 2.0);
  // 90 degrees of turning with an 8 degree threshold: about 11 interior nodes.
  const int interior = static_cast<int>(c.node_indices.size()) - 2;
  EXPECT_GE(interior, 9);
  EXPECT_LE(interior, 12);
}

TEST(Spline, NoisyStraightRoadHasFewNodes) {
  std::vector<cv::Point2d> chain;
  for (int x = 0; x <= 300; ++x) chain.emplace_back(x, 50 + ((x / 7) % 2));  // 1 px jitter
  SplineOptions o;
  o.max_node_spacing_m = 1000.0;
  Centreline c = FitCentreline(chain, 0.5, o);
  EXPECT_LE(c.node_indices.size(), 4u) << "jitter must not create nodes";
  EXPECT_NEAR(c.samples_px.front().x, 0.0, 1.0);
  EXPECT_NEAR(c.samples_px.back().x, 300.0, 1.0);
  // With the default spacing cap (60 m = 120 px) nodes appear at least that often.
  Centreline capped = FitCentreline(chain, 0.5);
  EXPECT_GE(capped.node_indices.size(), 3u);
}

TEST(Spline, DegenerateChains) {
  Centreline c = FitCentreline({{5, 5}, {5, 5}}, 0.5);
  EXPECT_EQ(c.samples_px.size(), 1u);
  Centreline two = FitCentreline({{0, 0}, {10, 0}}, 0.5);
  EXPECT_NEAR(two.length_px, 10.0, 1e-6);
  EXPECT_THROW(FitCentreline({{0, 0}}, 0.5), CheckError);
}

}  // namespace
}  // namespace survey::roads
