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

// Winding streets (reference) and the newer survey seeing them through
// truth^-1 with 0.3 m noise, every fifth street missing and two extra ones.
void MakeLines(const Misregistration& truth,
               int streets,
               std::vector<AlignmentLine>* fresh,
               std::vector<AlignmentLine>* reference,
               uint32_t seed = 5) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < streets + 2; ++k) {
    // A gently curving street of 60-160 m in a random direction.
    const double heading = u(rng) * CV_PI, bend = (u(rng) - 0.5) * 0.02;
    cv::Point2d p(-80 + 160 * u(rng), -80 + 160 * u(rng));
    AlignmentLine line;
    double a = heading;
    const int vertices = 12 + static_cast<int>(20 * u(rng));
    for (int i = 0; i < vertices; ++i) {
      line.push_back(p);
      p += 5.0 * cv::Point2d(std::cos(a), std::sin(a));
      a += bend * 5.0;
    }
    if (k < streets) reference->push_back(line);
    if (k % 5 == 4) continue;
    AlignmentLine seen;
    for (const cv::Point2d& q : line)
      seen.push_back(truth.Invert(q) + cv::Point2d(noise(rng), noise(rng)));
    fresh->push_back(seen);
  }
}

double WorstOver(const Misregistration& m,
                 const Misregistration& truth,
                 const std::vector<AlignmentLine>& reference) {
  double worst = 0.0;
  for (const AlignmentLine& l : reference)
    for (const cv::Point2d& p : l) worst = std::max(worst, cv::norm(m.Apply(truth.Invert(p)) - p));
  return worst;
}

TEST(MisregistrationCentrelines, RecoversShiftsAndRotationFromFewStreets) {
  // Shifts up to 12 m in every direction, with 0.3 deg of rotation, from 6
  // streets (a scene with one or two intersections).
  int trials = 0, estimated = 0;
  for (const cv::Point2d shift : {cv::Point2d(0.0, 5.0),
                                  cv::Point2d(0.0, -5.0),
                                  cv::Point2d(3.0, 4.0),
                                  cv::Point2d(-8.0, 9.0),
                                  cv::Point2d(12.0, 0.0)}) {
    for (uint32_t seed : {1u, 2u, 3u}) {
      Misregistration truth;
      truth.centre_m = {5, -5};
      truth.offset_m = shift;
      truth.rotation_rad = 0.3 * CV_PI / 180.0;
      std::vector<AlignmentLine> fresh, reference;
      MakeLines(truth, 6, &fresh, &reference, seed);
      MisregistrationOptions o;
      o.estimate_rotation = true;
      const Misregistration m = EstimateMisregistrationFromCentrelines(fresh, reference, o);
      ++trials;
      if (m.pairs == 0) {
        // Only when the streets happen to run one way.
        EXPECT_NE(m.note.find("one way"), std::string::npos) << m.note;
        continue;
      }
      EXPECT_EQ(m.method, "centrelines");
      ++estimated;
      EXPECT_LT(WorstOver(m, truth, reference), 0.5)
          << "shift " << shift << " seed " << seed << ": got (" << m.offset_m.x << ", "
          << m.offset_m.y << ") " << m.rotation_deg() << " deg";
      // The noise's level, an honest (non-zero, small) uncertainty.
      EXPECT_NEAR(m.sigma_m, 0.3, 0.15);
      EXPECT_GT(m.offset_sigma_m, 0.0);
      EXPECT_LT(m.offset_sigma_m, 0.3);
      EXPECT_GT(m.rotation_sigma_rad, 0.0);
    }
  }
  EXPECT_EQ(trials, 15);
  EXPECT_GE(estimated, 13);
}

TEST(MisregistrationCentrelines, TranslationOnlyParallelStreetsAndTooFew) {
  Misregistration truth;
  truth.offset_m = {-2.0, 4.0};
  std::vector<AlignmentLine> fresh, reference;
  MakeLines(truth, 8, &fresh, &reference);
  const Misregistration m = EstimateMisregistrationFromCentrelines(fresh, reference, {});
  EXPECT_EQ(m.rotation_rad, 0.0);
  EXPECT_NEAR(m.offset_m.x, -2.0, 0.2);
  EXPECT_NEAR(m.offset_m.y, 4.0, 0.2);
  // Parallel streets: the shift along them cannot be seen.
  std::vector<AlignmentLine> along, along_ref;
  for (int k = 0; k < 5; ++k) {
    AlignmentLine l;
    for (int i = 0; i < 40; ++i) l.push_back({-100.0 + 5 * i, 30.0 * k});
    along_ref.push_back(l);
    for (auto& p : l) p = truth.Invert(p);
    along.push_back(l);
  }
  const Misregistration parallel = EstimateMisregistrationFromCentrelines(along, along_ref, {});
  EXPECT_EQ(parallel.pairs, 0);
  EXPECT_NE(parallel.note.find("one way"), std::string::npos) << parallel.note;
  // A stub: too few samples.
  const Misregistration none =
      EstimateMisregistrationFromCentrelines({{{0, 0}, {10, 0}}}, along_ref, {});
  EXPECT_EQ(none.pairs, 0);
  EXPECT_EQ(none.offset_m, cv::Point2d(0, 0));
  EXPECT_FALSE(none.note.empty());
}

TEST(Misregistration, SummaryIsOneLineWithTheMethod) {
  Misregistration m;
  EXPECT_EQ(m.Summary(), "(0.00, 0.00) m +- 0.00, rotation 0.000 deg +- 0.000, 0 inliers (none)");
  m.offset_m = {-0.556, 2.35};
  m.offset_sigma_m = 0.47;
  m.rotation_rad = -0.1 * CV_PI / 180.0;
  m.rotation_sigma_rad = 0.09 * CV_PI / 180.0;
  m.pairs = 8;
  m.method = "intersections";
  EXPECT_EQ(m.Summary(),
            "(-0.56, 2.35) m +- 0.47, rotation -0.100 deg +- 0.090, 8 inliers (intersections)");
}

}  // namespace
}  // namespace survey::ingest
