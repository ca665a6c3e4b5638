// The true trajectory of a simulated flight, and the inertial quantities that
// go with it.
//
// WORLD MODEL (the navigator uses the same one; say so if you change it):
//   flat, non-rotating NED. The navigation frame is the tangent frame NED at
//   the recording's origin (geo::LocalNed), taken as an INERTIAL frame: no
//   earth rotation, no transport rate, no curvature. Gravity is the constant
//   vector (0, 0, gravity_mps2) in NED (down), gravity_mps2 in flight.json
//   (9.80665 by default). So, with R = ned_from_body:
//     p' = v,   v' = R f + (0, 0, g),   R' = R [w]x
//   where f is the specific force and w the angular rate in the body frame
//   (FRD), exactly what the simulated IMU measures (before its errors). The
//   earth's rate (7.3e-5 rad/s) and the transport rate (v / R_earth, 8e-6
//   rad/s at 50 m/s) are left out of the truth and of the IMU alike, so a
//   navigator that integrates the IMU in this model reproduces the truth
//   (tests/flight/trajectory_test.cc integrates it).
//   The ground is the NED plane down = ground_down_m (flat terrain); the
//   aircraft flies at down = ground_down_m - altitude_agl_m. A NED point maps
//   to the imagery through its exact geodetic position (LocalNed), so the
//   tangent plane meets the ellipsoid at the origin and lies 0.8 m above it
//   3.2 km away (d^2 / 2R): heights in truth.csv show that, positions on the
//   imagery are unaffected (under a millimetre).
//
// Flight. The aircraft starts at the first waypoint, level, at the plan's
// speed along the first leg, flies straight legs at constant speed and
// height, and turns at every inner waypoint by a coordinated, symmetric
// fly-by turn that starts on the incoming leg and ends on the outgoing one:
// bank rolled in smoothly over T_r = phi_p / roll_rate (at least 1 s) by
// the cycloidal ramp phi = phi_p (u - sin(2 pi u) / (2 pi)), u = t / T_r
// (roll rate and roll acceleration continuous, peak roll rate twice the
// mean), held, rolled out the same way; heading rate g tan(phi) / v,
// so the steady turn radius is v^2 / (g tan(phi_p)); phi_p = max_bank_deg
// unless the heading change is too small for it. Heading = track (no wind),
// pitch 0, no sideslip: the body x axis is the velocity (angle of attack
// left out). Ends at the last waypoint.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace survey::flight {

struct TrajectoryOptions {
  double speed_mps = 50.0;        // (0, 300]
  double altitude_agl_m = 150.0;  // [10, 5000]
  double max_bank_deg = 30.0;     // (0, 60]
  double roll_rate_deg_s = 20.0;  // mean roll rate of the roll-in, (0, 90]
  double rate_hz = 100.0;         // sample rate, [10, 2000]
  double gravity_mps2 = 9.80665;
  double ground_down_m = 0.0;  // NED down of the ground plane

  // Throws OptionError naming the field and its range.
  void Check() const;
};

// One truth sample. Angular rate and specific force are in the body frame
// (FRD), instantaneous at t_s, consistent with the world model above.
struct TrajectorySample {
  double t_s = 0.0;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond ned_from_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_rate_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
  double roll_rad = 0.0;
  double yaw_rad = 0.0;  // heading, clockwise from north
};

class Trajectory {
 public:
  // The flight through `waypoints_ne_m` (north, east metres in the NED frame;
  // at least 2). Throws InputError naming the waypoint (0-based, as in the
  // plan's array) when two are closer than 1 m, a turn reverses by more than
  // 175 degrees, or a leg is too short for the turns at its ends; OptionError
  // for invalid options.
  static Trajectory Plan(const std::vector<Eigen::Vector2d>& waypoints_ne_m,
                         const TrajectoryOptions& options);

  const std::vector<TrajectorySample>& samples() const { return samples_; }
  const TrajectoryOptions& options() const { return options_; }
  double duration_s() const { return samples_.empty() ? 0.0 : samples_.back().t_s; }
  // Length flown, metres (speed x duration).
  double length_m() const { return options_.speed_mps * duration_s(); }
  // The largest bank angle reached, degrees.
  double max_roll_deg() const { return max_roll_deg_; }

 private:
  TrajectoryOptions options_;
  std::vector<TrajectorySample> samples_;
  double max_roll_deg_ = 0.0;
};

}  // namespace survey::flight
