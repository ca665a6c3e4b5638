#include "survey/nav/filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "survey/flight/imu.h"
#include "survey/flight/trajectory.h"
#include "survey/util/error.h"

namespace survey::nav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.80665;

// A test-local truth: a level coordinated turn of radius 600 m at 40 m/s,
// 150 m above a ground plane at down 0, with a slow height wave; the IMU is
// derived from it by central differences of the analytic pose (flat,
// non-rotating NED, the filter's convention).
struct Truth {
  double speed_mps = 40.0;
  double radius_m = 600.0;

  Eigen::Vector3d Position(double t) const {
    const double w = speed_mps / radius_m;
    return {radius_m * std::sin(w * t),
            radius_m * (1.0 - std::cos(w * t)),
            -150.0 + 5.0 * std::sin(0.05 * t)};
  }
  Eigen::Vector3d Velocity(double t) const {
    const double h = 1e-4;
    return (Position(t + h) - Position(t - h)) / (2 * h);
  }
  Eigen::Vector3d Acceleration(double t) const {
    const double h = 1e-3;
    return (Position(t + h) - 2.0 * Position(t) + Position(t - h)) / (h * h);
  }
  Eigen::Quaterniond Attitude(double t) const {
    const Eigen::Vector3d v = Velocity(t);
    const double yaw = std::atan2(v.y(), v.x());
    const double roll = std::atan(speed_mps * speed_mps / radius_m / kGravity);
    return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(0.02 * std::sin(0.3 * t), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  }
  Eigen::Vector3d BodyRate(double t) const {
    const double h = 1e-5;
    const Eigen::AngleAxisd d(Attitude(t - h).conjugate() * Attitude(t + h));
    return d.angle() * d.axis() / (2 * h);
  }
  Eigen::Vector3d SpecificForce(double t) const {
    return Attitude(t).conjugate() * (Acceleration(t) - Eigen::Vector3d(0, 0, kGravity));
  }
  NominalState State(double t) const {
    NominalState s;
    s.time_s = t;
    s.position_ned_m = Position(t);
    s.velocity_ned_mps = Velocity(t);
    s.ned_from_body = Attitude(t);
    return s;
  }
};

Eigen::Vector3d Gaussian3(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return {n(rng), n(rng), n(rng)};
}

Matrix15d InitialCovariance() {
  Vector15d sigma;
  sigma << 5, 5, 2,                                       // position, m
      0.5, 0.5, 0.3,                                      // velocity, m/s
      0.5 * kPi / 180, 0.5 * kPi / 180, 2.0 * kPi / 180,  // attitude
      0.05, 0.05, 0.05,                                   // accel bias, m/s^2
      2e-4, 2e-4, 2e-4;                                   // gyro bias, rad/s
  return sigma.cwiseAbs2().asDiagonal();
}

// Sets `out` to the initial estimate: the truth perturbed by a draw from the
// initial covariance (which then is the covariance of the error).
NominalState PerturbedStart(const NominalState& truth, std::mt19937_64& rng) {
  const Vector15d sigma = InitialCovariance().diagonal().cwiseSqrt();
  std::normal_distribution<double> n(0.0, 1.0);
  Vector15d dx;
  for (int i = 0; i < 15; ++i) dx(i) = sigma(i) * n(rng);
  NominalState e = truth;  // truth = estimate + dx
  e.position_ned_m -= dx.segment<3>(kErrP);
  e.velocity_ned_mps -= dx.segment<3>(kErrV);
  const Eigen::Vector3d th = dx.segment<3>(kErrTheta);
  e.ned_from_body = Eigen::Quaterniond(Eigen::AngleAxisd(th.norm(), th.normalized())).conjugate() *
                    truth.ned_from_body;
  e.accel_bias_mps2 -= dx.segment<3>(kErrBa);
  e.gyro_bias_radps -= dx.segment<3>(kErrBg);
  return e;
}

struct RunOptions {
  double duration_s = 60.0;
  double imu_rate_hz = 100.0;
  double fix_period_s = 1.0;  // <= 0: no absolute fixes
  double fix_sigma_m = 2.0;
  double velocity_period_s = 0.0;  // > 0: ground-velocity updates
  double velocity_sigma_mps = 0.2;
  double baro_sigma_m = 1.0;
  bool heading = true;
  // A correlated fix error: a bias of this 1-sigma per axis held for
  // fix_bias_hold fixes, then drawn anew (the map features in view change),
  // on top of the white fix_sigma_m.
  double fix_bias_sigma_m = 0.0;
  int fix_bias_hold = 1;
  bool model_fix_bias = false;  // UpdatePositionBiased with the exact step
  // > 0: relative updates from a pose clone (filter.h, THE POSE CLONE): the
  // ground points near the two cameras projected through each frame's
  // predicted pose, their mean shift measured with shift_sigma_m.
  double shift_period_s = 0.0;
  double shift_sigma_m = 0.3;
  bool shift_corrections = true;  // false: the shift predicted as zero (a broken model)
};

// The ground point (down 0) that the true camera sees at `ground_ne` appears
// at, projected through the predicted pose (the frame feature extractor's
// projection: the body ray through the predicted attitude from the predicted
// position).
Eigen::Vector2d ProjectThroughPrediction(const Eigen::Vector2d& ground_ne,
                                         const NominalState& truth,
                                         const ProjectionPose& predicted) {
  const Eigen::Vector3d g(ground_ne.x(), ground_ne.y(), 0.0);
  const Eigen::Vector3d ray_body = truth.ned_from_body.conjugate() * (g - truth.position_ned_m);
  const Eigen::Vector3d ray = predicted.ned_from_body * ray_body;
  const Eigen::Vector3d hit =
      predicted.position_ned_m + ray * (-predicted.position_ned_m.z() / ray.z());
  return hit.head<2>();
}

struct RunResult {
  std::vector<double> nees;  // at each sample time (1 Hz), before the update
  std::vector<double> horizontal_error_m;
  std::vector<double> horizontal_sigma_m;
  UpdateCounts counts;
};

// One Monte Carlo run: truth biases drawn from the initial covariance and
// walking, IMU white noise of sigma = density * sqrt(rate).
RunResult Simulate(const RunOptions& o, uint64_t seed) {
  const Truth truth;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  FilterOptions options;
  const ImuNoise& imu = options.imu;
  NominalState true_state = truth.State(0.0);
  const Vector15d sigma0 = InitialCovariance().diagonal().cwiseSqrt();
  Eigen::Vector3d ba = Gaussian3(rng, sigma0(kErrBa));
  Eigen::Vector3d bg = Gaussian3(rng, sigma0(kErrBg));
  true_state.accel_bias_mps2 = ba;
  true_state.gyro_bias_radps = bg;
  ErrorStateEkf ekf(options, PerturbedStart(true_state, rng), InitialCovariance());

  const double dt = 1.0 / o.imu_rate_hz;
  const double sa = imu.accel_noise_density * std::sqrt(o.imu_rate_hz);
  const double sg = imu.gyro_noise_density * std::sqrt(o.imu_rate_hz);
  RunResult result;
  const int steps = static_cast<int>(std::lround(o.duration_s * o.imu_rate_hz));
  const int per_fix = static_cast<int>(std::lround(o.fix_period_s * o.imu_rate_hz));
  const int per_vel = static_cast<int>(std::lround(o.velocity_period_s * o.imu_rate_hz));
  const int per_baro = static_cast<int>(std::lround(0.1 * o.imu_rate_hz));
  const int per_sample = static_cast<int>(std::lround(o.imu_rate_hz));
  const int per_shift = static_cast<int>(std::lround(o.shift_period_s * o.imu_rate_hz));
  Eigen::Vector2d fix_bias = Eigen::Vector2d::Zero();
  ProjectionPose anchor;  // the clone's frame as projected
  NominalState anchor_truth;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    ImuSample s;
    s.time_s = t;
    s.specific_force_mps2 = truth.SpecificForce(t) + ba + Gaussian3(rng, sa);
    s.angular_rate_radps = truth.BodyRate(t) + bg + Gaussian3(rng, sg);
    ekf.Propagate(s);
    ba += Gaussian3(rng, imu.accel_bias_random_walk * std::sqrt(dt));
    bg += Gaussian3(rng, imu.gyro_bias_random_walk * std::sqrt(dt));
    if (k == 0) continue;
    NominalState now = truth.State(t);
    now.accel_bias_mps2 = ba;
    now.gyro_bias_radps = bg;
    const Vector15d dx = ErrorState(ekf.state(), now);
    const ProjectionPose projected{ekf.state().position_ned_m, ekf.state().ned_from_body};
    if (k % per_sample == 0) {
      result.nees.push_back(dx.dot(ekf.covariance().ldlt().solve(dx)));
      result.horizontal_error_m.push_back(dx.head<2>().norm());
      result.horizontal_sigma_m.push_back(
          std::sqrt(ekf.covariance()(0, 0) + ekf.covariance()(1, 1)));
    }
    if (k % per_baro == 0) {
      ekf.UpdateHeight(now.position_ned_m.z() + o.baro_sigma_m * n01(rng), o.baro_sigma_m);
    }
    if (per_vel > 0 && k % per_vel == 0) {
      // Registration sees the displacement through the predicted heading
      // (filter.h): rotated by minus the heading error.
      const Eigen::Vector2d vt = now.velocity_ned_mps.head<2>();
      const double heading_error = ErrorState(ekf.state(), now)(kErrTheta + 2);
      const Eigen::Vector2d v = vt - heading_error * Eigen::Vector2d(-vt.y(), vt.x()) +
                                o.velocity_sigma_mps * Eigen::Vector2d(n01(rng), n01(rng));
      ekf.UpdateVelocity2(
          v, Eigen::Matrix2d::Identity() * o.velocity_sigma_mps * o.velocity_sigma_mps);
    }
    if (per_fix > 0 && k % per_fix == 0) {
      const int fix_index = k / per_fix - 1;
      const bool new_bias = fix_index % o.fix_bias_hold == 0;
      if (new_bias) fix_bias = o.fix_bias_sigma_m * Eigen::Vector2d(n01(rng), n01(rng));
      // The matcher's fix: the true position, shifted by the tilt error the
      // features were projected with (header), plus noise.
      const double h_agl = 0.0 - now.position_ned_m.z();
      const Eigen::Vector3d th = ErrorState(ekf.state(), now).segment<3>(kErrTheta);
      PositionFix fix;
      fix.position_ne_m = now.position_ned_m.head<2>() + h_agl * Eigen::Vector2d(th.y(), -th.x()) +
                          o.fix_sigma_m * Eigen::Vector2d(n01(rng), n01(rng)) + fix_bias;
      const double bias2 = o.fix_bias_sigma_m * o.fix_bias_sigma_m;
      fix.covariance_ne_m2 = Eigen::Matrix2d::Identity() * (o.fix_sigma_m * o.fix_sigma_m + bias2);
      if (o.heading) {
        const Eigen::Matrix3d rt = now.ned_from_body.toRotationMatrix();
        const double sigma_deg = 1.0;
        const double true_yaw = std::atan2(rt(1, 0), rt(0, 0));
        fix.has_heading = true;
        fix.heading_sigma_deg = sigma_deg;
        fix.heading_correction_deg =
            std::remainder(true_yaw - ekf.HeadingRad(), 2 * kPi) * 180 / kPi + sigma_deg * n01(rng);
      }
      UpdateResult heading;
      if (o.model_fix_bias) {
        FixBiasStep step;
        step.correlation_ne = new_bias ? 0.0 : 1.0;
        step.correlation_heading = 0.0;
        step.bias_covariance_ne_m2 = bias2 * Eigen::Matrix2d::Identity();
        step.white_covariance_ne_m2 = o.fix_sigma_m * o.fix_sigma_m * Eigen::Matrix2d::Identity();
        step.white_variance_heading_rad2 = std::pow(fix.heading_sigma_deg * kPi / 180, 2);
        ekf.UpdatePositionBiased(fix, 0.0, step, &heading);
      } else {
        ekf.UpdatePosition(fix, 0.0, &heading);
      }
    }
    if (per_shift > 0 && k % per_shift == 0) {
      if (ekf.has_anchor_clone()) {
        // Five ground points about the middle of the two camera ground
        // points, registered by their mean shift.
        const Eigen::Vector2d mid =
            0.5 * (anchor_truth.position_ned_m + now.position_ned_m).head<2>();
        const Eigen::Vector2d offsets[] = {{0, 0}, {50, 20}, {-40, 45}, {-30, -50}, {45, -35}};
        Eigen::Vector2d shift = Eigen::Vector2d::Zero(), centroid = Eigen::Vector2d::Zero();
        for (const Eigen::Vector2d& off : offsets) {
          const Eigen::Vector2d ga = ProjectThroughPrediction(mid + off, anchor_truth, anchor);
          const Eigen::Vector2d gk = ProjectThroughPrediction(mid + off, now, projected);
          shift += (gk - ga) / 5.0;
          centroid += ga / 5.0;
        }
        ProjectionPose a = anchor, c = projected;
        a.lever_ne_m = centroid - anchor.position_ned_m.head<2>();
        c.lever_ne_m = centroid + shift - projected.position_ned_m.head<2>();
        shift += o.shift_sigma_m * Eigen::Vector2d(n01(rng), n01(rng));
        if (!o.shift_corrections) shift += ekf.PredictedShift(a, c, 0.0);
        ekf.UpdateShift2(
            shift, o.shift_sigma_m * o.shift_sigma_m * Eigen::Matrix2d::Identity(), a, c, 0.0);
      }
      ekf.CloneAnchorPose();
      anchor = projected;
      anchor_truth = now;
    }
  }
  result.counts = ekf.counts();
  return result;
}

// Wilson-Hilferty approximation of the chi-square quantile (accurate to
// well under 1% for hundreds of degrees of freedom).
double ChiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

// Share of steps whose mean NEES over `runs` lies in the 95% band of
// chi-square(15 runs) / runs, and the mean over the steps.
std::pair<double, double> NeesShareInBand(const RunOptions& o, int runs, uint64_t seed) {
  std::vector<double> mean;
  for (int r = 0; r < runs; ++r) {
    const RunResult run = Simulate(o, seed + r);
    if (mean.empty()) mean.assign(run.nees.size(), 0.0);
    for (size_t i = 0; i < run.nees.size(); ++i) mean[i] += run.nees[i] / runs;
  }
  const double lo = ChiSquareQuantile(15.0 * runs, -1.959964) / runs;
  const double hi = ChiSquareQuantile(15.0 * runs, 1.959964) / runs;
  int inside = 0;
  double overall = 0.0;
  for (double m : mean) {
    inside += (m >= lo && m <= hi);
    overall += m / mean.size();
  }
  return {static_cast<double>(inside) / mean.size(), overall};
}

TEST(ErrorStateEkf, NeesWithinItsNinetyFivePercentBoundsOverMonteCarloRuns) {
  constexpr int kRuns = 30;
  const auto [share, overall] = NeesShareInBand(RunOptions{}, kRuns, 1000);
  // N runs: N * mean NEES ~ chi-square with 15 N dof at every step.
  const double lo = ChiSquareQuantile(15.0 * kRuns, -1.959964) / kRuns;
  const double hi = ChiSquareQuantile(15.0 * kRuns, 1.959964) / kRuns;
  RecordProperty("nees_mean", std::to_string(overall));
  std::printf("NEES: mean %.2f, %.0f%% of steps in [%.2f, %.2f]\n", overall, 100 * share, lo, hi);
  EXPECT_GE(share, 0.90);
  // The time average is not from independent steps; its band is only a
  // guide, so the bound is the per-step band's.
  EXPECT_GT(overall, lo);
  EXPECT_LT(overall, hi);
}

TEST(ErrorStateEkf, ShiftUpdatesFromAPoseCloneKeepTheNeesInItsBandAcrossFixes) {
  // Relative updates every 2 s between a clone of the anchor's pose and the
  // current one, with a position and heading fix between the two frames (its
  // correction of the current pose) and at the end frame (before the shift):
  // the frames were projected through the poses predicted before those
  // corrections, which the clone's shift model accounts for.
  constexpr int kRuns = 30;
  RunOptions o;
  o.shift_period_s = 2.0;
  const auto [share, mean] = NeesShareInBand(o, kRuns, 7000);
  std::printf("pose clone shifts: mean NEES %.2f, %.0f%% of steps in band\n", mean, 100 * share);
  EXPECT_GE(share, 0.90);
  // The same shifts with the corrections left out of their prediction (as if
  // the anchor's pose were not in the state): inconsistent.
  o.shift_corrections = false;
  const auto [broken_share, broken_mean] = NeesShareInBand(o, kRuns, 7000);
  std::printf("shifts without the corrections: mean NEES %.2f, %.0f%% of steps in band\n",
              broken_mean,
              100 * broken_share);
  EXPECT_LT(broken_share, 0.5);
}

TEST(ErrorStateEkf, AFixOffTheNadirCorrectsTheTiltItWasProjectedWith) {
  // One intersection 150 m north and 40 m east of the nadir at about 150 m
  // above the ground (a 45 degree bank's footprint), seen through an
  // attitude 3 mrad / -2 mrad off in tilt; only the tilt is uncertain. The
  // fix (camera point + map - frame feature) then measures the tilt through
  // the off-nadir block (h + N^2/h along the lever), which the update must
  // invert; the nadir block (lever 0) takes it for half as much tilt.
  const Truth truth;
  const NominalState t0 = truth.State(0.0);
  const Eigen::Vector3d tilt(3e-3, -2e-3, 0.0);
  NominalState estimate = t0;  // truth = Exp(tilt) estimate
  estimate.ned_from_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(tilt.norm(), tilt.normalized())).conjugate() *
      t0.ned_from_body;
  Vector15d sigma = Vector15d::Constant(1e-4);
  sigma.segment<2>(kErrTheta) = Eigen::Vector2d::Constant(1e-2);
  const Matrix15d p0 = sigma.cwiseAbs2().asDiagonal();
  const Eigen::Vector2d lever(150.0, 40.0);
  const Eigen::Vector2d ground = t0.position_ned_m.head<2>() + lever;
  const ProjectionPose predicted{estimate.position_ned_m, estimate.ned_from_body};
  const Eigen::Vector2d seen = ProjectThroughPrediction(ground, t0, predicted);
  PositionFix fix;
  fix.position_ne_m = estimate.position_ned_m.head<2>() + ground - seen;
  fix.covariance_ne_m2 = 1e-4 * Eigen::Matrix2d::Identity();
  const auto tilt_left = [&](const Eigen::Vector2d& tilt_lever) {
    ErrorStateEkf ekf(FilterOptions{}, estimate, p0);
    EXPECT_TRUE(ekf.UpdatePosition(fix, 0.0, nullptr, tilt_lever).accepted());
    return ErrorState(ekf.state(), t0).segment<2>(kErrTheta).norm();
  };
  const double off_nadir = tilt_left(seen - estimate.position_ned_m.head<2>());
  const double nadir = tilt_left(Eigen::Vector2d::Zero());
  std::printf("tilt error %.2f mrad: left %.3f mrad (off-nadir block), %.3f mrad (nadir block)\n",
              1e3 * tilt.norm(),
              1e3 * off_nadir,
              1e3 * nadir);
  EXPECT_LT(off_nadir, 0.1 * tilt.norm());
  EXPECT_GT(nadir, 0.3 * tilt.norm());
}

TEST(ErrorStateEkf, ShiftUpdatesWithoutFixesMakeDriftLinearNotQuadratic) {
  // No absolute fix: the shifts between clones 1 s apart bound the velocity
  // error, so the horizontal sigma grows far slower than unaided.
  RunOptions o;
  o.duration_s = 120.0;
  o.fix_period_s = 0.0;
  o.shift_period_s = 1.0;
  const RunResult aided = Simulate(o, 42);
  o.shift_period_s = 0.0;
  const RunResult unaided = Simulate(o, 42);
  const double a60 = aided.horizontal_sigma_m[59], a120 = aided.horizontal_sigma_m[119];
  const double u120 = unaided.horizontal_sigma_m[119];
  std::printf(
      "shift-aided sigma %.1f / %.1f m at 60 / 120 s, unaided %.1f m at 120 s\n", a60, a120, u120);
  EXPECT_LT(a120, 2.5 * a60);
  EXPECT_LT(a120, 0.3 * u120);
  EXPECT_EQ(aided.counts.accepted[static_cast<int>(UpdateKind::kVelocity)], 119);
}

TEST(ErrorStateEkf, FixBiasKeepsTheNeesInItsBandWhenFixesShareTheirError) {
  // 5 Hz fixes whose error is mostly a bias held for 4 s (20 fixes on the
  // same map features), then drawn anew: fused as independent fixes (their
  // full covariance every time) the filter becomes overconfident; with the
  // fix bias model (rho 1 within a hold, 0 at a change) it stays consistent.
  constexpr int kRuns = 30;
  RunOptions o;
  o.fix_period_s = 0.2;
  o.fix_sigma_m = 0.3;
  o.fix_bias_sigma_m = 2.0;
  o.fix_bias_hold = 20;
  o.heading = false;
  o.model_fix_bias = true;
  const auto [share, mean] = NeesShareInBand(o, kRuns, 5000);
  std::printf("fix bias model: mean NEES %.2f, %.0f%% of steps in band\n", mean, 100 * share);
  EXPECT_GE(share, 0.90);
  o.model_fix_bias = false;
  const auto [plain_share, plain_mean] = NeesShareInBand(o, kRuns, 5000);
  std::printf("independent fixes: mean NEES %.2f, %.0f%% of steps in band\n",
              plain_mean,
              100 * plain_share);
  EXPECT_LT(plain_share, 0.5);
  EXPECT_GT(plain_mean, 2.0 * mean);
}

TEST(ErrorStateEkf, FixBiasOfRepeatedFixesDoesNotCollapseAndARejectedFixLeavesItAlone) {
  // The same fix on the same features 200 times (rho = 1): the position's
  // variance stays at the bias's, where independent fixes would shrink it
  // like 1 / n. The ground at the camera's height: no tilt term.
  Truth truth;
  NominalState start = truth.State(0.0);
  const double ground = start.position_ned_m.z();
  ErrorStateEkf ekf(FilterOptions{}, start, InitialCovariance());
  PositionFix fix;
  fix.position_ne_m = start.position_ned_m.head<2>();
  FixBiasStep step;
  step.bias_covariance_ne_m2 = 4.0 * Eigen::Matrix2d::Identity();
  step.white_covariance_ne_m2 = 0.25 * Eigen::Matrix2d::Identity();
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(ekf.UpdatePositionBiased(fix, ground, step).accepted()) << i;
    step.correlation_ne = 1.0;
  }
  EXPECT_GT(ekf.covariance()(0, 0), 0.9 * 4.0 * 25.0 / (4.0 + 25.0));
  EXPECT_LT(ekf.covariance()(0, 0), 4.0);
  const Eigen::Matrix3d bias_covariance = ekf.fix_bias_covariance();
  const Eigen::Vector3d bias = ekf.fix_bias();
  const Matrix15d covariance = ekf.covariance();
  PositionFix outlier = fix;
  outlier.position_ne_m.x() += 80.0;
  step.correlation_ne = 0.0;  // would reset the bias, had the fix been fused
  EXPECT_EQ(ekf.UpdatePositionBiased(outlier, ground, step).status, UpdateStatus::kRejected);
  EXPECT_EQ(ekf.fix_bias_covariance(), bias_covariance);
  EXPECT_EQ(ekf.fix_bias(), bias);
  EXPECT_EQ(ekf.covariance(), covariance);
  // A new bias (rho = 0) on other features: the fix is informative again.
  fix.position_ne_m.x() += 1.0;
  ASSERT_TRUE(ekf.UpdatePositionBiased(fix, ground, step).accepted());
  EXPECT_LT(ekf.covariance()(0, 0), covariance(0, 0));
}

TEST(ErrorStateEkf, GrossOutlierFixIsRejectedByTheGateAndCounted) {
  const Truth truth;
  ErrorStateEkf ekf(FilterOptions{}, truth.State(0.0), InitialCovariance());
  const NominalState before = ekf.state();
  PositionFix fix;
  fix.position_ne_m = before.position_ned_m.head<2>() + Eigen::Vector2d(80.0, -60.0);
  fix.covariance_ne_m2 = Eigen::Matrix2d::Identity() * 4.0;
  const UpdateResult r = ekf.UpdatePosition(fix, 0.0);
  EXPECT_EQ(r.status, UpdateStatus::kRejected);
  EXPECT_EQ(r.dof, 2);
  EXPECT_GT(r.nis, r.gate);
  EXPECT_DOUBLE_EQ(r.gate, 9.210);
  EXPECT_EQ(ekf.counts().rejected[static_cast<int>(UpdateKind::kPosition)], 1);
  EXPECT_EQ(ekf.counts().accepted[static_cast<int>(UpdateKind::kPosition)], 0);
  EXPECT_EQ(ekf.state().position_ned_m, before.position_ned_m);
  EXPECT_EQ(ekf.covariance(), InitialCovariance());
  // A fix within the covariance is fused.
  fix.position_ne_m = before.position_ned_m.head<2>() + Eigen::Vector2d(3.0, -2.0);
  EXPECT_EQ(ekf.UpdatePosition(fix, 0.0).status, UpdateStatus::kAccepted);
  EXPECT_LT(ekf.covariance()(0, 0), 25.0);
}

TEST(ErrorStateEkf, OneDofFixChangesOnlyTheConstrainedDirection) {
  const Truth truth;
  NominalState start = truth.State(0.0);
  ErrorStateEkf ekf(FilterOptions{}, start, InitialCovariance());
  const Eigen::Vector2d u = Eigen::Vector2d(1.0, 1.0).normalized();
  const Eigen::Vector2d along(-u.y(), u.x());
  PositionFix fix;
  fix.dof = 1;
  fix.constrained_direction_ne = u;
  fix.variance_m2 = 1.0;
  fix.position_ne_m = start.position_ned_m.head<2>() + 4.0 * u + 30.0 * along;
  // Ground plane at the camera's height: no tilt term, so only position moves.
  const UpdateResult r = ekf.UpdatePosition(fix, start.position_ned_m.z());
  ASSERT_EQ(r.status, UpdateStatus::kAccepted);
  EXPECT_EQ(r.dof, 1);
  const Eigen::Vector2d moved =
      ekf.state().position_ned_m.head<2>() - start.position_ned_m.head<2>();
  EXPECT_NEAR(moved.dot(along), 0.0, 1e-9);
  EXPECT_NEAR(moved.dot(u), 4.0 * 25.0 / 26.0, 1e-9);
  const Eigen::Matrix2d p = ekf.covariance().block<2, 2>(0, 0);
  EXPECT_NEAR(along.dot(p * along), 25.0, 1e-9);
  EXPECT_NEAR(u.dot(p * u), 25.0 / 26.0, 1e-9);
  EXPECT_LT((ekf.covariance() - ekf.covariance().transpose()).norm(), 1e-12);
}

TEST(ErrorStateEkf, TranslationOnlyFixesObserveTheHeadingThroughTheirLever) {
  // The true heading is 1.5 degrees more than the estimate's; fixes of one
  // intersection each (translation only) at levers east and north of the
  // camera point move by dtheta_d J L (filter.h): fused, they turn the
  // heading towards the truth and shrink its sigma.
  const Truth truth;
  const NominalState start = truth.State(0.0);
  ErrorStateEkf ekf(FilterOptions{}, start, InitialCovariance());
  const double dpsi = 1.5 * kPi / 180.0;
  const double psi0 = ekf.HeadingRad();
  for (const Eigen::Vector2d& lever :
       {Eigen::Vector2d(0.0, 120.0), Eigen::Vector2d(120.0, 0.0), Eigen::Vector2d(-80.0, -90.0)}) {
    PositionFix fix;
    fix.covariance_ne_m2 = Eigen::Matrix2d::Identity() * 0.5;
    fix.heading_lever_ne_m = lever;
    // Each frame is projected through the current estimate's heading.
    const double error = std::remainder(psi0 + dpsi - ekf.HeadingRad(), 2.0 * kPi);
    fix.position_ne_m =
        start.position_ned_m.head<2>() + error * Eigen::Vector2d(-lever.y(), lever.x());
    // Ground plane at the camera's height: no tilt term.
    ASSERT_TRUE(ekf.UpdatePosition(fix, ekf.state().position_ned_m.z()).accepted());
  }
  const double turned = std::remainder(ekf.HeadingRad() - psi0, 2.0 * kPi);
  EXPECT_GT(turned, 0.8 * dpsi);
  EXPECT_LT(turned, 1.2 * dpsi);
  EXPECT_LT(std::sqrt(ekf.covariance()(kErrTheta + 2, kErrTheta + 2)), 0.5 * kPi / 180.0);
  // Without the lever the same fixes leave the heading alone.
  ErrorStateEkf plain(FilterOptions{}, start, InitialCovariance());
  PositionFix fix;
  fix.covariance_ne_m2 = Eigen::Matrix2d::Identity() * 0.5;
  fix.position_ne_m = start.position_ned_m.head<2>() + Eigen::Vector2d(-1.0, 2.0);
  ASSERT_TRUE(plain.UpdatePosition(fix, plain.state().position_ned_m.z()).accepted());
  EXPECT_NEAR(plain.HeadingRad(), psi0, 1e-9);
}

TEST(ErrorStateEkf, UnaidedCovarianceGrowsAidedStaysBounded) {
  RunOptions aided;
  aided.duration_s = 120.0;
  RunOptions unaided = aided;
  unaided.fix_period_s = 0.0;
  const RunResult a = Simulate(aided, 7);
  const RunResult u = Simulate(unaided, 7);
  ASSERT_EQ(a.horizontal_sigma_m.size(), 120u);
  // Unaided: the sigma grows at every step (the turn rotates the biases'
  // effect, so the growth is not a clean power of t here; the straight-line
  // shape is the relative-update test's).
  for (size_t i = 1; i < u.horizontal_sigma_m.size(); ++i) {
    ASSERT_GT(u.horizontal_sigma_m[i], u.horizontal_sigma_m[i - 1]) << i;
  }
  EXPECT_GT(u.horizontal_sigma_m[119], 100.0);
  double aided_max = 0.0;
  for (size_t i = 10; i < a.horizontal_sigma_m.size(); ++i) {
    aided_max = std::max(aided_max, a.horizontal_sigma_m[i]);
  }
  EXPECT_LT(aided_max, 4.0);
  EXPECT_EQ(a.counts.rejected[static_cast<int>(UpdateKind::kPosition)] +
                a.counts.accepted[static_cast<int>(UpdateKind::kPosition)],
            120);
}

// Over a stretch without absolute fixes, the ground velocity from
// frame-to-frame registration keeps the velocity error bounded: the position
// sigma grows about linearly (like sqrt(t) for white velocity errors plus the
// bounded velocity error times t), unaided it grows with t^2 and worse.
TEST(ErrorStateEkf, RelativeVelocityUpdatesMakeDriftLinearNotQuadratic) {
  RunOptions relative;
  relative.duration_s = 240.0;
  relative.fix_period_s = 0.0;
  relative.velocity_period_s = 0.2;
  RunOptions unaided = relative;
  unaided.velocity_period_s = 0.0;
  const RunResult r = Simulate(relative, 11);
  const RunResult u = Simulate(unaided, 11);
  const double r60 = r.horizontal_sigma_m[59], r120 = r.horizontal_sigma_m[119],
               r240 = r.horizontal_sigma_m[239];
  const double u60 = u.horizontal_sigma_m[59], u120 = u.horizontal_sigma_m[119],
               u240 = u.horizontal_sigma_m[239];
  std::printf(
      "horizontal sigma at 60/120/240 s: relative %.1f %.1f %.1f m, unaided %.1f %.1f %.1f m\n",
      r60,
      r120,
      r240,
      u60,
      u120,
      u240);
  std::printf("horizontal error at 240 s: relative %.1f m, unaided %.1f m\n",
              r.horizontal_error_m[239],
              u.horizontal_error_m[239]);
  // Unaided, the growth over 120-240 s is more than three times that over
  // 60-120 s (twice for a linear drift, four times for a quadratic one);
  // with the relative updates the sigma grows at most linearly from 60 to
  // 240 s (a power of t <= 1: the heading error, unobserved by a velocity,
  // turns the velocity into a slowly growing position error).
  EXPECT_GT((u240 - u120) / (u120 - u60), 3.0);
  EXPECT_LE(std::log(r240 / r60) / std::log(4.0), 1.0);
  EXPECT_LT(r240, 0.1 * u240);
  EXPECT_LT(r.horizontal_error_m[239], 4.0 * r240);
}

TEST(ErrorStateEkf, ImuTimeMustIncreaseWithoutGaps) {
  ErrorStateEkf ekf(FilterOptions{}, NominalState{}, InitialCovariance());
  ImuSample s;
  s.specific_force_mps2 = Eigen::Vector3d(0, 0, -kGravity);
  ekf.Propagate(s);
  s.time_s = 0.01;
  ekf.Propagate(s);
  s.time_s = 0.005;
  EXPECT_THROW(ekf.Propagate(s), InputError);
  s.time_s = 2.0;
  EXPECT_THROW(ekf.Propagate(s), InputError);
  // At rest, level: the state stays put.
  EXPECT_LT(ekf.state().position_ned_m.norm(), 1e-9);
}

TEST(ErrorStateEkf, OptionsAreChecked) {
  FilterOptions o;
  o.gate_probability = 0.9;
  EXPECT_THROW(ErrorStateEkf(o, NominalState{}, InitialCovariance()), OptionError);
  o = FilterOptions{};
  o.imu.gyro_noise_density = -1.0;
  EXPECT_THROW(ErrorStateEkf(o, NominalState{}, InitialCovariance()), OptionError);
  EXPECT_DOUBLE_EQ(ChiSquareGate(1, 0.99), 6.635);
  EXPECT_DOUBLE_EQ(ChiSquareGate(2, 0.95), 5.991);
}

// The flight simulator's truth and IMU (flight/trajectory.h, imu.h) in the
// filter's mechanisation: the same world model, so a noiseless IMU
// reproduces the truth, and with the consumer-MEMS noise (scale factors off:
// they are not in the state) the NEES stays in its band.
flight::Trajectory SquareFlight() {
  flight::TrajectoryOptions t;
  t.speed_mps = 50.0;
  t.altitude_agl_m = 150.0;
  t.max_bank_deg = 30.0;
  return flight::Trajectory::Plan({{0, 0}, {2000, 0}, {2000, 2000}, {0, 2000}}, t);
}

NominalState FromSample(const flight::TrajectorySample& s) {
  NominalState n;
  n.time_s = s.t_s;
  n.position_ned_m = s.position_ned_m;
  n.velocity_ned_mps = s.velocity_ned_mps;
  n.ned_from_body = s.ned_from_body;
  return n;
}

TEST(ErrorStateEkf, NoiselessFlightImuReproducesTheFlightTruth) {
  const flight::Trajectory trajectory = SquareFlight();
  const auto& samples = trajectory.samples();
  ErrorStateEkf ekf(FilterOptions{}, FromSample(samples.front()), InitialCovariance());
  flight::ImuSimulator imu(flight::ImuGrade::Preset("perfect"), 100.0, 1);
  for (const auto& s : samples) {
    const flight::ImuSample m =
        imu.Measure(s.t_s, s.specific_force_mps2, s.angular_rate_radps, -s.position_ned_m.z());
    ekf.Propagate({m.t_s, m.accel_mps2, m.gyro_radps});
  }
  const double error = (ekf.state().position_ned_m - samples.back().position_ned_m).norm();
  std::printf("noiseless strapdown over %.0f s: %.3f m\n", trajectory.duration_s(), error);
  EXPECT_LT(error, 2.0);
}

TEST(ErrorStateEkf, NeesInItsBandOnTheFlightSimulatorsImu) {
  const flight::Trajectory trajectory = SquareFlight();
  const auto& samples = trajectory.samples();
  flight::ImuGrade grade = flight::ImuGrade::Preset("consumer-mems");
  grade.accel_scale_factor_sigma_ppm = 0.0;
  grade.gyro_scale_factor_sigma_ppm = 0.0;
  FilterOptions options;
  options.imu.accel_noise_density = grade.accel_noise_density_mps2_per_sqrthz;
  options.imu.gyro_noise_density = grade.gyro_noise_density_radps_per_sqrthz;
  options.imu.accel_bias_random_walk = grade.accel_bias_random_walk_mps3_per_sqrthz;
  options.imu.gyro_bias_random_walk = grade.gyro_bias_random_walk_radps2_per_sqrthz;
  Matrix15d p0 = InitialCovariance();
  for (int i = 0; i < 3; ++i) {
    p0(kErrBa + i, kErrBa + i) = grade.accel_bias_sigma_mps2 * grade.accel_bias_sigma_mps2;
    p0(kErrBg + i, kErrBg + i) = grade.gyro_bias_sigma_radps * grade.gyro_bias_sigma_radps;
  }
  constexpr int kRuns = 20;
  const size_t steps = std::min<size_t>(samples.size(), 12001);  // 120 s
  std::vector<double> mean;
  for (int r = 0; r < kRuns; ++r) {
    std::mt19937_64 rng(500 + r);
    std::normal_distribution<double> n01(0.0, 1.0);
    flight::ImuSimulator imu(grade, 100.0, 900 + r);
    NominalState start = FromSample(samples.front());
    start.accel_bias_mps2 = imu.errors().accel_bias_mps2;
    start.gyro_bias_radps = imu.errors().gyro_bias_radps;
    // Draw the start from P0 (the biases: the simulator's turn-on draw).
    NominalState guess = PerturbedStart(start, rng);
    guess.accel_bias_mps2.setZero();
    guess.gyro_bias_radps.setZero();
    ErrorStateEkf ekf(options, guess, p0);
    int k_out = 0;
    for (size_t k = 0; k < steps; ++k) {
      const auto& s = samples[k];
      const flight::ImuSample m =
          imu.Measure(s.t_s, s.specific_force_mps2, s.angular_rate_radps, -s.position_ned_m.z());
      ekf.Propagate({m.t_s, m.accel_mps2, m.gyro_radps});
      if (k == 0 || k % 100 != 0) continue;
      NominalState now = FromSample(s);
      now.accel_bias_mps2 = imu.errors().accel_bias_mps2;
      now.gyro_bias_radps = imu.errors().gyro_bias_radps;
      const Vector15d dx = ErrorState(ekf.state(), now);
      if (mean.size() <= static_cast<size_t>(k_out)) mean.push_back(0.0);
      mean[k_out++] += dx.dot(ekf.covariance().ldlt().solve(dx)) / kRuns;
      ekf.UpdateHeight(s.position_ned_m.z() + n01(rng), 1.0);
      if (k % 200 == 0) {
        const Eigen::Vector3d th = dx.segment<3>(kErrTheta);
        const double h_agl = -s.position_ned_m.z();
        PositionFix fix;
        fix.position_ne_m = s.position_ned_m.head<2>() + h_agl * Eigen::Vector2d(th.y(), -th.x()) +
                            2.0 * Eigen::Vector2d(n01(rng), n01(rng));
        fix.covariance_ne_m2 = Eigen::Matrix2d::Identity() * 4.0;
        ekf.UpdatePosition(fix, 0.0);
      }
    }
  }
  const double lo = ChiSquareQuantile(15.0 * kRuns, -1.959964) / kRuns;
  const double hi = ChiSquareQuantile(15.0 * kRuns, 1.959964) / kRuns;
  int inside = 0;
  double overall = 0.0;
  for (double m : mean) {
    inside += (m >= lo && m <= hi);
    overall += m / mean.size();
  }
  std::printf("flight IMU NEES: mean %.2f over %zu steps, %d in [%.2f, %.2f]\n",
              overall,
              mean.size(),
              inside,
              lo,
              hi);
  EXPECT_GE(inside, static_cast<int>(0.9 * mean.size()));
}

}  // namespace
}  // namespace survey::nav
