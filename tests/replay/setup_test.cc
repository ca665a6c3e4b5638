// The navigator set up from a recording's sensor description, and the checks
// that a recording or a plan lies over the store.
#include "survey/replay/setup.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::replay {
namespace {

flight::RecordingMeta Meta(const std::string& grade) {
  flight::RecordingMeta meta;
  meta.origin = {-94.5, 37.08, 300.0};
  meta.imu_rate_hz = 200.0;
  meta.gravity_mps2 = 9.8;
  meta.imu_grade = flight::ImuGrade::Preset(grade);
  meta.initial_state.t_s = 3.0;
  meta.initial_state.position_ned_m = {10.0, -20.0, -120.0};
  meta.initial_state.position_sigma_m = 15.0;
  meta.initial_state.velocity_sigma_mps = 0.5;
  meta.initial_state.heading_sigma_deg = 2.0;
  meta.initial_state.attitude_sigma_deg = 0.0;  // floored to 0.1 deg
  return meta;
}

TEST(SetUpNavigator, FloorsThePerfectGradeAndRaisesTheDistanceGate) {
  ReplayOptions o;
  o.navigator.matcher.max_distance_m = 8.0;
  o.navigator.matcher.search_sigma = 3.0;
  o.navigator.relative_updates = false;
  o.navigator.fix_correlation_s = 2.5;
  o.navigator.baro_sigma_m = 9.0;  // the recording's replaces it
  const NavigatorSetup s = SetUpNavigator(Meta("perfect"), o);
  EXPECT_EQ(s.options.filter.imu.accel_noise_density, 1e-4);
  EXPECT_EQ(s.options.filter.imu.gyro_noise_density, 1e-5);
  EXPECT_EQ(s.options.filter.imu.accel_bias_random_walk, 1e-5);
  EXPECT_EQ(s.options.filter.imu.gyro_bias_random_walk, 1e-7);
  EXPECT_EQ(s.options.filter.gravity_mps2, 9.8);
  EXPECT_NEAR(s.options.filter.max_imu_gap_s, 2.5 / 200.0, 1e-5);
  EXPECT_EQ(s.options.baro_sigma_m, 0.5);
  EXPECT_EQ(s.options.baro_period_s, 1.0);
  EXPECT_FALSE(s.options.relative_updates);
  EXPECT_EQ(s.options.fix_correlation_s, 2.5);
  // 3 sigma of a 15 m start, radially: 3 * 15 * sqrt(2) m.
  EXPECT_NEAR(s.options.matcher.max_distance_m, 45.0 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(s.initial.time_s, 3.0);
  EXPECT_EQ(s.initial.position_ned_m, Eigen::Vector3d(10.0, -20.0, -120.0));
  const nav::Matrix15d& p = s.initial_covariance;
  EXPECT_DOUBLE_EQ(p(0, 0), 225.0);
  EXPECT_DOUBLE_EQ(p(1, 1), 225.0);
  EXPECT_DOUBLE_EQ(p(2, 2), 4.0);  // the barometer's sigma, at least 2 m
  EXPECT_DOUBLE_EQ(p(3, 3), 0.25);
  EXPECT_DOUBLE_EQ(p(6, 6), std::pow(0.1 * kRadPerDeg, 2));
  EXPECT_DOUBLE_EQ(p(8, 8), std::pow(2.0 * kRadPerDeg, 2));
  EXPECT_DOUBLE_EQ(p(9, 9), 1e-6);
  EXPECT_DOUBLE_EQ(p(12, 12), 1e-10);
  EXPECT_EQ(p(0, 1), 0.0);
  EXPECT_NO_THROW(s.options.Check());
}

TEST(SetUpNavigator, KeepsAGradeAboveTheFloorsAndAWideGate) {
  ReplayOptions o;
  o.navigator.matcher.max_distance_m = 100.0;
  const flight::RecordingMeta meta = Meta("consumer-mems");
  const flight::ImuGrade& g = meta.imu_grade;
  const NavigatorSetup s = SetUpNavigator(meta, o);
  EXPECT_EQ(s.options.filter.imu.accel_noise_density, g.accel_noise_density_mps2_per_sqrthz);
  EXPECT_EQ(s.options.filter.imu.gyro_bias_random_walk, g.gyro_bias_random_walk_radps2_per_sqrthz);
  EXPECT_DOUBLE_EQ(s.options.baro_sigma_m, std::hypot(g.baro_noise_sigma_m, g.baro_bias_sigma_m));
  EXPECT_EQ(s.options.matcher.max_distance_m, 100.0);
  EXPECT_DOUBLE_EQ(s.initial_covariance(9, 9), std::pow(g.accel_bias_sigma_mps2, 2));
}

TEST(ReplayOptions, CheckNamesTheMatcherOptionAndMaxFrames) {
  ReplayOptions o;
  EXPECT_NO_THROW(o.Check());
  o.navigator.matcher.search_sigma = 0.0;
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("search_sigma"), std::string::npos) << e.what();
  }
  o = {};
  o.max_frames = -1;
  EXPECT_THROW(o.Check(), OptionError);
}

store::LonLatBox Box() {
  store::LonLatBox b;
  b.lon_min_deg = -94.51;
  b.lon_max_deg = -94.49;
  b.lat_min_deg = 37.07;
  b.lat_max_deg = 37.09;
  return b;
}

TEST(NearExtent, AllowsTheMarginAndNoMore) {
  const store::LonLatBox b = Box();
  EXPECT_TRUE(NearExtent(b, -94.50, 37.08));
  EXPECT_TRUE(NearExtent(b, -94.49 + 0.0019, 37.08));
  EXPECT_FALSE(NearExtent(b, -94.49 + 0.0021, 37.08));
  EXPECT_FALSE(NearExtent(b, -94.50, 37.07 - 0.0021));
}

TEST(CheckRecordingOverStore, RefusesAStartOutsideAndAnEmptyImu) {
  flight::Recording rec;
  rec.meta.origin = {-94.50, 37.08, 300.0};
  rec.imu.resize(2);
  EXPECT_NO_THROW(CheckRecordingOverStore(rec, Box(), "REC", "DB"));
  rec.meta.initial_state.position_ned_m = {0.0, 2000.0, 0.0};  // 2 km east
  try {
    CheckRecordingOverStore(rec, Box(), "REC", "DB");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("REC: the flight starts at lon -94.4", 0), 0u) << m;
    EXPECT_NE(m.find("outside the extent of DB"), std::string::npos) << m;
  }
  rec.meta.initial_state.position_ned_m.setZero();
  rec.imu.resize(1);
  EXPECT_THROW(CheckRecordingOverStore(rec, Box(), "REC", "DB"), InputError);
}

TEST(CheckPlanOverStore, NamesTheFirstWaypointOutside) {
  flight::FlightPlan plan;
  plan.waypoints = {{-94.50, 37.08}, {-94.40, 37.08}, {-94.30, 37.08}};
  try {
    CheckPlanOverStore(plan, Box(), "plan.json", "DB");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "plan.json: waypoint 1 (lon -94.400000, lat 37.080000) is outside the extent "
                 "of DB");
  }
  plan.waypoints.resize(1);
  EXPECT_NO_THROW(CheckPlanOverStore(plan, Box(), "plan.json", "DB"));
}

}  // namespace
}  // namespace survey::replay
