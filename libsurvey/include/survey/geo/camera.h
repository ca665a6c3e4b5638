// Frames of the onboard side and the pinhole camera that looks down from the
// aircraft: the one contract the flight simulator (renders frames for a true
// pose) and the navigator (projects a frame's features to the ground with the
// predicted pose) share.
//
// Frames (right-handed; transforms are named target_from_source):
//   geodetic  WGS84 longitude, latitude (degrees), ellipsoidal height (m).
//   NED       local navigation frame: x north, y east, z down, metres, the
//             tangent frame at a fixed origin (LocalNed). GeographicLib's
//             LocalCartesian is ENU; LocalNed swaps the axes here, once.
//   body      FRD: x forward (nose), y right (starboard wing), z down.
//             Attitude is the rotation ned_from_body (Hamilton quaternion).
//   camera    OpenCV: x right in the image, y down in the image, z along
//             the optical axis (out of the lens).
//   pixel     OpenCV: (0, 0) is the CENTRE of the top-left pixel, x right,
//             y down (GDAL's pixel space has (0, 0) at that pixel's corner:
//             pixel_opencv = pixel_gdal - 0.5).
//
// Nadir mount: the optical axis is body down, the image's right is the right
// wing and the image's top is the nose: camera x = body y, camera y = -body x,
// camera z = body z.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <optional>

#include "survey/geo/georegistration.h"

namespace survey::geo {

// The tangent frame at `origin` (north, east, down) on the WGS84 ellipsoid;
// exact (GeographicLib::LocalCartesian, ECEF rotation), not a flat-earth
// approximation. Cheap to copy; thread-safe for concurrent const use.
class LocalNed {
 public:
  explicit LocalNed(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }

  Eigen::Vector3d NedFromGeodetic(const Geodetic& g) const;
  Geodetic GeodeticFromNed(const Eigen::Vector3d& ned_m) const;

 private:
  struct Impl;
  Geodetic origin_;
  std::shared_ptr<const Impl> impl_;
};

// Pinhole intrinsics, no distortion (OpenCV convention, see pixel above).
struct PinholeCamera {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;

  // Square pixels, principal point at the image centre ((w - 1) / 2,
  // (h - 1) / 2), fx from the horizontal field of view in (0, 170) degrees.
  // Throws OptionError for a field of view or size out of range.
  static PinholeCamera FromHfov(int width_px, int height_px, double hfov_deg);

  // Horizontal field of view, degrees.
  double HfovDeg() const;

  // Throws OptionError unless width_px and height_px are in [16, 16384],
  // fx_px and fy_px finite and > 0 with a field of view under 170 degrees in
  // both axes, and the principal point finite and inside the image.
  void Check() const;
};

enum class CameraMount { kNadir };

// Rotation body_from_camera of a mount.
Eigen::Matrix3d BodyFromCamera(CameraMount mount);

// Where the camera is and how it looks: its centre in NED metres and the
// rotation ned_from_camera.
struct CameraPose {
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ned_from_camera = Eigen::Matrix3d::Identity();
};

// The camera pose of an aircraft at `position_ned_m` with attitude
// `ned_from_body` (lever arm zero: the camera at the body origin).
CameraPose CameraPoseFromBody(const Eigen::Vector3d& position_ned_m,
                              const Eigen::Quaterniond& ned_from_body,
                              CameraMount mount = CameraMount::kNadir);

// The unit viewing ray of a pixel, in NED.
Eigen::Vector3d RayNedFromPixel(const PinholeCamera& camera,
                                const CameraPose& pose,
                                const Eigen::Vector2d& pixel);

// Where the ray of `pixel` meets the horizontal ground plane z = ground_down_m
// (NED down coordinate of the ground; the ground is below the camera when
// ground_down_m > pose.position_ned_m.z()): (north, east) metres, or nullopt
// when the ray does not go down to the plane (at or above the horizon).
std::optional<Eigen::Vector2d> GroundFromPixel(const PinholeCamera& camera,
                                               const CameraPose& pose,
                                               double ground_down_m,
                                               const Eigen::Vector2d& pixel);

// The pixel where the ground point (north, east, ground_down_m) appears, or
// nullopt when it is behind the camera. The pixel may be outside the image.
std::optional<Eigen::Vector2d> PixelFromGround(const PinholeCamera& camera,
                                               const CameraPose& pose,
                                               double ground_down_m,
                                               const Eigen::Vector2d& ground_ne_m);

// The homography pixel_from_ground of the plane z = ground_down_m: maps
// homogeneous (north, east, 1) to homogeneous pixels (OpenCV convention).
// Valid for points in front of the camera; invert it for ground_from_pixel.
Eigen::Matrix3d PixelFromGroundHomography(const PinholeCamera& camera,
                                          const CameraPose& pose,
                                          double ground_down_m);

}  // namespace survey::geo
