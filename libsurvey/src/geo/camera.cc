#include "survey/geo/camera.h"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>

#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::geo {
namespace {

constexpr double kMaxFovDeg = 170.0;

double FovDeg(int size_px, double focal_px) {
  return 2.0 * std::atan(0.5 * size_px / focal_px) * 180.0 / kPi;
}

Eigen::Matrix3d Intrinsics(const PinholeCamera& c) {
  Eigen::Matrix3d k;
  k << c.fx_px, 0.0, c.cx_px, 0.0, c.fy_px, c.cy_px, 0.0, 0.0, 1.0;
  return k;
}

}  // namespace

struct LocalNed::Impl {
  GeographicLib::LocalCartesian enu;
};

LocalNed::LocalNed(const Geodetic& origin)
    : origin_(origin),
      impl_(std::make_shared<const Impl>(
          Impl{GeographicLib::LocalCartesian(origin.lat_deg, origin.lon_deg, origin.height_m)})) {}

Eigen::Vector3d LocalNed::NedFromGeodetic(const Geodetic& g) const {
  double east = 0, north = 0, up = 0;
  impl_->enu.Forward(g.lat_deg, g.lon_deg, g.height_m, east, north, up);
  return {north, east, -up};
}

Geodetic LocalNed::GeodeticFromNed(const Eigen::Vector3d& ned_m) const {
  Geodetic g;
  impl_->enu.Reverse(ned_m.y(), ned_m.x(), -ned_m.z(), g.lat_deg, g.lon_deg, g.height_m);
  return g;
}

PinholeCamera PinholeCamera::FromHfov(int width_px, int height_px, double hfov_deg) {
  if (!(hfov_deg > 0.0 && hfov_deg < kMaxFovDeg)) {
    throw OptionError(StrCat("camera hfov_deg must be in (0, 170), got ", hfov_deg));
  }
  PinholeCamera c;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = 0.5 * width_px / std::tan(0.5 * hfov_deg * kPi / 180.0);
  c.fy_px = c.fx_px;
  c.cx_px = 0.5 * (width_px - 1);
  c.cy_px = 0.5 * (height_px - 1);
  c.Check();
  return c;
}

double PinholeCamera::HfovDeg() const { return FovDeg(width_px, fx_px); }

void PinholeCamera::Check() const {
  if (width_px < 16 || width_px > 16384 || height_px < 16 || height_px > 16384) {
    throw OptionError(StrCat(
        "camera width_px and height_px must be in [16, 16384], got ", width_px, " x ", height_px));
  }
  if (!(std::isfinite(fx_px) && fx_px > 0.0 && std::isfinite(fy_px) && fy_px > 0.0)) {
    throw OptionError(
        StrCat("camera fx_px and fy_px must be finite and > 0, got ", fx_px, " and ", fy_px));
  }
  if (!(FovDeg(width_px, fx_px) < kMaxFovDeg && FovDeg(height_px, fy_px) < kMaxFovDeg)) {
    throw OptionError(StrCat("camera field of view must be under 170 degrees; fx_px ",
                             fx_px,
                             " and fy_px ",
                             fy_px,
                             " give ",
                             FovDeg(width_px, fx_px),
                             " x ",
                             FovDeg(height_px, fy_px)));
  }
  if (!(std::isfinite(cx_px) && std::isfinite(cy_px) && cx_px >= -0.5 && cx_px <= width_px - 0.5 &&
        cy_px >= -0.5 && cy_px <= height_px - 0.5)) {
    throw OptionError(
        StrCat("camera principal point (cx_px, cy_px) must be inside the image, got (",
               cx_px,
               ", ",
               cy_px,
               ")"));
  }
}

Eigen::Matrix3d BodyFromCamera(CameraMount mount) {
  SURVEY_CHECK(mount == CameraMount::kNadir);
  Eigen::Matrix3d r;
  // Columns: the camera's x, y, z axes in body coordinates.
  r << 0.0, -1.0, 0.0,  //
      1.0, 0.0, 0.0,    //
      0.0, 0.0, 1.0;
  return r;
}

CameraPose CameraPoseFromBody(const Eigen::Vector3d& position_ned_m,
                              const Eigen::Quaterniond& ned_from_body,
                              CameraMount mount) {
  CameraPose pose;
  pose.position_ned_m = position_ned_m;
  pose.ned_from_camera = ned_from_body.normalized().toRotationMatrix() * BodyFromCamera(mount);
  return pose;
}

Eigen::Vector3d RayNedFromPixel(const PinholeCamera& camera,
                                const CameraPose& pose,
                                const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d ray_camera(
      (pixel.x() - camera.cx_px) / camera.fx_px, (pixel.y() - camera.cy_px) / camera.fy_px, 1.0);
  return (pose.ned_from_camera * ray_camera).normalized();
}

std::optional<Eigen::Vector2d> GroundFromPixel(const PinholeCamera& camera,
                                               const CameraPose& pose,
                                               double ground_down_m,
                                               const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d ray = RayNedFromPixel(camera, pose, pixel);
  const double drop_m = ground_down_m - pose.position_ned_m.z();
  // The ray must go towards the plane: down when the plane is below.
  if (!(ray.z() * drop_m > 1e-9 * std::abs(drop_m))) return std::nullopt;
  const double t = drop_m / ray.z();
  const Eigen::Vector3d p = pose.position_ned_m + t * ray;
  return Eigen::Vector2d(p.x(), p.y());
}

std::optional<Eigen::Vector2d> PixelFromGround(const PinholeCamera& camera,
                                               const CameraPose& pose,
                                               double ground_down_m,
                                               const Eigen::Vector2d& ground_ne_m) {
  const Eigen::Vector3d p_ned(ground_ne_m.x(), ground_ne_m.y(), ground_down_m);
  const Eigen::Vector3d p = pose.ned_from_camera.transpose() * (p_ned - pose.position_ned_m);
  if (!(p.z() > 0.0)) return std::nullopt;
  return Eigen::Vector2d(camera.fx_px * p.x() / p.z() + camera.cx_px,
                         camera.fy_px * p.y() / p.z() + camera.cy_px);
}

Eigen::Matrix3d PixelFromGroundHomography(const PinholeCamera& camera,
                                          const CameraPose& pose,
                                          double ground_down_m) {
  const Eigen::Matrix3d camera_from_ned = pose.ned_from_camera.transpose();
  Eigen::Matrix3d m;
  m.col(0) = camera_from_ned.col(0);
  m.col(1) = camera_from_ned.col(1);
  m.col(2) = camera_from_ned.col(2) * ground_down_m - camera_from_ned * pose.position_ned_m;
  return Intrinsics(camera) * m;
}

}  // namespace survey::geo
