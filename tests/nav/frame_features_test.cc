#include "survey/nav/frame_features.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "survey/nav/matcher.h"
#include "survey/util/error.h"

#include "nav/nav_support.h"
#include "sim_support.h"
#include "test_support.h"

namespace survey::nav {
namespace {

double AngleDiffDeg(double a, double b) {
  double d = std::fmod(a - b + 540.0, 360.0) - 180.0;
  return std::abs(d);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

const testing::SceneWorld& World() {
  static const testing::SceneWorld world = [] {
    sim::SceneOptions o;
    o.seed = 104;
    o.years = 2;
    o.width_m = 768.0;
    o.height_m = 768.0;
    return testing::SceneWorld(o);
  }();
  return world;
}

// 1024x768, fx 800 px: 0.5 m nadir GSD at 400 m, a 512 m x 384 m footprint.
geo::PinholeCamera Camera() {
  geo::PinholeCamera c;
  c.width_px = 1024;
  c.height_px = 768;
  c.fx_px = c.fy_px = 800.0;
  c.cx_px = 511.5;
  c.cy_px = 383.5;
  return c;
}

struct Score {
  int truth = 0, found = 0;
  double median_position_m = 1e9, median_azimuth_deg = 1e9;
};

// Truth junctions well inside the footprint against the detected ones.
Score ScoreAgainstTruth(const GroundFeatures& f,
                        const geo::CameraPose& truth_pose,
                        const raster::Image& frame,
                        const Eigen::Vector2d& frame_offset_ne_m) {
  Score s;
  std::vector<double> pos, az;
  const geo::PinholeCamera camera = Camera();
  for (const testing::NedJunction& j : World().Junctions()) {
    // Seen by the camera at least 60 px (30 m) inside the frame, on imagery.
    const auto px = geo::PixelFromGround(camera, truth_pose, 0.0, j.ne_m);
    const double m = 60.0;
    if (!px || px->x() < m || px->y() < m || px->x() > camera.width_px - m ||
        px->y() > camera.height_px - m)
      continue;
    if (frame.valid.at<uint8_t>(static_cast<int>(px->y()), static_cast<int>(px->x())) == 0)
      continue;
    ++s.truth;
    double best = 1e9;
    const GroundIntersection* hit = nullptr;
    for (const GroundIntersection& g : f.intersections) {
      const double e = (g.position_ne_m - frame_offset_ne_m - j.ne_m).norm();
      if (e < best) best = e, hit = &g;
    }
    if (best > 3.0) continue;
    ++s.found;
    pos.push_back(best);
    if (hit->n_branches() == static_cast<int>(j.azimuths_deg.size())) {
      for (size_t k = 0; k < j.azimuths_deg.size(); ++k) {
        double b = 1e9;
        for (double a : hit->branch_azimuths_deg)
          b = std::min(b, AngleDiffDeg(a, j.azimuths_deg[k]));
        az.push_back(b);
      }
    }
  }
  s.median_position_m = Median(pos);
  s.median_azimuth_deg = Median(az);
  return s;
}

TEST(FrameFeatures, IntersectionsLandOnTheTruthInNed) {
  const auto& model = testing::ModelOfSeeds101To103();
  FrameFeatureExtractor extractor(model, features::ExtractOptions{}, Camera());
  // Level at two headings, then banked 15 degrees and pitched 5 (the view
  // runs off the scene: nodata in the frame).
  for (const auto& [heading, roll, pitch] :
       std::vector<std::array<double, 3>>{{0.0, 0.0, 0.0}, {30.0, 0.0, 0.0}, {60.0, 15.0, 5.0}}) {
    const Eigen::Vector2d at =
        roll != 0.0 ? Eigen::Vector2d(-150.0, 120.0) : Eigen::Vector2d(10.0, -20.0);
    const geo::CameraPose pose = testing::NadirPose(at, 400.0, heading, roll, pitch);
    const raster::Image frame = World().Render(Camera(), pose);
    if (roll != 0.0) {
      EXPECT_LT(static_cast<size_t>(cv::countNonZero(frame.valid)), frame.valid.total());
    }
    FrameTimes times;
    const GroundFeatures f = extractor.Extract(frame, 1.0, pose, 0.0, &times);
    const Score s = ScoreAgainstTruth(f, pose, frame, Eigen::Vector2d::Zero());
    std::printf(
        "heading %.0f: %zu intersections, %zu roads; truth %d, found %d within 3 m, median "
        "%.2f m, azimuth %.2f deg; grid %dx%d, projection %.1f ms, extraction %.1f ms\n",
        heading,
        f.intersections.size(),
        f.roads.size(),
        s.truth,
        s.found,
        s.median_position_m,
        s.median_azimuth_deg,
        extractor.last_grid().width(),
        extractor.last_grid().height(),
        times.projection_ms,
        times.extraction.total_ms());
    EXPECT_DOUBLE_EQ(f.time_s, 1.0);
    EXPECT_GE(s.truth, 8);
    EXPECT_GE(s.found, 0.8 * s.truth);
    EXPECT_LT(s.median_position_m, 1.5);
    EXPECT_LT(s.median_azimuth_deg, 2.0);
    EXPECT_FALSE(f.roads.empty());
  }
}

TEST(FrameFeatures, APredictedPoseErrorShiftsTheFeatures) {
  // The frame seen from the truth, projected with a pose 5 m north-east of
  // it: the features move by the same 5 m.
  const auto& model = testing::ModelOfSeeds101To103();
  FrameFeatureExtractor extractor(model, features::ExtractOptions{}, Camera());
  const geo::CameraPose truth = testing::NadirPose({0.0, 0.0}, 400.0, 10.0);
  geo::CameraPose predicted = truth;
  predicted.position_ned_m += Eigen::Vector3d(3.0, 4.0, 0.0);
  const GroundFeatures f = extractor.Extract(World().Render(Camera(), truth), 0.0, predicted, 0.0);
  EXPECT_NEAR((f.camera_ground_ne_m - Eigen::Vector2d(3.0, 4.0)).norm(), 0.0, 1e-9);
  const Score s =
      ScoreAgainstTruth(f, truth, World().Render(Camera(), truth), Eigen::Vector2d(3.0, 4.0));
  EXPECT_GE(s.found, 0.8 * s.truth);
  EXPECT_LT(s.median_position_m, 1.5);
}

TEST(FrameFeatures, APerturbedPoseIsRecoveredByTheMatcher) {
  // The map: the scene's first year as a store (truth junctions and roads);
  // the frame: the second year (other season, misregistered by up to 1.5 m,
  // a street removed and one built; the render undoes its misregistration,
  // so the camera sees the true ground), seen from the truth pose and projected
  // with a prediction 5 m and 1 degree off.
  testing::TempDir dir;
  const std::string db = dir.Path("truth.gpkg");
  World().WriteTruthStore(db, 0);
  const store::Store store(db, store::OpenMode::kReadOnly);
  const auto& model = testing::ModelOfSeeds101To103();
  FrameFeatureExtractor extractor(model, features::ExtractOptions{}, Camera());
  Matcher matcher(store, World().ned(), MatcherOptions{});
  int fixes = 0;
  for (const auto& [heading, offset] : std::vector<std::pair<double, Eigen::Vector2d>>{
           {20.0, {3.0, 4.0}}, {200.0, {-4.0, 3.0}}, {95.0, {0.0, -5.0}}}) {
    const geo::CameraPose truth = testing::NadirPose({15.0, 5.0}, 400.0, heading);
    const geo::CameraPose predicted =
        testing::NadirPose(Eigen::Vector2d(15.0, 5.0) + offset, 400.0, heading - 1.0);
    const GroundFeatures f =
        extractor.Extract(World().Render(Camera(), truth, 1), 0.0, predicted, 0.0);
    const MatchResult r =
        matcher.Match(f, predicted.position_ned_m.head<2>(), Eigen::Matrix2d::Identity() * 25.0);
    const Eigen::Vector2d error = r.fix.position_ne_m - truth.position_ned_m.head<2>();
    std::printf(
        "heading %.0f, offset (%.0f, %.0f): %d intersections, %zu roads; %s %s, %d "
        "matched, error %.2f m, heading correction %.2f deg\n",
        heading,
        offset.x(),
        offset.y(),
        static_cast<int>(f.intersections.size()),
        f.roads.size(),
        ToString(r.thread),
        ToString(r.status),
        r.matched,
        error.norm(),
        r.fix.heading_correction_deg);
    ASSERT_EQ(r.status, MatchStatus::kFix) << r.reason;
    EXPECT_EQ(r.thread, MatchThread::kPattern);
    EXPECT_GE(r.matched, 4);
    EXPECT_LT(error.norm(), 1.0);
    EXPECT_LT(error.dot(r.fix.covariance_ne_m2.inverse() * error), 9.21);  // chi2 2 dof 99%
    EXPECT_NEAR(r.fix.heading_correction_deg, 1.0, 0.3);
    ++fixes;
  }
  EXPECT_EQ(fixes, 3);
}

TEST(FrameFeatures, RoadsAloneAreMatchedByCurvature) {
  // The same frames with their intersections dropped: the spline thread.
  testing::TempDir dir;
  const std::string db = dir.Path("truth.gpkg");
  World().WriteTruthStore(db, 0);
  const store::Store store(db, store::OpenMode::kReadOnly);
  FrameFeatureExtractor extractor(
      testing::ModelOfSeeds101To103(), features::ExtractOptions{}, Camera());
  Matcher matcher(store, World().ned(), MatcherOptions{});
  int fixes = 0;
  for (const auto& [heading, offset] : std::vector<std::pair<double, Eigen::Vector2d>>{
           {20.0, {3.0, 4.0}}, {200.0, {-4.0, 3.0}}, {95.0, {0.0, -5.0}}}) {
    const geo::CameraPose truth = testing::NadirPose({15.0, 5.0}, 400.0, heading);
    const geo::CameraPose predicted =
        testing::NadirPose(Eigen::Vector2d(15.0, 5.0) + offset, 400.0, heading);
    GroundFeatures f = extractor.Extract(World().Render(Camera(), truth, 1), 0.0, predicted, 0.0);
    f.intersections.clear();
    for (GroundRoad& r : f.roads) r.from_intersection = r.to_intersection = -1;
    const MatchResult r =
        matcher.Match(f, predicted.position_ned_m.head<2>(), Eigen::Matrix2d::Identity() * 25.0);
    const Eigen::Vector2d error = r.fix.position_ne_m - truth.position_ned_m.head<2>();
    const double nees =
        r.fix.dof == 2 ? error.dot(r.fix.covariance_ne_m2.inverse() * error)
                       : std::pow(error.dot(r.fix.constrained_direction_ne), 2) / r.fix.variance_m2;
    std::printf(
        "roads only, heading %.0f: %s %s dof %d, error %.2f m (across %.2f m), "
        "normalised squared error %.2f, matching %.2f ms %s\n",
        heading,
        ToString(r.thread),
        ToString(r.status),
        r.fix.dof,
        error.norm(),
        std::abs(error.dot(r.fix.constrained_direction_ne)),
        nees,
        r.match_ms,
        r.reason.c_str());
    EXPECT_EQ(r.thread, MatchThread::kSpline);
    // No fix is allowed (a second road section must agree, matcher.h); a
    // fix must hold its covariance.
    if (r.status == MatchStatus::kFix) {
      ++fixes;
      EXPECT_LT(nees, 9.21);  // chi-square 2 dof, 99%
      EXPECT_GE(r.matched, 2);
      if (r.fix.dof == 2)
        EXPECT_LT(error.norm(), 1.5);
      else
        EXPECT_LT(std::abs(error.dot(r.fix.constrained_direction_ne)), 1.5);
    }
  }
  EXPECT_GE(fixes, 2);  // measured: 2 of 3 (heading 20: no second section agreed)
}

TEST(FrameFeatures, RejectsBadInput) {
  const auto& model = testing::ModelOfSeeds101To103();
  geo::PinholeCamera bad = Camera();
  bad.fx_px = -1.0;
  EXPECT_THROW(FrameFeatureExtractor(model, features::ExtractOptions{}, bad), OptionError);
  FrameGridOptions g;
  g.gsd_m = 0.01;
  EXPECT_THROW(FrameFeatureExtractor(model, features::ExtractOptions{}, Camera(), g), OptionError);
  FrameFeatureExtractor extractor(model, features::ExtractOptions{}, Camera());
  raster::Image small;
  small.colour = cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(extractor.Extract(small, 0.0, testing::NadirPose({0, 0}, 400, 0), 0.0), CheckError);
  // A camera above the ground plane's far side sees nothing.
  const raster::Image frame = World().Render(Camera(), testing::NadirPose({0, 0}, 400, 0));
  EXPECT_TRUE(extractor.Extract(frame, 0.0, testing::NadirPose({0, 0}, 400, 0), -500.0)
                  .intersections.empty());
}

}  // namespace
}  // namespace survey::nav
