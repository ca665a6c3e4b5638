#include "survey/flight/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>

#include "survey/util/error.h"

namespace survey::flight {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A lawnmower with 90-degree turns, a 30-degree dogleg and a small 10-degree
// one: about 8.6 km (corners cut), 2.9 minutes at 50 m/s.
std::vector<Eigen::Vector2d> Lawnmower() {
  return {{0, 0},
          {2000, 0},
          {2000, 700},
          {0, 700},
          {0, 1400},
          {1500, 1400},
          {2500, 1977},
          {3500, 1800}};
}

TrajectoryOptions Options() {
  TrajectoryOptions o;
  o.speed_mps = 50.0;
  o.altitude_agl_m = 150.0;
  o.max_bank_deg = 45.0;
  o.rate_hz = 100.0;
  o.ground_down_m = 2.5;
  return o;
}

Eigen::Quaterniond Exp(const Eigen::Vector3d& rotation) {
  const double angle = rotation.norm();
  if (angle < 1e-15) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle));
}

// Noiseless strapdown integration of the trajectory's own angular rate and
// specific force in the flat, non-rotating NED model of trajectory.h
// (trapezoidal velocity and position, attitude by the mean rate plus the
// coning term), from the first truth sample.
struct Strapdown {
  Eigen::Vector3d p, v;
  Eigen::Quaterniond q;
};

std::vector<Strapdown> Integrate(const std::vector<TrajectorySample>& truth, double g) {
  std::vector<Strapdown> out;
  Strapdown s{truth[0].position_ned_m, truth[0].velocity_ned_mps, truth[0].ned_from_body};
  out.push_back(s);
  const Eigen::Vector3d gravity(0, 0, g);
  for (size_t k = 0; k + 1 < truth.size(); ++k) {
    const double dt = truth[k + 1].t_s - truth[k].t_s;
    const Eigen::Vector3d& w0 = truth[k].angular_rate_radps;
    const Eigen::Vector3d& w1 = truth[k + 1].angular_rate_radps;
    const Eigen::Quaterniond q0 = s.q;
    s.q = (q0 * Exp(0.5 * (w0 + w1) * dt + w0.cross(w1) * dt * dt / 12.0)).normalized();
    const Eigen::Vector3d a0 = q0 * truth[k].specific_force_mps2 + gravity;
    const Eigen::Vector3d a1 = s.q * truth[k + 1].specific_force_mps2 + gravity;
    const Eigen::Vector3d v0 = s.v;
    s.v += 0.5 * (a0 + a1) * dt;
    s.p += 0.5 * (v0 + s.v) * dt + (a0 - a1) * dt * dt / 12.0;
    out.push_back(s);
  }
  return out;
}

struct Errors {
  double position_m = 0.0, velocity_mps = 0.0, attitude_deg = 0.0;
};

Errors StrapdownErrors(double rate_hz, double* duration_s) {
  TrajectoryOptions o = Options();
  o.rate_hz = rate_hz;
  const Trajectory traj = Trajectory::Plan(Lawnmower(), o);
  const auto& truth = traj.samples();
  *duration_s = traj.duration_s();
  const std::vector<Strapdown> nav = Integrate(truth, o.gravity_mps2);
  Errors e;
  for (size_t k = 0; k < truth.size(); ++k) {
    e.position_m = std::max(e.position_m, (nav[k].p - truth[k].position_ned_m).norm());
    e.velocity_mps = std::max(e.velocity_mps, (nav[k].v - truth[k].velocity_ned_mps).norm());
    e.attitude_deg =
        std::max(e.attitude_deg, nav[k].q.angularDistance(truth[k].ned_from_body) / kDeg);
  }
  std::printf(
      "strapdown at %.0f Hz over %.0f s: max position error %.4f m, velocity %.5f m/s, "
      "attitude %.6f deg\n",
      rate_hz,
      *duration_s,
      e.position_m,
      e.velocity_mps,
      e.attitude_deg);
  return e;
}

// The key consistency test: integrating the trajectory's own IMU quantities
// reproduces it, and the error is the integrator's (second order: it falls
// about 4x when the rate doubles), not a mismatch of the model (which would
// not fall).
TEST(Trajectory, NoiselessStrapdownReproducesTheTruth) {
  double duration_s = 0.0;
  const Errors e100 = StrapdownErrors(100.0, &duration_s);
  ASSERT_GT(duration_s, 150.0);
  EXPECT_LT(e100.position_m, 1.0);
  EXPECT_LT(e100.velocity_mps, 0.02);
  EXPECT_LT(e100.attitude_deg, 0.005);
  const Errors e200 = StrapdownErrors(200.0, &duration_s);
  EXPECT_LT(e200.position_m, e100.position_m / 3.0);
  EXPECT_LT(e200.velocity_mps, e100.velocity_mps / 3.0);
  EXPECT_LT(e200.attitude_deg, e100.attitude_deg / 3.0);
}

TEST(Trajectory, CoordinatedTurnsFollowTheLegs) {
  const TrajectoryOptions o = Options();
  const auto wp = Lawnmower();
  const Trajectory traj = Trajectory::Plan(wp, o);
  const auto& truth = traj.samples();
  EXPECT_NEAR(traj.max_roll_deg(), 45.0, 1e-6);
  // Ends at the last waypoint, and every sample near a leg of the plan.
  EXPECT_LT((truth.back().position_ned_m.head<2>() - wp.back()).norm(), 0.5);
  double max_off_m = 0.0;
  for (const auto& s : truth) {
    double best = 1e9;
    for (size_t i = 0; i + 1 < wp.size(); ++i) {
      const Eigen::Vector2d a = wp[i], b = wp[i + 1], p = s.position_ned_m.head<2>();
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (a + t * (b - a) - p).norm());
    }
    // Off the legs only inside the turns: on the straights within 0.5 m.
    if (std::abs(s.roll_rad) < 1e-12) {
      EXPECT_LT(best, 0.5) << "t " << s.t_s;
    }
    max_off_m = std::max(max_off_m, best);
  }
  // A 90-degree fly-by turn of radius 255 m cuts the corner by about 100 m.
  EXPECT_GT(max_off_m, 50.0);
  EXPECT_LT(max_off_m, 200.0);
  for (const auto& s : truth) {
    // Coordinated: no lateral specific force; vertical g / cos(bank).
    EXPECT_NEAR(s.specific_force_mps2.y(), 0.0, 1e-9);
    EXPECT_NEAR(s.specific_force_mps2.z(), -o.gravity_mps2 / std::cos(s.roll_rad), 1e-9);
    EXPECT_NEAR(s.position_ned_m.z(), o.ground_down_m - o.altitude_agl_m, 1e-12);
    if (std::abs(std::abs(s.roll_rad) - 45.0 * kDeg) < 1e-9) {
      // Steady turn: radius v / psi' = v^2 / (g tan(bank)).
      const double psi_dot = s.angular_rate_radps.norm();
      EXPECT_NEAR(
          o.speed_mps / psi_dot, 50.0 * 50.0 / (o.gravity_mps2 * std::tan(45 * kDeg)), 1e-6);
    }
  }
  // The roll rate stays continuous: no step larger than the roll-in's peak
  // acceleration allows between two samples.
  for (size_t k = 1; k < truth.size(); ++k) {
    EXPECT_LT(std::abs(truth[k].angular_rate_radps.x() - truth[k - 1].angular_rate_radps.x()), 0.01)
        << "t " << truth[k].t_s;
  }
}

TEST(Trajectory, RejectsImpossiblePlans) {
  const TrajectoryOptions o = Options();
  auto message = [&](const std::vector<Eigen::Vector2d>& wp) -> std::string {
    try {
      Trajectory::Plan(wp, o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message({{0, 0}}).find("at least 2 waypoints"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {0.5, 0}}).find("waypoints 0 and 1"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {1000, 0}, {0, 0}}).find("waypoint 1: the track turns by 180"),
            std::string::npos);
  // A 90-degree turn at 45 degrees of bank (radius 255 m) needs about 300 m
  // before and after it.
  EXPECT_NE(message({{0, 0}, {1000, 0}, {1000, 200}, {0, 200}}).find("waypoints 1 and 2"),
            std::string::npos);
  EXPECT_EQ(message({{0, 0}, {1000, 0}, {1000, 700}, {0, 700}}), "");
  TrajectoryOptions bad = o;
  bad.max_bank_deg = 61.0;
  EXPECT_THROW(Trajectory::Plan({{0, 0}, {1000, 0}}, bad), OptionError);
  bad = o;
  bad.speed_mps = -1.0;
  EXPECT_THROW(Trajectory::Plan({{0, 0}, {1000, 0}}, bad), OptionError);
}

}  // namespace
}  // namespace survey::flight
