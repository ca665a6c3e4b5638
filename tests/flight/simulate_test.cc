#include "survey/flight/simulate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "survey/flight/recording.h"
#include "survey/geo/georegistration.h"
#include "survey/raster/raster.h"
#include "survey/util/error.h"

#include "test_support.h"

namespace survey::flight {
namespace {

namespace fs = std::filesystem;

// A 1600 m x 1200 m textured raster at 1 m (UTM 15N) and a plan over it:
// east, a 90-degree turn, north.
struct FlightSetup {
  std::string ortho;
  raster::GeoRef georef;
  FlightPlan plan;
};

FlightSetup MakeSetup(const testing::TempDir& tmp) {
  FlightSetup s;
  s.ortho = tmp.Path("ortho.tif");
  s.georef = raster::GeoRef::FromEpsg(32615, 362000.0, 4105000.0, 1.0);
  cv::Mat3b image(1200, 1600);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  raster::WriteGeoTiff(s.ortho, image, s.georef);
  const geo::Georegistration georeg(s.georef);
  auto waypoint = [&](double col, double row) {
    const geo::Geodetic g = georeg.GeodeticFromPixel({col, row});
    return Waypoint{g.lon_deg, g.lat_deg};
  };
  s.plan.waypoints = {waypoint(200, 900), waypoint(1200, 900), waypoint(1200, 200)};
  s.plan.altitude_agl_m = 120.0;
  s.plan.speed_mps = 40.0;
  s.plan.max_bank_deg = 30.0;
  s.plan.camera = geo::PinholeCamera::FromHfov(160, 120, 60.0);
  s.plan.frame_rate_hz = 5.0;
  return s;
}

Eigen::Quaterniond Exp(const Eigen::Vector3d& rotation) {
  const double angle = rotation.norm();
  if (angle < 1e-15) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle));
}

// The recording's contract: with a perfect IMU, integrating imu.csv in the
// flat NED model of trajectory.h (gravity from flight.json) from the first
// truth row reproduces truth.csv.
TEST(Simulate, PerfectImuRecordingIntegratesToTheTruth) {
  testing::TempDir tmp;
  FlightSetup setup = MakeSetup(tmp);
  setup.plan.imu = ImuGrade::Preset("perfect");
  SimulateOptions o;
  o.ortho = setup.ortho;
  o.plan = setup.plan;
  o.out_dir = tmp.Path("rec");
  o.frames = false;
  o.ground_height_m = 250.0;
  const SimulateSummary summary = SimulateFlight(o);
  const Recording r = ReadRecording(o.out_dir);
  ASSERT_EQ(r.imu.size(), r.truth.size());
  EXPECT_EQ(static_cast<int>(r.imu.size()), summary.imu_samples);
  EXPECT_GT(summary.length_km, 1.5);
  EXPECT_TRUE(r.frames.empty());
  const geo::LocalNed ned(r.meta.origin);
  EXPECT_NEAR(r.meta.origin.height_m, 250.0, 1e-9);
  EXPECT_NEAR(r.meta.GroundDownM(), 0.0, 1e-9);
  Eigen::Vector3d p = r.truth[0].position_ned_m, v = r.truth[0].velocity_ned_mps;
  Eigen::Quaterniond q = r.truth[0].ned_from_body;
  const Eigen::Vector3d g(0, 0, r.meta.gravity_mps2);
  double worst_m = 0.0;
  for (size_t k = 0; k + 1 < r.imu.size(); ++k) {
    const double dt = r.imu[k + 1].t_s - r.imu[k].t_s;
    const Eigen::Vector3d w0 = r.imu[k].gyro_radps, w1 = r.imu[k + 1].gyro_radps;
    const Eigen::Quaterniond q0 = q;
    q = (q0 * Exp(0.5 * (w0 + w1) * dt + w0.cross(w1) * dt * dt / 12.0)).normalized();
    const Eigen::Vector3d a0 = q0 * r.imu[k].accel_mps2 + g, a1 = q * r.imu[k + 1].accel_mps2 + g;
    const Eigen::Vector3d v0 = v;
    v += 0.5 * (a0 + a1) * dt;
    p += 0.5 * (v0 + v) * dt + (a0 - a1) * dt * dt / 12.0;
    worst_m = std::max(worst_m, (p - r.truth[k + 1].position_ned_m).norm());
    // Truth rows: geodetic = LocalNed of the NED position; baro = height.
    const geo::Geodetic gd = ned.GeodeticFromNed(r.truth[k + 1].position_ned_m);
    ASSERT_NEAR(gd.lat_deg, r.truth[k + 1].geodetic.lat_deg, 1e-10);
    ASSERT_NEAR(r.imu[k + 1].baro_height_m, 250.0 + 120.0, 1e-5);
  }
  std::printf(
      "perfect IMU over %.0f s: worst position error %.3f m\n", summary.duration_s, worst_m);
  EXPECT_LT(worst_m, 0.3);
}

TEST(Simulate, FramesAndInitialState) {
  testing::TempDir tmp;
  const FlightSetup setup = MakeSetup(tmp);
  SimulateOptions o;
  o.ortho = setup.ortho;
  o.plan = setup.plan;
  o.out_dir = tmp.Path("rec");
  o.seed = 11;
  const SimulateSummary summary = SimulateFlight(o);
  const Recording r = ReadRecording(o.out_dir);
  // A frame every 20 IMU samples (100 Hz / 5 Hz), at the truth's times.
  ASSERT_EQ(static_cast<int>(r.frames.size()), summary.frames);
  EXPECT_EQ(summary.frames, static_cast<int>((r.truth.size() - 1) / 20) + 1);
  EXPECT_NEAR(r.frames[3].t_s, r.truth[60].t_s, 1e-9);
  EXPECT_EQ(r.meta.seed, 11u);
  EXPECT_GT(summary.mean_valid_fraction, 0.95);
  const raster::Image frame = ReadFrame(r, 2);
  EXPECT_EQ(frame.width(), 160);
  // The start is perturbed, by about the sigmas (one draw: loose bounds).
  const InitialState& s = r.meta.initial_state;
  const double dn = (s.position_ned_m - r.truth[0].position_ned_m).head<2>().norm();
  EXPECT_GT(dn, 0.0);
  EXPECT_LT(dn, 5.0 * 15.0);
  EXPECT_DOUBLE_EQ(s.position_ned_m.z(), r.truth[0].position_ned_m.z());
  const double dyaw = s.ned_from_body.angularDistance(r.truth[0].ned_from_body) * 180.0 / M_PI;
  EXPECT_GT(dyaw, 0.0);
  EXPECT_LT(dyaw, 5.0 * 2.0);
  // The same seed again: the same bytes; an existing recording is replaced.
  SimulateFlight(o);
  const Recording again = ReadRecording(o.out_dir);
  EXPECT_EQ(again.imu.back().accel_mps2, r.imu.back().accel_mps2);
  // Nothing left beside it: no staging folder, no old recording, no
  // temporary (util/atomic_file.h names them all ".rec.*").
  for (const auto& entry : fs::directory_iterator(tmp.Path("")))
    EXPECT_NE(entry.path().filename().string().rfind(".rec", 0), 0u) << entry.path();
  // No temporary inside it either.
  for (const auto& entry : fs::recursive_directory_iterator(o.out_dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(Simulate, WaypointOutsideTheImagery) {
  testing::TempDir tmp;
  FlightSetup setup = MakeSetup(tmp);
  const geo::Georegistration georeg(setup.georef);
  const geo::Geodetic far = georeg.GeodeticFromPixel({3000, 900});
  setup.plan.waypoints[1] = {far.lon_deg, far.lat_deg};
  SimulateOptions o;
  o.ortho = setup.ortho;
  o.plan_path = "plan.json";
  o.plan = setup.plan;
  o.out_dir = tmp.Path("rec");
  try {
    SimulateFlight(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plan.json: waypoint 1 "), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out_dir));
  // A directory that is not a recording is not replaced.
  fs::create_directories(tmp.Path("other"));
  std::ofstream(tmp.Path("other/keep.txt")) << "x";
  o.plan = MakeSetup(tmp).plan;
  o.out_dir = tmp.Path("other");
  o.frames = false;
  EXPECT_THROW(SimulateFlight(o), OutputError);
  EXPECT_TRUE(fs::exists(tmp.Path("other/keep.txt")));
}

}  // namespace
}  // namespace survey::flight
