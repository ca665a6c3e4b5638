#include "survey/flight/render.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "survey/flight/recording.h"
#include "survey/geo/georegistration.h"
#include "survey/raster/raster.h"
#include "survey/util/error.h"

#include "test_support.h"

namespace survey::flight {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kGsd = 0.5;

// A dark 0.5 m raster (UTM 15N, 1200 x 1000 px, optionally with a rotated
// geotransform) with bright Gaussian dots (sigma 1 m) on a 40 m lattice.
struct DotScene {
  std::string path;
  raster::GeoRef georef;
  std::vector<cv::Point2d> dots_px;  // GDAL pixel coordinates of the dot centres
};

DotScene MakeScene(const testing::TempDir& tmp, double rotation_deg) {
  DotScene s;
  s.path = tmp.Path(StrCat("dots_", rotation_deg, ".tif"));
  const int w = 1200, h = 1000;
  s.georef = raster::GeoRef::FromEpsg(32615, 362000.0, 4105000.0, kGsd);
  const double c = std::cos(rotation_deg * kDeg), sn = std::sin(rotation_deg * kDeg);
  s.georef.map_from_pixel.gt = {362000.0, kGsd * c, kGsd * sn, 4105000.0, kGsd * sn, -kGsd * c};
  cv::Mat3b image(h, w, cv::Vec3b(20, 20, 20));
  for (double y = 37.3; y < h - 10; y += 80.0) {
    for (double x = 41.7; x < w - 10; x += 80.0) s.dots_px.emplace_back(x, y);
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // The nearest dot (on the lattice) decides the pixel.
      const double cx = 41.7 + 80.0 * std::round((x + 0.5 - 41.7) / 80.0);
      const double cy = 37.3 + 80.0 * std::round((y + 0.5 - 37.3) / 80.0);
      const double r2 = (std::pow(x + 0.5 - cx, 2) + std::pow(y + 0.5 - cy, 2)) * kGsd * kGsd;
      const int v = static_cast<int>(20 + 220 * std::exp(-r2 / 2.0));
      image(y, x) = cv::Vec3b(v, v, v);
    }
  }
  raster::WriteGeoTiff(s.path, image, s.georef);
  return s;
}

// The intensity centroid of the frame around `guess` (frame pixels).
std::optional<cv::Point2d> Centroid(const RenderedFrame& f, const cv::Point2d& guess, int radius) {
  double sw = 0, sx = 0, sy = 0;
  for (int y = static_cast<int>(guess.y) - radius; y <= guess.y + radius; ++y) {
    for (int x = static_cast<int>(guess.x) - radius; x <= guess.x + radius; ++x) {
      if (x < 0 || y < 0 || x >= f.bgr.cols || y >= f.bgr.rows) return std::nullopt;
      if (!f.valid.at<uint8_t>(y, x)) return std::nullopt;
      const double v = std::max(0, f.bgr.at<cv::Vec3b>(y, x)[1] - 20);
      sw += v;
      sx += v * x;
      sy += v * y;
    }
  }
  if (sw <= 0) return std::nullopt;
  return cv::Point2d(sx / sw, sy / sw);
}

void CheckDotsLandWherePredicted(double rotation_deg) {
  testing::TempDir tmp;
  const DotScene scene = MakeScene(tmp, rotation_deg);
  const geo::Georegistration georeg(scene.georef);
  // Origin at the scene's centre pixel, ground at 0 m.
  const geo::Geodetic origin = georeg.GeodeticFromPixel({600, 500});
  const geo::LocalNed ned(origin);
  const geo::PinholeCamera camera = geo::PinholeCamera::FromHfov(640, 480, 50.0);
  FrameRenderer renderer(scene.path, ned, 0.0, camera);
  // Banked 20 degrees, pitched 5, heading 30, 120 m up, off the origin.
  const geo::CameraPose pose = geo::CameraPoseFromBody(
      Eigen::Vector3d(12.0, -7.0, -120.0), NedFromBodyRpy(20 * kDeg, 5 * kDeg, 30 * kDeg));
  const RenderedFrame frame = renderer.Render(pose);
  // Windowed: far less than the raster was read.
  EXPECT_LT(frame.window.area(), 1200 * 1000 / 2);
  int checked = 0;
  double worst = 0.0;
  for (const cv::Point2d& dot : scene.dots_px) {
    const geo::Geodetic g = georeg.GeodeticFromPixel(dot);
    const Eigen::Vector3d p = ned.NedFromGeodetic(g);
    const auto predicted = geo::PixelFromGround(camera, pose, 0.0, p.head<2>());
    if (!predicted) continue;
    const cv::Point2d guess(predicted->x(), predicted->y());
    const auto found = Centroid(frame, guess, 12);
    if (!found) continue;
    const double error = std::hypot(found->x - guess.x, found->y - guess.y);
    worst = std::max(worst, error);
    EXPECT_LT(error, 0.5) << "dot at raster " << dot << ", predicted " << guess << ", found "
                          << *found;
    ++checked;
  }
  std::printf("rotation %.0f deg: %d dots, worst %.3f px\n", rotation_deg, checked, worst);
  EXPECT_GE(checked, 6);
}

TEST(Render, KnownGroundPointsLandAtThePredictedPixel) { CheckDotsLandWherePredicted(0.0); }

TEST(Render, RotatedGeotransform) { CheckDotsLandWherePredicted(25.0); }

TEST(Render, NodataOutsideTheRaster) {
  testing::TempDir tmp;
  const DotScene scene = MakeScene(tmp, 0.0);
  const geo::Georegistration georeg(scene.georef);
  // The origin 20 m inside the west edge: the west part of the frame is off
  // the raster.
  const geo::LocalNed ned(georeg.GeodeticFromPixel({40, 500}));
  const geo::PinholeCamera camera = geo::PinholeCamera::FromHfov(320, 240, 60.0);
  FrameRenderer renderer(scene.path, ned, 0.0, camera);
  // Heading north: the image's left is west.
  const geo::CameraPose pose =
      geo::CameraPoseFromBody(Eigen::Vector3d(0, 0, -100.0), NedFromBodyRpy(0, 0, 0));
  const RenderedFrame frame = renderer.Render(pose);
  EXPECT_GT(frame.valid_fraction, 0.3);
  EXPECT_LT(frame.valid_fraction, 0.7);
  int inside = 0, outside = 0;
  for (int y = 0; y < camera.height_px; y += 7) {
    for (int x = 0; x < camera.width_px; x += 7) {
      const auto ground = geo::GroundFromPixel(camera, pose, 0.0, Eigen::Vector2d(x, y));
      const cv::Point2d r = renderer.RasterPixelOfGround(*ground);
      const bool in = r.x > 1.0 && r.y > 1.0 && r.x < 1199.0 && r.y < 999.0;
      const bool out = r.x < -1.0;
      if (in) {
        EXPECT_EQ(frame.valid.at<uint8_t>(y, x), 255) << x << "," << y;
        ++inside;
      }
      if (out) {
        EXPECT_EQ(frame.valid.at<uint8_t>(y, x), 0) << x << "," << y;
        EXPECT_EQ(frame.bgr.at<cv::Vec3b>(y, x), cv::Vec3b(0, 0, 0));
        ++outside;
      }
    }
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 100);
  // Entirely off the raster: all nodata, nothing read.
  const RenderedFrame off = renderer.Render(
      geo::CameraPoseFromBody(Eigen::Vector3d(0, -2000, -100.0), NedFromBodyRpy(0, 0, 0)));
  EXPECT_EQ(off.valid_fraction, 0.0);
  EXPECT_TRUE(off.window.empty());
}

TEST(Render, EffectsAreDeterministic) {
  testing::TempDir tmp;
  const DotScene scene = MakeScene(tmp, 0.0);
  const geo::Georegistration georeg(scene.georef);
  const geo::LocalNed ned(georeg.GeodeticFromPixel({600, 500}));
  const geo::PinholeCamera camera = geo::PinholeCamera::FromHfov(160, 120, 60.0);
  FrameEffects effects;
  effects.noise_sigma = 5.0;
  effects.blur_px = 1.0;
  effects.brightness_gain = 1.2;
  FrameRenderer a(scene.path, ned, 0.0, camera, effects, 3),
      b(scene.path, ned, 0.0, camera, effects, 3);
  FrameRenderer plain(scene.path, ned, 0.0, camera);
  const geo::CameraPose pose =
      geo::CameraPoseFromBody(Eigen::Vector3d(0, 0, -100.0), NedFromBodyRpy(0, 0, 0));
  const RenderedFrame fa = a.Render(pose, 4), fb = b.Render(pose, 4), fc = a.Render(pose, 5);
  const RenderedFrame fp = plain.Render(pose, 4);
  EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa.bgr, fc.bgr, cv::NORM_INF), 0.0);  // other frame, other noise
  // Brighter on average by about the gain.
  EXPECT_NEAR(cv::mean(fa.bgr)[1] / cv::mean(fp.bgr)[1], 1.2, 0.05);
}

}  // namespace
}  // namespace survey::flight
