#include "survey/replay/setup.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "survey/replay/report.h"
#include "survey/store/ship_file.h"
#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::replay {
namespace fs = std::filesystem;

void ReplayOptions::Check() const {
  navigator.matcher.Check();
  if (max_frames < 0) throw OptionError(StrCat("max_frames must be >= 0, got ", max_frames));
}

store::Store OpenMatcherStore(const std::string& path, bool immutable) {
  std::error_code ec;
  if (fs::exists(store::ShipManifestPath(path), ec)) return store::OpenShipFile(path);
  return store::Store(path, immutable ? store::OpenMode::kImmutable : store::OpenMode::kReadOnly);
}

store::LonLatBox ExtentOf(const store::Store& store, const std::string& store_name) {
  const store::StoreInfo info = store.Info();
  if (!info.extent) throw InputError(store_name + ": the store holds no features");
  return *info.extent;
}

bool NearExtent(const store::LonLatBox& e, double lon_deg, double lat_deg) {
  return !(
      lon_deg < e.lon_min_deg - kExtentMarginDeg || lon_deg > e.lon_max_deg + kExtentMarginDeg ||
      lat_deg < e.lat_min_deg - kExtentMarginDeg || lat_deg > e.lat_max_deg + kExtentMarginDeg);
}

void CheckRecordingOverStore(const flight::Recording& recording,
                             const store::LonLatBox& extent,
                             const std::string& recording_name,
                             const std::string& store_name) {
  if (recording.imu.size() < 2) {
    throw InputError(recording_name + ": the recording has no IMU samples");
  }
  const geo::LocalNed ned(recording.meta.origin);
  const geo::Geodetic g = ned.GeodeticFromNed(recording.meta.initial_state.position_ned_m);
  if (!NearExtent(extent, g.lon_deg, g.lat_deg)) {
    throw InputError(recording_name + ": the flight starts at lon " + FormatFixed(g.lon_deg, 6) +
                     ", lat " + FormatFixed(g.lat_deg, 6) + ", outside the extent of " +
                     store_name);
  }
}

void CheckPlanOverStore(const flight::FlightPlan& plan,
                        const store::LonLatBox& extent,
                        const std::string& plan_name,
                        const std::string& store_name) {
  for (size_t i = 0; i < plan.waypoints.size(); ++i) {
    const flight::Waypoint& w = plan.waypoints[i];
    if (!NearExtent(extent, w.lon_deg, w.lat_deg)) {
      throw InputError(plan_name + ": waypoint " + std::to_string(i) + " (lon " +
                       FormatFixed(w.lon_deg, 6) + ", lat " + FormatFixed(w.lat_deg, 6) +
                       ") is outside the extent of " + store_name);
    }
  }
}

void ReplaceCamera(flight::Recording* recording, const std::string& path) {
  const geo::PinholeCamera camera = flight::ReadCameraJson(path);
  const geo::PinholeCamera& frames = recording->camera;
  if (camera.width_px != frames.width_px || camera.height_px != frames.height_px) {
    throw InputError(path + ": camera of " + std::to_string(camera.width_px) + "x" +
                     std::to_string(camera.height_px) + " px, the frames are " +
                     std::to_string(frames.width_px) + "x" + std::to_string(frames.height_px));
  }
  recording->camera = camera;
}

NavigatorSetup SetUpNavigator(const flight::RecordingMeta& meta, const ReplayOptions& o) {
  NavigatorSetup setup;
  nav::NavigatorOptions& options = setup.options;
  options = o.navigator;
  const flight::ImuGrade& grade = meta.imu_grade;
  options.filter.gravity_mps2 = meta.gravity_mps2;
  options.filter.imu.accel_noise_density =
      std::max(grade.accel_noise_density_mps2_per_sqrthz, 1e-4);
  options.filter.imu.gyro_noise_density = std::max(grade.gyro_noise_density_radps_per_sqrthz, 1e-5);
  options.filter.imu.accel_bias_random_walk =
      std::max(grade.accel_bias_random_walk_mps3_per_sqrthz, 1e-5);
  options.filter.imu.gyro_bias_random_walk =
      std::max(grade.gyro_bias_random_walk_radps2_per_sqrthz, 1e-7);
  options.filter.max_imu_gap_s = 2.5 / meta.imu_rate_hz + 1e-6;
  options.baro_sigma_m =
      std::max(0.5, std::hypot(grade.baro_noise_sigma_m, grade.baro_bias_sigma_m));
  options.baro_period_s = 1.0;

  const flight::InitialState& init = meta.initial_state;
  nav::NominalState& initial = setup.initial;
  initial.time_s = init.t_s;
  initial.position_ned_m = init.position_ned_m;
  initial.velocity_ned_mps = init.velocity_ned_mps;
  initial.ned_from_body = init.ned_from_body;
  nav::Vector15d sigma;
  const double ps = std::max(init.position_sigma_m, 0.5);
  const double vs = std::max(init.velocity_sigma_mps, 0.05);
  const double att = std::max(init.attitude_sigma_deg, 0.1) * kRadPerDeg;
  const double hdg = std::max(init.heading_sigma_deg, 0.1) * kRadPerDeg;
  sigma << ps, ps, std::max(options.baro_sigma_m, 2.0), vs, vs, vs, att, att, hdg,
      Eigen::Vector3d::Constant(std::max(grade.accel_bias_sigma_mps2, 1e-3)),
      Eigen::Vector3d::Constant(std::max(grade.gyro_bias_sigma_radps, 1e-5));
  setup.initial_covariance = sigma.cwiseAbs2().asDiagonal();
  options.matcher.max_distance_m = std::max(o.navigator.matcher.max_distance_m,
                                            o.navigator.matcher.search_sigma * ps * std::sqrt(2.0));
  return setup;
}

}  // namespace survey::replay
