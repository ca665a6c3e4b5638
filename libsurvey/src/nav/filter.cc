// The equations are in the header (nav/filter.h); this file implements them.
#include "survey/nav/filter.h"

#include <cmath>
#include <limits>

#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::nav {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Quaterniond ExpQuat(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (angle < 1e-12) {
    Eigen::Quaterniond q(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z());
    return q.normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / angle));
}

bool Finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

}  // namespace

void ImuNoise::Check() const {
  const double values[] = {
      accel_noise_density, gyro_noise_density, accel_bias_random_walk, gyro_bias_random_walk};
  const char* names[] = {"accel_noise_density",
                         "gyro_noise_density",
                         "accel_bias_random_walk",
                         "gyro_bias_random_walk"};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(values[i]) || values[i] < 0.0) {
      throw OptionError(std::string("IMU noise ") + names[i] + " must be finite and >= 0");
    }
  }
}

void FilterOptions::Check() const {
  imu.Check();
  if (!std::isfinite(gravity_mps2) || gravity_mps2 < 9.7 || gravity_mps2 > 9.9) {
    throw OptionError("filter gravity_mps2 must be in [9.7, 9.9]");
  }
  if (gate_probability != 0.95 && gate_probability != 0.99) {
    throw OptionError("filter gate_probability must be 0.95 or 0.99");
  }
  if (!(max_imu_gap_s > 0.0) || !std::isfinite(max_imu_gap_s)) {
    throw OptionError("filter max_imu_gap_s must be > 0");
  }
}

const char* ToString(UpdateKind kind) {
  switch (kind) {
    case UpdateKind::kHeight:
      return "height";
    case UpdateKind::kPosition:
      return "position";
    case UpdateKind::kHeading:
      return "heading";
    case UpdateKind::kVelocity:
      return "velocity";
  }
  return "?";
}

const char* ToString(UpdateStatus status) {
  switch (status) {
    case UpdateStatus::kAccepted:
      return "accepted";
    case UpdateStatus::kRejected:
      return "rejected_gate";
    case UpdateStatus::kInvalid:
      return "invalid";
  }
  return "?";
}

double ChiSquareGate(int dof, double probability) {
  SURVEY_CHECK(dof >= 1 && dof <= 3) << "dof " << dof;
  if (probability == 0.95) {
    constexpr double k95[] = {3.841, 5.991, 7.815};
    return k95[dof - 1];
  }
  SURVEY_CHECK(probability == 0.99) << "probability " << probability;
  constexpr double k99[] = {6.635, 9.210, 11.345};
  return k99[dof - 1];
}

ErrorStateEkf::ErrorStateEkf(const FilterOptions& options,
                             const NominalState& initial,
                             const Matrix15d& initial_covariance)
    : options_(options), state_(initial), covariance_(initial_covariance) {
  options_.Check();
  SURVEY_CHECK(initial_covariance.allFinite()) << "initial covariance";
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  state_.ned_from_body.normalize();
}

void ErrorStateEkf::Propagate(const ImuSample& sample) {
  if (!sample.specific_force_mps2.allFinite() || !sample.angular_rate_radps.allFinite() ||
      !std::isfinite(sample.time_s)) {
    throw InputError("IMU sample at t = " + std::to_string(sample.time_s) + " s is not finite");
  }
  const double dt = sample.time_s - state_.time_s;
  if (dt <= 0.0) {
    if (dt == 0.0) {  // a sample at the state's time: the start of the first interval
      last_sample_ = sample;
      have_last_sample_ = true;
      return;
    }
    throw InputError("IMU time not increasing: sample at " + std::to_string(sample.time_s) +
                     " s after the state at " + std::to_string(state_.time_s) + " s");
  }
  if (dt > options_.max_imu_gap_s) {
    throw InputError("IMU gap of " + std::to_string(dt) +
                     " s at t = " + std::to_string(state_.time_s) + " s (more than " +
                     std::to_string(options_.max_imu_gap_s) + " s)");
  }
  const ImuSample& first = have_last_sample_ ? last_sample_ : sample;
  const Eigen::Vector3d w =
      0.5 * (first.angular_rate_radps + sample.angular_rate_radps) - state_.gyro_bias_radps;
  const Eigen::Vector3d a =
      0.5 * (first.specific_force_mps2 + sample.specific_force_mps2) - state_.accel_bias_mps2;
  const Eigen::Vector3d g(0.0, 0.0, options_.gravity_mps2);

  const Eigen::Quaterniond q0 = state_.ned_from_body;
  const Eigen::Quaterniond q_mid = (q0 * ExpQuat(0.5 * dt * w)).normalized();
  const Eigen::Quaterniond q1 = (q0 * ExpQuat(dt * w)).normalized();
  const Eigen::Matrix3d r_mid = q_mid.toRotationMatrix();
  const Eigen::Vector3d accel_ned = r_mid * a + g;

  // Covariance first, with F and G at the interval's mean attitude.
  Matrix15d f = Matrix15d::Zero();
  f.block<3, 3>(kErrP, kErrV).setIdentity();
  f.block<3, 3>(kErrV, kErrTheta) = -Skew(r_mid * a);
  f.block<3, 3>(kErrV, kErrBa) = -r_mid;
  f.block<3, 3>(kErrTheta, kErrBg) = -r_mid;
  const Matrix15d phi = Matrix15d::Identity() + f * dt + 0.5 * dt * dt * f * f;

  Eigen::Matrix<double, 15, 12> gm = Eigen::Matrix<double, 15, 12>::Zero();
  gm.block<3, 3>(kErrV, 0) = -r_mid;
  gm.block<3, 3>(kErrTheta, 3) = -r_mid;
  gm.block<3, 3>(kErrBa, 6).setIdentity();
  gm.block<3, 3>(kErrBg, 9).setIdentity();
  Eigen::Matrix<double, 12, 1> qc;
  const ImuNoise& n = options_.imu;
  qc << Eigen::Vector3d::Constant(n.accel_noise_density * n.accel_noise_density),
      Eigen::Vector3d::Constant(n.gyro_noise_density * n.gyro_noise_density),
      Eigen::Vector3d::Constant(n.accel_bias_random_walk * n.accel_bias_random_walk),
      Eigen::Vector3d::Constant(n.gyro_bias_random_walk * n.gyro_bias_random_walk);
  const Eigen::Matrix<double, 15, 12> phi_g = phi * gm;
  const Matrix15d qd = phi_g * qc.asDiagonal() * phi_g.transpose() * dt;
  covariance_ = phi * covariance_ * phi.transpose() + qd;
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  if (fix_bias_active_) fix_bias_cross_ = (phi * fix_bias_cross_).eval();
  if (clone_active_) clone_cross_ = (phi * clone_cross_).eval();

  state_.position_ned_m += state_.velocity_ned_mps * dt + 0.5 * dt * dt * accel_ned;
  state_.velocity_ned_mps += accel_ned * dt;
  state_.ned_from_body = q1;
  state_.time_s = sample.time_s;
  last_sample_ = sample;
  have_last_sample_ = true;
}

UpdateResult ErrorStateEkf::Update(UpdateKind kind,
                                   const Eigen::VectorXd& innovation,
                                   const Eigen::MatrixXd& h,
                                   const Eigen::MatrixXd& measurement_covariance) {
  return Update(
      kind, innovation, h, Eigen::MatrixXd::Zero(innovation.size(), 3), measurement_covariance);
}

UpdateResult ErrorStateEkf::Update(UpdateKind kind,
                                   const Eigen::VectorXd& innovation,
                                   const Eigen::MatrixXd& h,
                                   const Eigen::MatrixXd& h_bias,
                                   const Eigen::MatrixXd& measurement_covariance) {
  return Update(kind,
                innovation,
                h,
                h_bias,
                Eigen::MatrixXd::Zero(innovation.size(), 6),
                measurement_covariance);
}

UpdateResult ErrorStateEkf::Update(UpdateKind kind,
                                   const Eigen::VectorXd& innovation,
                                   const Eigen::MatrixXd& h,
                                   const Eigen::MatrixXd& h_bias,
                                   const Eigen::MatrixXd& h_clone,
                                   const Eigen::MatrixXd& measurement_covariance) {
  UpdateResult result;
  result.kind = kind;
  result.dof = static_cast<int>(innovation.size());
  const int k = static_cast<int>(kind);
  SURVEY_CHECK(result.dof >= 1 && result.dof <= 3) << "update of " << result.dof << " rows";
  SURVEY_CHECK(h.rows() == result.dof && h.cols() == 15) << "H is " << h.rows() << "x" << h.cols();
  SURVEY_CHECK(h_bias.rows() == result.dof && h_bias.cols() == 3)
      << "H of the fix bias is " << h_bias.rows() << "x" << h_bias.cols();
  SURVEY_CHECK(h_clone.rows() == result.dof && h_clone.cols() == 6)
      << "H of the clone is " << h_clone.rows() << "x" << h_clone.cols();
  SURVEY_CHECK(measurement_covariance.rows() == result.dof &&
               measurement_covariance.cols() == result.dof)
      << "measurement covariance size";
  result.gate = ChiSquareGate(result.dof, options_.gate_probability);
  if (!Finite(innovation) || !Finite(h) || !Finite(h_bias) || !Finite(h_clone) ||
      !Finite(measurement_covariance)) {
    ++counts_.invalid[k];
    return result;
  }
  // The 15 error states, then the fix bias (3) once it is in use, then the
  // clone (6) while there is one: the same equations on the augmented state.
  const int ib = 15;                          // first fix bias index
  const int ic = fix_bias_active_ ? 18 : 15;  // first clone index
  const int n = ic + (clone_active_ ? 6 : 0);
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd hn(result.dof, n);
  p.topLeftCorner<15, 15>() = covariance_;
  hn.leftCols<15>() = h;
  if (fix_bias_active_) {
    p.block<15, 3>(0, ib) = fix_bias_cross_;
    p.block<3, 15>(ib, 0) = fix_bias_cross_.transpose();
    p.block<3, 3>(ib, ib) = fix_bias_covariance_;
    hn.middleCols<3>(ib) = h_bias;
  } else {
    SURVEY_CHECK(h_bias.isZero()) << "an update of the fix bias before the bias is in use";
  }
  if (clone_active_) {
    p.block<15, 6>(0, ic) = clone_cross_;
    p.block<6, 15>(ic, 0) = clone_cross_.transpose();
    p.block<6, 6>(ic, ic) = clone_covariance_;
    if (fix_bias_active_) {
      p.block<3, 6>(ib, ic) = clone_bias_cross_;
      p.block<6, 3>(ic, ib) = clone_bias_cross_.transpose();
    }
    hn.middleCols<6>(ic) = h_clone;
  } else {
    SURVEY_CHECK(h_clone.isZero()) << "an update of the clone without a clone";
  }
  const Eigen::MatrixXd rm = 0.5 * (measurement_covariance + measurement_covariance.transpose());
  const Eigen::MatrixXd ph = p * hn.transpose();
  const Eigen::MatrixXd s = hn * ph + rm;
  const Eigen::LLT<Eigen::MatrixXd> llt(s);
  if (llt.info() != Eigen::Success || rm.diagonal().minCoeff() <= 0.0) {
    ++counts_.invalid[k];
    return result;
  }
  result.nis = innovation.dot(llt.solve(innovation));
  if (!(result.nis <= result.gate)) {
    result.status = UpdateStatus::kRejected;
    ++counts_.rejected[k];
    return result;
  }
  const Eigen::MatrixXd gain = llt.solve(ph.transpose()).transpose();  // P H^T S^-1
  const Eigen::VectorXd dx = gain * innovation;
  const Eigen::MatrixXd i_kh = Eigen::MatrixXd::Identity(n, n) - gain * hn;
  Eigen::MatrixXd updated = i_kh * p * i_kh.transpose() + gain * rm * gain.transpose();
  updated = 0.5 * (updated + updated.transpose()).eval();
  covariance_ = updated.topLeftCorner<15, 15>();
  if (fix_bias_active_) {
    fix_bias_cross_ = updated.block<15, 3>(0, ib);
    fix_bias_covariance_ = updated.block<3, 3>(ib, ib);
    fix_bias_ += dx.segment<3>(ib);
  }
  if (clone_active_) {
    clone_cross_ = updated.block<15, 6>(0, ic);
    clone_covariance_ = updated.block<6, 6>(ic, ic);
    if (fix_bias_active_) clone_bias_cross_ = updated.block<3, 6>(ib, ic);
    clone_position_ += dx.segment<3>(ic);
    clone_attitude_ = (ExpQuat(dx.segment<3>(ic + 3)) * clone_attitude_).normalized();
  }

  state_.position_ned_m += dx.segment<3>(kErrP);
  state_.velocity_ned_mps += dx.segment<3>(kErrV);
  state_.ned_from_body = (ExpQuat(dx.segment<3>(kErrTheta)) * state_.ned_from_body).normalized();
  state_.accel_bias_mps2 += dx.segment<3>(kErrBa);
  state_.gyro_bias_radps += dx.segment<3>(kErrBg);
  result.status = UpdateStatus::kAccepted;
  ++counts_.accepted[k];
  return result;
}

UpdateResult ErrorStateEkf::UpdateHeight(double down_m, double sigma_m) {
  Eigen::Matrix<double, 1, 15> h = Eigen::Matrix<double, 1, 15>::Zero();
  h(0, kErrP + 2) = 1.0;
  Eigen::VectorXd y(1);
  y(0) = down_m - state_.position_ned_m.z();
  Eigen::MatrixXd rm(1, 1);
  rm(0, 0) = sigma_m * sigma_m;
  return Update(UpdateKind::kHeight, y, h, rm);
}

namespace {

// H of a 2-dof fix (the position fix of the header: tilt and heading lever).
Eigen::Matrix<double, 2, 15> PositionJacobian(const PositionFix& fix,
                                              double h_agl,
                                              const Eigen::Vector2d& tilt_lever) {
  Eigen::Matrix<double, 2, 15> h2 = Eigen::Matrix<double, 2, 15>::Zero();
  h2.block<2, 2>(0, kErrP).setIdentity();
  // The tilt term off the nadir (the features at `tilt_lever` from it).
  // (No off-nadir term for a camera on the ground plane, h_agl 0.)
  const double n = tilt_lever.x(), e = tilt_lever.y();
  const double inv_h = std::abs(h_agl) > 1e-6 ? 1.0 / h_agl : 0.0;
  h2(0, kErrTheta + 0) = -n * e * inv_h;
  h2(0, kErrTheta + 1) = h_agl + n * n * inv_h;
  h2(1, kErrTheta + 0) = -h_agl - e * e * inv_h;
  h2(1, kErrTheta + 1) = n * e * inv_h;
  // A translation-only fix moves with the heading error: dtheta_d J lever.
  h2(0, kErrTheta + 2) = -fix.heading_lever_ne_m.y();
  h2(1, kErrTheta + 2) = fix.heading_lever_ne_m.x();
  return h2;
}

// H of the heading (yaw of R); zero when the heading is undefined.
Eigen::Matrix<double, 1, 15> HeadingJacobian(const Eigen::Matrix3d& r, bool* defined) {
  const double c = r(0, 0) * r(0, 0) + r(1, 0) * r(1, 0);
  Eigen::Matrix<double, 1, 15> h = Eigen::Matrix<double, 1, 15>::Zero();
  *defined = c > 1e-9;
  if (*defined) {
    h(0, kErrTheta + 0) = -r(0, 0) * r(2, 0) / c;
    h(0, kErrTheta + 1) = -r(1, 0) * r(2, 0) / c;
  }
  h(0, kErrTheta + 2) = 1.0;
  return h;
}

bool InUnit(double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }

}  // namespace

UpdateResult ErrorStateEkf::FusePosition(const PositionFix& fix,
                                         double ground_down_m,
                                         const Eigen::Matrix<double, 2, 3>& h_bias2,
                                         const Eigen::Vector2d& offset_ne_m,
                                         const Eigen::Matrix2d& covariance_ne_m2,
                                         double variance_m2,
                                         const Eigen::Vector2d& tilt_lever_ne_m) {
  const Eigen::Matrix<double, 2, 15> h2 =
      PositionJacobian(fix, ground_down_m - state_.position_ned_m.z(), tilt_lever_ne_m);
  const Eigen::Vector2d y2 = fix.position_ne_m - state_.position_ned_m.head<2>() - offset_ne_m;
  if (fix.dof == 2) return Update(UpdateKind::kPosition, y2, h2, h_bias2, covariance_ne_m2);
  SURVEY_CHECK(fix.dof == 1) << "fix dof " << fix.dof;
  const Eigen::Vector2d u = fix.constrained_direction_ne.normalized();
  Eigen::VectorXd y(1);
  y(0) = u.dot(y2);
  Eigen::MatrixXd rm(1, 1);
  rm(0, 0) = variance_m2;
  return Update(UpdateKind::kPosition, y, u.transpose() * h2, u.transpose() * h_bias2, rm);
}

UpdateResult ErrorStateEkf::UpdatePosition(const PositionFix& fix,
                                           double ground_down_m,
                                           UpdateResult* heading,
                                           const Eigen::Vector2d& tilt_lever_ne_m) {
  if (heading != nullptr) *heading = UpdateResult{UpdateKind::kHeading};
  const UpdateResult result = FusePosition(fix,
                                           ground_down_m,
                                           Eigen::Matrix<double, 2, 3>::Zero(),
                                           Eigen::Vector2d::Zero(),
                                           fix.covariance_ne_m2,
                                           fix.variance_m2,
                                           tilt_lever_ne_m);
  if (result.accepted() && fix.has_heading && heading != nullptr) {
    *heading = UpdateHeading(fix.heading_correction_deg, fix.heading_sigma_deg);
  }
  return result;
}

UpdateResult ErrorStateEkf::UpdatePositionBiased(const PositionFix& fix,
                                                 double ground_down_m,
                                                 const FixBiasStep& step,
                                                 UpdateResult* heading,
                                                 const Eigen::Vector2d& tilt_lever_ne_m) {
  SURVEY_CHECK(InUnit(step.correlation_ne) && InUnit(step.correlation_heading))
      << "fix bias correlations " << step.correlation_ne << ", " << step.correlation_heading;
  if (heading != nullptr) *heading = UpdateResult{UpdateKind::kHeading};
  // The Gauss-Markov step of the bias to this fix's features (header).
  const bool was_active = fix_bias_active_;
  const Eigen::Vector3d bias_before = fix_bias_;
  const Eigen::Matrix3d bias_covariance_before = fix_bias_covariance_;
  const Eigen::Matrix<double, 15, 3> cross_before = fix_bias_cross_;
  const Eigen::Matrix<double, 3, 6> clone_cross_before = clone_bias_cross_;
  Eigen::Matrix3d c = fix_bias_covariance_;  // a bias this fix does not see keeps its variance
  c.topLeftCorner<2, 2>() =
      0.5 * (step.bias_covariance_ne_m2 + step.bias_covariance_ne_m2.transpose());
  c.block<2, 1>(0, 2).setZero();
  c.block<1, 2>(2, 0).setZero();
  if (fix.has_heading) c(2, 2) = step.bias_variance_heading_rad2;
  // A bias component without a fix yet starts independent (rho = 0) at C.
  const Eigen::Vector3d a(was_active ? step.correlation_ne : 0.0,
                          was_active ? step.correlation_ne : 0.0,
                          fix_bias_covariance_(2, 2) > 0.0 ? step.correlation_heading : 0.0);
  const Eigen::Matrix3d am = a.asDiagonal();
  fix_bias_active_ = true;
  fix_bias_ = am * fix_bias_;
  fix_bias_covariance_ = am * fix_bias_covariance_ * am + c - am * c * am;
  fix_bias_covariance_ = 0.5 * (fix_bias_covariance_ + fix_bias_covariance_.transpose()).eval();
  fix_bias_cross_ = fix_bias_cross_ * am;
  clone_bias_cross_ = am * clone_bias_cross_;

  Eigen::Matrix<double, 2, 3> hb2 = Eigen::Matrix<double, 2, 3>::Zero();
  hb2.leftCols<2>().setIdentity();
  const Eigen::Vector2d u = fix.constrained_direction_ne.normalized();
  const UpdateResult result = FusePosition(fix,
                                           ground_down_m,
                                           hb2,
                                           fix_bias_.head<2>(),
                                           step.white_covariance_ne_m2,
                                           u.dot(step.white_covariance_ne_m2 * u),
                                           tilt_lever_ne_m);
  if (!result.accepted()) {
    fix_bias_active_ = was_active;
    fix_bias_ = bias_before;
    fix_bias_covariance_ = bias_covariance_before;
    fix_bias_cross_ = cross_before;
    clone_bias_cross_ = clone_cross_before;
    return result;
  }
  if (fix.has_heading && heading != nullptr) {
    bool defined = false;
    const Eigen::Matrix<double, 1, 15> h =
        HeadingJacobian(state_.ned_from_body.toRotationMatrix(), &defined);
    Eigen::Matrix<double, 1, 3> hb(0.0, 0.0, 1.0);
    Eigen::VectorXd y(1);
    y(0) = defined ? WrapPiRad(fix.heading_correction_deg * kRadPerDeg - fix_bias_(2))
                   : std::numeric_limits<double>::quiet_NaN();
    Eigen::MatrixXd rm(1, 1);
    rm(0, 0) = step.white_variance_heading_rad2;
    *heading = Update(UpdateKind::kHeading, y, h, hb, rm);
  }
  return result;
}

double ErrorStateEkf::HeadingRad() const {
  const Eigen::Matrix3d r = state_.ned_from_body.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

UpdateResult ErrorStateEkf::UpdateHeading(double correction_deg, double sigma_deg) {
  bool defined = false;
  const Eigen::Matrix<double, 1, 15> h =
      HeadingJacobian(state_.ned_from_body.toRotationMatrix(), &defined);
  Eigen::VectorXd y(1);
  // A NaN innovation when the heading is undefined: counted as invalid.
  y(0) =
      defined ? WrapPiRad(correction_deg * kRadPerDeg) : std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd rm(1, 1);
  const double sigma_rad = sigma_deg * kRadPerDeg;
  rm(0, 0) = sigma_rad * sigma_rad;
  return Update(UpdateKind::kHeading, y, h, rm);
}

UpdateResult ErrorStateEkf::UpdateVelocity2(const Eigen::Vector2d& velocity_ne_mps,
                                            const Eigen::Matrix2d& covariance_m2ps2) {
  Eigen::Matrix<double, 2, 15> h = Eigen::Matrix<double, 2, 15>::Zero();
  h.block<2, 2>(0, kErrV).setIdentity();
  h(0, kErrTheta + 2) = state_.velocity_ned_mps.y();
  h(1, kErrTheta + 2) = -state_.velocity_ned_mps.x();
  const Eigen::Vector2d y = velocity_ne_mps - state_.velocity_ned_mps.head<2>();
  return Update(UpdateKind::kVelocity, y, h, covariance_m2ps2);
}

UpdateResult ErrorStateEkf::UpdateVelocity1(const Eigen::Vector2d& direction_ne,
                                            double velocity_mps,
                                            double variance_m2ps2) {
  const Eigen::Vector2d u = direction_ne.normalized();
  Eigen::Matrix<double, 1, 15> h = Eigen::Matrix<double, 1, 15>::Zero();
  h.block<1, 2>(0, kErrV) = u.transpose();
  h(0, kErrTheta + 2) =
      u.dot(Eigen::Vector2d(state_.velocity_ned_mps.y(), -state_.velocity_ned_mps.x()));
  Eigen::VectorXd y(1);
  y(0) = velocity_mps - u.dot(state_.velocity_ned_mps.head<2>());
  Eigen::MatrixXd rm(1, 1);
  rm(0, 0) = variance_m2ps2;
  return Update(UpdateKind::kVelocity, y, h, rm);
}

namespace {

// The indices of the cloned error states: dp 0-2, dtheta 6-8.
constexpr int kCloned[6] = {0, 1, 2, 6, 7, 8};

// Log of the global rotation taking `from` to `to` (to = Exp(theta) from).
Eigen::Vector3d GlobalAngle(const Eigen::Quaterniond& to, const Eigen::Quaterniond& from) {
  Eigen::AngleAxisd aa(to * from.conjugate());
  double angle = aa.angle();
  if (angle > kPi) angle -= 2.0 * kPi;
  return angle * aa.axis();
}

// d(g)/d(dp, dtheta) of a frame's projected features (THE POSE CLONE): at
// height h_agl, lever L = the features' centroid minus the camera's ground
// point.
Eigen::Matrix<double, 2, 6> ProjectionBlock(double h_agl, const Eigen::Vector2d& lever) {
  const double n = lever.x(), e = lever.y(), h = h_agl;
  const double inv_h = std::abs(h) > 1e-6 ? 1.0 / h : 0.0;  // none on the ground plane
  Eigen::Matrix<double, 2, 6> b;
  b << -1.0, 0.0, n * inv_h, n * e * inv_h, -h - n * n * inv_h, e,  //
      0.0, -1.0, e * inv_h, h + e * e * inv_h, -n * e * inv_h, -n;
  return b;
}

// The correction of a projection pose by the current estimate: (p - p_proj,
// Log of the attitude step).
Eigen::Matrix<double, 6, 1> Correction(const Eigen::Vector3d& p,
                                       const Eigen::Quaterniond& q,
                                       const ProjectionPose& projected) {
  Eigen::Matrix<double, 6, 1> c;
  c << p - projected.position_ned_m, GlobalAngle(q, projected.ned_from_body);
  return c;
}

}  // namespace

void ErrorStateEkf::CloneAnchorPose() {
  clone_active_ = true;
  clone_position_ = state_.position_ned_m;
  clone_attitude_ = state_.ned_from_body;
  for (int i = 0; i < 6; ++i) {
    clone_cross_.col(i) = covariance_.col(kCloned[i]);
    for (int j = 0; j < 6; ++j) clone_covariance_(i, j) = covariance_(kCloned[i], kCloned[j]);
    clone_bias_cross_.col(i) = fix_bias_active_ ? Eigen::Vector3d(fix_bias_cross_.row(kCloned[i]))
                                                : Eigen::Vector3d::Zero();
  }
}

void ErrorStateEkf::DropAnchorClone() {
  clone_active_ = false;
  clone_covariance_.setZero();
  clone_cross_.setZero();
  clone_bias_cross_.setZero();
}

Eigen::Vector2d ErrorStateEkf::PredictedShift(const ProjectionPose& anchor,
                                              const ProjectionPose& current,
                                              double ground_down_m) const {
  const Eigen::Matrix<double, 2, 6> bk =
      ProjectionBlock(ground_down_m - state_.position_ned_m.z(), current.lever_ne_m);
  const Eigen::Matrix<double, 2, 6> ba =
      ProjectionBlock(ground_down_m - clone_position_.z(), anchor.lever_ne_m);
  return bk * Correction(state_.position_ned_m, state_.ned_from_body, current) -
         ba * Correction(clone_position_, clone_attitude_, anchor);
}

UpdateResult ErrorStateEkf::UpdateShift(const Eigen::Vector2d& shift_ne_m,
                                        const Eigen::Matrix2d& covariance_m2,
                                        const Eigen::Vector2d* direction_ne,
                                        double variance_m2,
                                        const ProjectionPose& anchor,
                                        const ProjectionPose& current,
                                        double ground_down_m) {
  const int dof = direction_ne != nullptr ? 1 : 2;
  if (!clone_active_) {
    UpdateResult invalid;
    invalid.kind = UpdateKind::kVelocity;
    invalid.dof = dof;
    invalid.gate = ChiSquareGate(dof, options_.gate_probability);
    ++counts_.invalid[static_cast<int>(UpdateKind::kVelocity)];
    return invalid;
  }
  const Eigen::Matrix<double, 2, 6> bk =
      ProjectionBlock(ground_down_m - state_.position_ned_m.z(), current.lever_ne_m);
  Eigen::Matrix<double, 2, 15> h2 = Eigen::Matrix<double, 2, 15>::Zero();
  h2.block<2, 3>(0, kErrP) = bk.leftCols<3>();
  h2.block<2, 3>(0, kErrTheta) = bk.rightCols<3>();
  const Eigen::Matrix<double, 2, 6> hc =
      -ProjectionBlock(ground_down_m - clone_position_.z(), anchor.lever_ne_m);
  const Eigen::Vector2d y2 = shift_ne_m - PredictedShift(anchor, current, ground_down_m);
  const Eigen::Matrix<double, 2, 3> no_bias = Eigen::Matrix<double, 2, 3>::Zero();
  if (dof == 2) return Update(UpdateKind::kVelocity, y2, h2, no_bias, hc, covariance_m2);
  const Eigen::Vector2d u = direction_ne->normalized();
  Eigen::VectorXd y(1);
  y(0) = u.dot(y2);
  Eigen::MatrixXd rm(1, 1);
  rm(0, 0) = variance_m2;
  return Update(UpdateKind::kVelocity,
                y,
                u.transpose() * h2,
                u.transpose() * no_bias,
                u.transpose() * hc,
                rm);
}

UpdateResult ErrorStateEkf::UpdateShift2(const Eigen::Vector2d& shift_ne_m,
                                         const Eigen::Matrix2d& covariance_m2,
                                         const ProjectionPose& anchor,
                                         const ProjectionPose& current,
                                         double ground_down_m) {
  return UpdateShift(shift_ne_m, covariance_m2, nullptr, 0.0, anchor, current, ground_down_m);
}

UpdateResult ErrorStateEkf::UpdateShift1(const Eigen::Vector2d& direction_ne,
                                         double shift_m,
                                         double variance_m2,
                                         const ProjectionPose& anchor,
                                         const ProjectionPose& current,
                                         double ground_down_m) {
  const Eigen::Vector2d u = direction_ne.normalized();
  return UpdateShift(
      u * shift_m, Eigen::Matrix2d::Zero(), &u, variance_m2, anchor, current, ground_down_m);
}

Vector15d ErrorState(const NominalState& estimate, const NominalState& truth) {
  Vector15d dx;
  dx.segment<3>(kErrP) = truth.position_ned_m - estimate.position_ned_m;
  dx.segment<3>(kErrV) = truth.velocity_ned_mps - estimate.velocity_ned_mps;
  const Eigen::AngleAxisd aa(truth.ned_from_body * estimate.ned_from_body.conjugate());
  Eigen::Vector3d theta = aa.angle() * aa.axis();
  if (aa.angle() > kPi) theta = (aa.angle() - 2.0 * kPi) * aa.axis();
  dx.segment<3>(kErrTheta) = theta;
  dx.segment<3>(kErrBa) = truth.accel_bias_mps2 - estimate.accel_bias_mps2;
  dx.segment<3>(kErrBg) = truth.gyro_bias_radps - estimate.gyro_bias_radps;
  return dx;
}

}  // namespace survey::nav
