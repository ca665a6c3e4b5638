#include "survey/roads/spline.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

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

// B-spline basis function i of `degree` at t, by its recursive definition.
double BasisFunction(const std::vector<double>& knots, int i, int degree, double t) {
  if (degree == 0) return knots[i] <= t && t < knots[i + 1] ? 1.0 : 0.0;
  double v = 0.0;
  const double left = knots[i + degree] - knots[i];
  const double right = knots[i + degree + 1] - knots[i + 1];
  if (left > 0.0) v += (t - knots[i]) / left * BasisFunction(knots, i, degree - 1, t);
  if (right > 0.0) {
    v += (knots[i + degree + 1] - t) / right * BasisFunction(knots, i + 1, degree - 1, t);
  }
  return v;
}

// The fit as spline.h states it, plainly: the whole design matrix B, the
// penalty as a matrix D, (B^T B + lambda D^T D) c = B^T p, three fits with
// the foot points in between. Returns the last fit's samples.
std::vector<cv::Point2d> ReferenceSamples(const std::vector<cv::Point2d>& chain,
                                          double gsd_m,
                                          const SplineOptions& o) {
  const int m = static_cast<int>(chain.size());
  std::vector<double> s(m, 0.0);
  for (int i = 1; i < m; ++i) s[i] = s[i - 1] + cv::norm(chain[i] - chain[i - 1]);
  std::vector<cv::Point2d> samples;
  for (int fit = 0; fit < 3; ++fit) {
    const double length = s.back();
    const int segments =
        std::max(1, static_cast<int>(std::lround(length / (o.knot_spacing_m / gsd_m))));
    const int n = segments + 3;
    std::vector<double> knots(4, 0.0);
    for (int i = 1; i < segments; ++i) knots.push_back(length * i / segments);
    knots.insert(knots.end(), 4, length);
    auto row = [&](double t) {
      Eigen::RowVectorXd r(n);
      for (int j = 0; j < n; ++j)
        r(j) = BasisFunction(knots, j, 3, std::min(t, length * (1 - 1e-12)));
      return r;
    };
    Eigen::MatrixXd b(m, n), p(m, 2);
    for (int i = 0; i < m; ++i) {
      b.row(i) = row(s[i]);
      p(i, 0) = chain[i].x;
      p(i, 1) = chain[i].y;
    }
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(std::max(0, n - 2), n);
    const double h = length / segments;
    auto greville = [&](int i) { return (knots[i + 1] + knots[i + 2] + knots[i + 3]) / 3.0; };
    for (int i = 0; i + 2 < n; ++i) {
      d(i, i) = h / std::max(1e-9, greville(i + 1) - greville(i));
      d(i, i + 2) = h / std::max(1e-9, greville(i + 2) - greville(i + 1));
      d(i, i + 1) = -(d(i, i) + d(i, i + 2));
    }
    const double lambda = o.smoothing * m / n;
    const Eigen::MatrixXd ctrl =
        (b.transpose() * b + lambda * d.transpose() * d).ldlt().solve(b.transpose() * p);
    const int n_samples =
        std::max(2, static_cast<int>(std::ceil(length / (o.sample_spacing_m / gsd_m))) + 1);
    samples.clear();
    for (int i = 0; i < n_samples; ++i) {
      const Eigen::RowVectorXd q = row(length * i / (n_samples - 1)) * ctrl;
      samples.emplace_back(q(0), q(1));
    }
    if (fit == 2) break;
    // Foot points: along the samples while the next one is no farther, then
    // onto that sample's segment; never decreasing, from the first one's.
    std::vector<double> arc(n_samples, 0.0);
    for (int i = 1; i < n_samples; ++i) arc[i] = arc[i - 1] + cv::norm(samples[i] - samples[i - 1]);
    int j = 0;
    for (int i = 0; i < m; ++i) {
      while (j + 1 < n_samples &&
             cv::norm(chain[i] - samples[j + 1]) <= cv::norm(chain[i] - samples[j]))
        ++j;
      const int k = std::min(j, n_samples - 2);
      const cv::Point2d seg = samples[k + 1] - samples[k];
      const double u = seg.dot(seg) > 0.0
                           ? std::clamp((chain[i] - samples[k]).dot(seg) / seg.dot(seg), 0.0, 1.0)
                           : 0.0;
      const double t = seg.dot(seg) > 0.0 ? arc[k] + u * cv::norm(seg) : arc[j];
      s[i] = i > 0 ? std::max(s[i - 1], t) : t;
    }
    const double s0 = s[0];
    for (double& v : s) v -= s0;
  }
  return samples;
}

// Random walks of pixels, a few turning ones long enough for many knot
// spans: the fit equals the plain one (to rounding).
TEST(Spline, EqualsThePlainLeastSquaresFit) {
  cv::RNG rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<cv::Point2d> chain = {{100, 100}};
    double heading = rng.uniform(0.0, 2 * M_PI);
    const int n = rng.uniform(5, 400);
    cv::Point2d at = chain[0];
    for (int i = 0; i < n; ++i) {
      heading += rng.gaussian(0.08);
      at += cv::Point2d(std::cos(heading), std::sin(heading));
      const cv::Point2d pixel(std::round(at.x), std::round(at.y));
      if (pixel != chain.back()) chain.push_back(pixel);
    }
    if (chain.size() < 2) continue;
    SplineOptions o;
    o.knot_spacing_m = rng.uniform(3.0, 15.0);
    const Centreline c = FitCentreline(chain, 0.5, o);
    const std::vector<cv::Point2d> reference = ReferenceSamples(chain, 0.5, o);
    ASSERT_EQ(c.samples_px.size(), reference.size()) << trial;
    for (size_t i = 0; i < reference.size(); ++i) {
      EXPECT_NEAR(c.samples_px[i].x, reference[i].x, 1e-6) << trial << " " << i;
      EXPECT_NEAR(c.samples_px[i].y, reference[i].y, 1e-6) << trial << " " << i;
    }
  }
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
