#include "survey/geo/camera.h"

#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>

#include <cmath>

#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::geo {
namespace {

Eigen::Quaterniond YawPitchRoll(double yaw_deg, double pitch_deg, double roll_deg) {
  const double d = kPi / 180.0;
  return Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitX());
}

TEST(LocalNed, AxesPointNorthEastDown) {
  const LocalNed ned({-94.5, 37.08, 300.0});
  const Eigen::Vector3d origin = ned.NedFromGeodetic({-94.5, 37.08, 300.0});
  EXPECT_NEAR(origin.norm(), 0.0, 1e-6);
  // 1 km north along the meridian (GeographicLib's geodesic).
  double lat = 0, lon = 0;
  GeographicLib::Geodesic::WGS84().Direct(37.08, -94.5, 0.0, 1000.0, lat, lon);
  const Eigen::Vector3d north = ned.NedFromGeodetic({lon, lat, 300.0});
  EXPECT_NEAR(north.x(), 1000.0, 0.05);
  EXPECT_NEAR(north.y(), 0.0, 1e-6);
  EXPECT_GT(north.z(), 0.0);  // the ellipsoid falls away below the tangent plane
  GeographicLib::Geodesic::WGS84().Direct(37.08, -94.5, 90.0, 500.0, lat, lon);
  const Eigen::Vector3d east = ned.NedFromGeodetic({lon, lat, 300.0});
  EXPECT_NEAR(east.y(), 500.0, 0.05);
  const Eigen::Vector3d up = ned.NedFromGeodetic({-94.5, 37.08, 400.0});
  EXPECT_NEAR(up.z(), -100.0, 1e-6);
  const Geodetic back = ned.GeodeticFromNed({123.0, -45.0, -150.0});
  const Eigen::Vector3d again = ned.NedFromGeodetic(back);
  EXPECT_NEAR((again - Eigen::Vector3d(123.0, -45.0, -150.0)).norm(), 0.0, 1e-6);
}

TEST(PinholeCamera, FromHfovAndChecks) {
  const PinholeCamera c = PinholeCamera::FromHfov(640, 480, 60.0);
  EXPECT_NEAR(c.fx_px, 320.0 / std::tan(30.0 * kPi / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(c.cx_px, 319.5);
  EXPECT_DOUBLE_EQ(c.cy_px, 239.5);
  EXPECT_NEAR(c.HfovDeg(), 60.0, 1e-9);
  EXPECT_THROW(PinholeCamera::FromHfov(640, 480, 0.0), OptionError);
  EXPECT_THROW(PinholeCamera::FromHfov(640, 480, 175.0), OptionError);
  EXPECT_THROW(PinholeCamera::FromHfov(8, 480, 60.0), OptionError);
  PinholeCamera bad = c;
  bad.fx_px = -1.0;
  EXPECT_THROW(bad.Check(), OptionError);
  bad = c;
  bad.cx_px = 700.0;
  EXPECT_THROW(bad.Check(), OptionError);
  bad = c;
  bad.fy_px = std::nan("");
  EXPECT_THROW(bad.Check(), OptionError);
  bad = c;
  bad.fx_px = 1.0;  // 175 degrees wide
  EXPECT_THROW(bad.Check(), OptionError);
}

TEST(Camera, NadirLevelFlightSeesNorthAtTheTopOfTheImage) {
  const PinholeCamera c = PinholeCamera::FromHfov(640, 480, 60.0);
  // Level, heading north, 150 m above the ground plane at down = 0.
  const CameraPose pose = CameraPoseFromBody({0.0, 0.0, -150.0}, YawPitchRoll(0, 0, 0));
  const auto centre = GroundFromPixel(c, pose, 0.0, {c.cx_px, c.cy_px});
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->norm(), 0.0, 1e-9);
  const auto top = GroundFromPixel(c, pose, 0.0, {c.cx_px, 0.0});
  ASSERT_TRUE(top);
  EXPECT_GT(top->x(), 50.0);  // north
  EXPECT_NEAR(top->y(), 0.0, 1e-9);
  const auto right = GroundFromPixel(c, pose, 0.0, {639.0, c.cy_px});
  ASSERT_TRUE(right);
  EXPECT_NEAR(right->y(), 150.0 * std::tan(30.0 * kPi / 180.0) * 319.5 / 320.0, 1e-6);  // east
  // Heading east: the image top looks east.
  const CameraPose east = CameraPoseFromBody({0.0, 0.0, -150.0}, YawPitchRoll(90, 0, 0));
  const auto top_e = GroundFromPixel(c, east, 0.0, {c.cx_px, 0.0});
  ASSERT_TRUE(top_e);
  EXPECT_GT(top_e->y(), 50.0);
  EXPECT_NEAR(top_e->x(), 0.0, 1e-9);
  // Banked right (positive roll, right wing down) by 10 degrees: the belly and
  // the optical axis tilt to the left, so the centre ray hits west of below.
  const CameraPose banked = CameraPoseFromBody({0.0, 0.0, -150.0}, YawPitchRoll(0, 0, 10));
  const auto centre_b = GroundFromPixel(c, banked, 0.0, {c.cx_px, c.cy_px});
  ASSERT_TRUE(centre_b);
  EXPECT_NEAR(centre_b->y(), -150.0 * std::tan(10.0 * kPi / 180.0), 1e-6);
}

TEST(Camera, ProjectionRoundTripsAndTheHomographyAgrees) {
  PinholeCamera c;
  c.width_px = 1024;
  c.height_px = 768;
  c.fx_px = 900.0;
  c.fy_px = 905.0;
  c.cx_px = 515.0;
  c.cy_px = 380.0;
  c.Check();
  const CameraPose pose = CameraPoseFromBody({120.0, -40.0, -180.0}, YawPitchRoll(37, 4, -12));
  const double ground = 12.0;
  const Eigen::Matrix3d h = PixelFromGroundHomography(c, pose, ground);
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0),
                                    Eigen::Vector2d(1023, 0),
                                    Eigen::Vector2d(300, 700),
                                    Eigen::Vector2d(515, 380)}) {
    const auto g = GroundFromPixel(c, pose, ground, px);
    ASSERT_TRUE(g);
    const auto back = PixelFromGround(c, pose, ground, *g);
    ASSERT_TRUE(back);
    EXPECT_NEAR((*back - px).norm(), 0.0, 1e-8);
    const Eigen::Vector3d hp = h * Eigen::Vector3d(g->x(), g->y(), 1.0);
    EXPECT_NEAR((hp.head<2>() / hp.z() - px).norm(), 0.0, 1e-8);
  }
}

TEST(Camera, RaysAboveTheHorizonMissTheGround) {
  const PinholeCamera c = PinholeCamera::FromHfov(640, 480, 90.0);
  // Pitched up 80 degrees: the top of the image looks at the sky.
  const CameraPose pose = CameraPoseFromBody({0.0, 0.0, -100.0}, YawPitchRoll(0, 80, 0));
  EXPECT_FALSE(GroundFromPixel(c, pose, 0.0, {c.cx_px, 0.0}));
  EXPECT_FALSE(PixelFromGround(c, pose, 0.0, {-500.0, 0.0}));
}

}  // namespace
}  // namespace survey::geo
