// The shared misregistration estimator: a known translation and rotation
// recovered from intersections with outliers and missing points, its
// uncertainty, and the translation-only mode lineage matching uses.
#include "survey/ingest/misregistration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "survey/util/error.h"

namespace survey::ingest {
namespace {

// A grid of junctions (reference) and the newer survey seeing them moved by
// `truth` (newer = truth^-1(reference)) with noise, 20% missing, 10 outliers.
void MakePoints(const Misregistration& truth,
                std::vector<AlignmentPoint>* fresh,
                std::vector<AlignmentPoint>* reference) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      const cv::Point2d p(-400 + 110.0 * i, -400 + 110.0 * j);
      const int branches = 3 + (i + j) % 2;
      reference->push_back({p, branches});
      if (u(rng) < 0.2) continue;
      const cv::Point2d q = truth.Invert(p) + cv::Point2d(noise(rng), noise(rng));
      fresh->push_back({q, branches});
    }
  }
  for (int k = 0; k < 10; ++k) fresh->push_back({{-400 + 800 * u(rng), -400 + 800 * u(rng)}, 3});
}

TEST(Misregistration, RecoversTranslationAndRotation) {
  Misregistration truth;
  truth.centre_m = {10, -20};
  truth.offset_m = {2.4, -1.8};
  truth.rotation_rad = 0.2 * CV_PI / 180.0;
  std::vector<AlignmentPoint> fresh, reference;
  MakePoints(truth, &fresh, &reference);
  MisregistrationOptions o;
  o.estimate_rotation = true;
  const Misregistration m = EstimateMisregistration(fresh, reference, o);
  EXPECT_NEAR(m.rotation_deg(), 0.2, 0.03);
  EXPECT_GE(m.pairs, 40);
  double worst = 0.0;
  for (const AlignmentPoint& r : reference) {
    worst = std::max(worst, cv::norm(m.Apply(truth.Invert(r.en_m)) - r.en_m));
  }
  EXPECT_LT(worst, 0.3);
  // The uncertainty is the noise's: 0.3 m per axis, over ~50 pairs.
  EXPECT_NEAR(m.sigma_m, 0.3, 0.1);
  EXPECT_LT(m.offset_sigma_m, 0.08);
  EXPECT_GT(m.rotation_sigma_rad, 0.0);
  // Apply and Invert are inverse.
  const cv::Point2d p(123, -45);
  EXPECT_LT(cv::norm(m.Invert(m.Apply(p)) - p), 1e-9);
  EXPECT_NEAR(m.ApplyAzimuthDeg(90.0), 90.0 - m.rotation_deg(), 1e-9);
}

TEST(Misregistration, TranslationOnlyAndTooFewPairs) {
  Misregistration truth;
  truth.offset_m = {-0.5, -2.2};
  std::vector<AlignmentPoint> fresh, reference;
  MakePoints(truth, &fresh, &reference);
  const Misregistration m = EstimateMisregistration(fresh, reference, {});
  EXPECT_EQ(m.rotation_rad, 0.0);
  EXPECT_NEAR(m.offset_m.x, -0.5, 0.1);
  EXPECT_NEAR(m.offset_m.y, -2.2, 0.1);
  // Fewer than min_pairs pairs: the identity.
  std::vector<AlignmentPoint> few(fresh.begin(), fresh.begin() + 3);
  const Misregistration none = EstimateMisregistration(few, reference, {});
  EXPECT_EQ(none.pairs, 0);
  EXPECT_EQ(none.offset_m, cv::Point2d(0, 0));
  MisregistrationOptions bad;
  bad.estimate_scale = true;  // without the rotation
  EXPECT_THROW(EstimateMisregistration(fresh, reference, bad), OptionError);
}

}  // namespace
}  // namespace survey::ingest
