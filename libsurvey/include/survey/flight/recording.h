// A flight recording: what the aircraft's sensors saw (IMU, barometer, camera
// frames) and the truth, in one directory, so the navigator runs on recorded
// data (`survey navigate`) as well as on a live simulation (`survey fly`).
//
// Layout of a recording directory DIR (format "survey-flight-recording",
// format_version 1; the README's "Flight recordings" section has examples):
//   flight.json   metadata: {"format", "format_version", "name", "seed",
//                 "origin": {"lon_deg", "lat_deg", "height_m"} (the NED origin,
//                 geo::LocalNed), "ground_height_m" (flat terrain, WGS84
//                 ellipsoidal), "gravity_mps2" (the constant gravity of the
//                 flat NED model, trajectory.h), "imu_rate_hz", "frame_rate_hz",
//                 "imu_grade": {"name" and every ImuGrade parameter, named as
//                 the struct's fields}, "imu_scale_factors": {"accel_ppm": [3],
//                 "gyro_ppm": [3]} (the drawn truth), "initial_state": {"t_s",
//                 "position_ned_m": [3], "velocity_ned_mps": [3],
//                 "attitude_wxyz": [4] (ned_from_body), "position_sigma_m",
//                 "velocity_sigma_mps", "heading_sigma_deg",
//                 "attitude_sigma_deg"}, "ortho": the imagery the frames were
//                 rendered from}.
//   camera.json   {"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px",
//                 "mount": "nadir"} (geo::PinholeCamera, OpenCV convention).
//   truth.csv     t_s,north_m,east_m,down_m,lat_deg,lon_deg,height_m,vn_mps,
//                 ve_mps,vd_mps,qw,qx,qy,qz,roll_deg,pitch_deg,yaw_deg
//                 at the IMU rate (q = ned_from_body; Euler angles ZYX, yaw
//                 from north clockwise in [0, 360)); lat/lon/height are the
//                 exact geodetic position of the NED point (geo::LocalNed).
//   imu.csv       t_s,ax_mps2,ay_mps2,az_mps2,gx_radps,gy_radps,gz_radps,
//                 baro_height_m: body FRD specific force and angular rate,
//                 point samples at t_s (imu.h), and the barometric height:
//                 origin.height_m - down_m of the flat NED model
//                 (trajectory.h) plus the barometer's errors.
//   imu_errors.csv  t_s,bax_mps2,bay_mps2,baz_mps2,bgx_radps,bgy_radps,
//                 bgz_radps,baro_bias_m: the true sensor biases of every
//                 imu.csv row (for NEES; a navigator must not read them).
//   frames.csv    index,t_s,file: frame index from 0, time, file relative to
//                 DIR ("frames/000000.png"); no rows with --no-frames.
//   frames/       the frames, 8-bit RGBA PNG: alpha 0 where the ground point is
//                 outside the imagery (nodata), 255 elsewhere.
// Times are seconds from the start of the flight; every CSV has its header
// line and then one row per sample, comma-separated, '.' as decimal mark.
//
// The reader validates strictly: a missing file, field or column, an unknown
// field, a header that differs, a value that is not a finite number, time
// that is not strictly increasing, a gap in imu.csv over 2.5 IMU periods, a
// missing frame file: InputError (exit code 3) of one line naming the file
// and the line or field; a format_version other than 1: IncompatibleError
// (exit code 4).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "survey/flight/imu.h"
#include "survey/geo/camera.h"
#include "survey/raster/raster.h"

namespace survey::flight {

inline constexpr const char* kRecordingFormat = "survey-flight-recording";
inline constexpr int kRecordingFormatVersion = 1;

// The filter's start: the truth at t_s perturbed as after a GNSS loss, and
// the 1-sigma uncertainties it was perturbed with.
struct InitialState {
  double t_s = 0.0;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond ned_from_body = Eigen::Quaterniond::Identity();
  double position_sigma_m = 0.0;    // horizontal, per axis
  double velocity_sigma_mps = 0.0;  // per axis
  double heading_sigma_deg = 0.0;
  double attitude_sigma_deg = 0.0;  // roll and pitch
};

struct RecordingMeta {
  std::string name;
  uint64_t seed = 0;
  geo::Geodetic origin;  // the NED origin
  double ground_height_m = 0.0;
  double gravity_mps2 = 9.80665;
  double imu_rate_hz = 100.0;
  double frame_rate_hz = 5.0;
  ImuGrade imu_grade;
  Eigen::Vector3d accel_scale_factor_ppm = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_scale_factor_ppm = Eigen::Vector3d::Zero();
  InitialState initial_state;
  std::string ortho;

  // NED down coordinate of the ground plane: origin.height_m - ground_height_m.
  double GroundDownM() const { return origin.height_m - ground_height_m; }
};

struct TruthSample {
  double t_s = 0.0;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  geo::Geodetic geodetic;
  Eigen::Vector3d velocity_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond ned_from_body = Eigen::Quaterniond::Identity();
};

struct FrameRecord {
  int index = 0;
  double t_s = 0.0;
  std::string file;  // relative to the recording directory
};

// Roll, pitch, yaw (ZYX Euler angles, degrees; yaw in [0, 360)) of
// ned_from_body.
Eigen::Vector3d RollPitchYawDeg(const Eigen::Quaterniond& ned_from_body);
// The quaternion ned_from_body of ZYX Euler angles in radians.
Eigen::Quaterniond NedFromBodyRpy(double roll_rad, double pitch_rad, double yaw_rad);

// Writes a recording into `dir` (created; it must not exist or be empty),
// streaming: rows go to disk as they are added. Throws OutputError when a
// file cannot be written. Not thread-safe.
class RecordingWriter {
 public:
  RecordingWriter(const std::string& dir,
                  const RecordingMeta& meta,
                  const geo::PinholeCamera& camera);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  void AddTruth(const TruthSample& sample);
  void AddImu(const ImuSample& sample, const ImuErrors& errors);
  // A frame: `bgr` CV_8UC3, `valid` CV_8UC1 (255 valid, 0 nodata) of the
  // camera's size. Frames get indices 0, 1, ... in call order.
  void AddFrame(double t_s, const cv::Mat& bgr, const cv::Mat& valid);
  // Flushes and closes every file; throws OutputError if any write failed.
  void Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct Recording {
  std::string dir;
  RecordingMeta meta;
  geo::PinholeCamera camera;
  std::vector<TruthSample> truth;
  std::vector<ImuSample> imu;
  std::vector<ImuErrors> imu_errors;  // one per imu row
  std::vector<FrameRecord> frames;    // the images are read on demand
};

// Reads and validates a recording (not the frame images, but every frame
// file must exist). Throws InputError as described above.
Recording ReadRecording(const std::string& dir);

// Reads frame `i` of `recording`: RGB layout, valid from alpha, no georef,
// gsd_m = 0. Throws InputError if it cannot be read or has the wrong size.
raster::Image ReadFrame(const Recording& recording, size_t i);

// Reads and validates a camera JSON as written into camera.json (the same
// format as plan.h's camera files). Throws InputError naming the file.
geo::PinholeCamera ReadCameraJson(const std::string& path);
// The camera.json text of a camera.
std::string CameraJson(const geo::PinholeCamera& camera);

}  // namespace survey::flight
