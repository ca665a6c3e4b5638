// The navigation filter: an error-state extended Kalman filter (ESKF) over a
// strapdown inertial mechanisation, aided by barometric height, absolute
// position (and heading) fixes from the matcher (matcher.h) and relative
// ground-velocity measurements from frame-to-frame registration of the
// tracked road features (navigator.h). The model is OpenVINS' StateHelper and
// Sola's "Quaternion kinematics for the error-state Kalman filter" (2017).
// Every equation of the filter is written here, once; the source implements
// them without restating them.
//
// Frames (geo/camera.h): the navigation frame n is a local NED frame, FLAT
// and NON-ROTATING (the earth rate and transport rate are ignored, gravity is
// the constant vector g = (0, 0, gravity_mps2)), the convention of the flight
// simulator's truth and IMU (flight/trajectory.h); body b is FRD. R denotes
// the rotation ned_from_body.
//
// NOMINAL STATE x = (p, v, q, b_a, b_g):
//   p   position of the body origin in n, metres
//   v   velocity in n, m/s
//   q   attitude, Hamilton unit quaternion ned_from_body (R = R(q))
//   b_a accelerometer bias, body, m/s^2
//   b_g gyro bias, body, rad/s
//
// IMU MODEL (continuous time; densities as Kalibr and OpenVINS give them):
//   a_m = R^T (a - g) + b_a + n_a      specific force, n_a ~ sigma_a  [m/s^2/sqrt(Hz)]
//   w_m = w + b_g + n_g                angular rate,   n_g ~ sigma_g  [rad/s/sqrt(Hz)]
//   d(b_a)/dt = n_ba,  n_ba ~ sigma_ba [m/s^3/sqrt(Hz)]
//   d(b_g)/dt = n_bg,  n_bg ~ sigma_bg [rad/s^2/sqrt(Hz)]
// A discrete sample at rate f carries white noise of sigma = density *
// sqrt(f) (FACTS "Navigation"); the simulator draws it so.
//
// NOMINAL KINEMATICS (integrated from sample k at t_k to sample k+1, dt =
// t_{k+1} - t_k, with the mean of the two samples, bias-corrected:
// w = (w_m,k + w_m,k+1)/2 - b_g, a = (a_m,k + a_m,k+1)/2 - b_a):
//   R_{k+1} = R_k Exp(w dt)
//   v_{k+1} = v_k + (R_mid a + g) dt,         R_mid = R_k Exp(w dt / 2)
//   p_{k+1} = p_k + v_k dt + (R_mid a + g) dt^2 / 2
//   b_a, b_g constant.
//
// ERROR STATE dx (15): (dp, dv, dtheta, db_a, db_g), with the attitude error
// GLOBAL (in n, on the left):
//   p_true = p + dp,  v_true = v + dv,  R_true = Exp(dtheta) R,
//   b_a,true = b_a + db_a,  b_g,true = b_g + db_g.
// Indices: dp 0-2, dv 3-5, dtheta 6-8, db_a 9-11, db_g 12-14.
//
// ERROR DYNAMICS  d(dx)/dt = F dx + G n,  n = (n_a, n_g, n_ba, n_bg) (12):
//   d(dp)/dt     = dv
//   d(dv)/dt     = -[R (a_m - b_a)]x dtheta - R db_a - R n_a
//   d(dtheta)/dt = -R db_g - R n_g
//   d(db_a)/dt   = n_ba
//   d(db_g)/dt   = n_bg
// so F has the blocks F(p,v) = I, F(v,theta) = -[R a]x, F(v,ba) = -R,
// F(theta,bg) = -R, and G the blocks G(v,n_a) = -R, G(theta,n_g) = -R,
// G(ba,n_ba) = I, G(bg,n_bg) = I; Qc = diag(sigma_a^2 I, sigma_g^2 I,
// sigma_ba^2 I, sigma_bg^2 I).
//
// DISCRETISATION over dt (one IMU interval, F and G at the interval's mean
// R and a):
//   Phi = I + F dt + F^2 dt^2 / 2          (F^3 = 0 except through the
//                                           theta-bg chain, negligible at IMU
//                                           rates)
//   Qd  = Phi G Qc G^T Phi^T dt            (sigma_a^2 dt = (sigma_a sqrt(f))^2 dt^2:
//                                           the discrete sample noise)
//   P   <- Phi P Phi^T + Qd,   then P <- (P + P^T) / 2.
//
// MEASUREMENT UPDATE (every update below is this, with its z, h, H, Rm):
//   y = z - h(x)                 innovation (angles wrapped to (-pi, pi])
//   S = H P H^T + Rm
//   NIS = y^T S^-1 y;  if NIS > gate(dof): REJECTED, nothing changes
//   K = P H^T S^-1,  dx = K y
//   P <- (I - K H) P (I - K H)^T + K Rm K^T   (Joseph form), then symmetrised
//   injection: p += dp, v += dv, q <- Exp(dtheta) q, b_a += db_a, b_g += db_g;
//   the reset Jacobian of the attitude error (I + [dtheta/2]x) is taken as
//   I, as OpenVINS does (first order).
// Gates (chi-square 99%): 1 dof 6.635, 2 dof 9.210, 3 dof 11.345
// (FilterOptions::gate_probability 0.99; 0.95 gives 3.841, 5.991, 7.815).
//
// THE UPDATES
//   Height (baro, 1 dof): z = down coordinate measured, h = p_d,
//     H = [0 0 1 | 0 | 0 | 0 | 0]. In turns the tilt couples into v_d
//     (the specific force has a horizontal part), so the baro also informs
//     the tilt and, through it, the horizontal position: the unaided
//     solution's track steps by up to 5 m at each 1 Hz baro update (the
//     zig-zag of track.png, not a plotting error). That information is real
//     (restricting the gain to p_d, v_d, b_a,z let the unaided drift reach
//     15 km instead of 444 m on the town flight), but the baro's offset is
//     not in the state and is fused as white noise, so part of it is
//     over-trusted.
//   Position fix (matcher, dof 2): the fix is the map position of the
//     predicted camera ground point, so a tilt error shifts it like the
//     features it came from: with h_agl = ground_down - p_d (camera height
//     above the ground plane, nadir camera at the body origin),
//     a ground point seen through the true attitude Exp(dtheta) R is seen
//     h_agl (dtheta_e, -dtheta_n) away from where the predicted attitude puts
//     it, so the fix is z = p_true,ne + h_agl (dtheta_e, -dtheta_n) + noise:
//       h = p_ne,  H = [I2 0 | 0 | h_agl [[0 1 0], [-1 0 0]] | 0 | 0],
//       Rm = the fix's covariance.
//     Off the nadir (the fix's features at the lever N = their centroid
//     minus the camera's nadir point, `tilt_lever_ne_m`; in a banked turn
//     N reaches h_agl tan(bank)) a ray's ground point moves, to first order,
//     by h + N^2/h along N for a tilt about the axis across it, so the tilt
//     columns are
//       [[-N_n N_e/h, h + N_n^2/h], [-h - N_e^2/h, N_n N_e/h]]   (h = h_agl;
//     the nadir form above for N = 0).
//     A fix without a rotation (one intersection, its translation alone;
//     PositionFix::heading_lever_ne_m = L, the feature minus the camera
//     ground point, both as projected) also moves with the heading error:
//     the frame was projected through the predicted heading, so the feature
//     sits at c + R(-dtheta_d) (G - c) and the fix c + G - g is
//     z = p_true + ... + dtheta_d J L, J = [[0 -1], [1 0]]: H gets the
//     column (-L_e, L_n)^T at dtheta_d (zero for L = 0).
//   Position fix, dof 1 (a straight road): z = u^T z_ne with u the unit
//     constrained direction, H = u^T H(dof 2), Rm = variance.
//   Heading (from a fix with has_heading): z = psi + correction, psi =
//     atan2(R_10, R_00) the yaw of R, and with c = R_00^2 + R_10^2
//       H(theta) = [-R_00 R_20 / c, -R_10 R_20 / c, 1], zero elsewhere.
//   Feature shift (relative, frame-to-frame registration against THE POSE
//     CLONE below, dof 2 or 1; the navigator's default): see there.
//   Ground velocity (relative, frame-to-frame registration, dof 2 or 1; the
//     navigator's alternative without the clone):
//     z = v_ne measured (displacement of the camera between two frames over
//     their interval). Both frames are projected through the predicted
//     heading, so the measured displacement is the true one rotated by minus
//     the heading error dtheta_d: z = v_ne - dtheta_d J v_ne, J = [[0 -1],
//     [1 0]] (tilt errors shift both frames alike and cancel). So h = v_ne,
//       H = [0 | I2 0 | 0 0 (v_e, -v_n)^T | 0 | 0]   (dof 1: u^T H).
//     Velocity errors stay bounded, so the position error between absolute
//     fixes grows like a random walk in time (linearly in its variance's
//     square root bound) instead of quadratically as unaided.
//
// THE FIX BIAS (UpdatePositionBiased; optional, 3 more error states kept
// beside the 15 above): the fixes of consecutive frames come from the same
// map features, so their errors are not independent. A fix's error is
// modelled as a correlated part b = (b_n, b_e, b_psi) (the map features'
// and their extraction's error, shared by the next fixes on the same
// features) plus a white part v:
//   z_ne  = p_ne + (tilt and heading terms above) + b_ne + v_ne,
//   z_psi = psi + (H above) + b_psi + v_psi,
// so H gets I at b_ne (u^T for dof 1) and 1 at b_psi, and Rm = Cov(v).
// Before a fix, b takes one Gauss-Markov step from the last fused fix's
// features to this fix's, A = diag(rho_ne, rho_ne, rho_psi) given by the
// caller (the navigator: the overlap of the two fixes' map features) and C
// the bias covariance this fix's features imply (stationary at C):
//   b <- A b,  P_bb <- A P_bb A + C - A C A,  P_xb <- P_xb A,
// (rho = 0: a new, independent bias of covariance C; rho = 1: the same
// bias). The bias is not propagated with the IMU (it changes only with the
// features seen). With it the filter takes from repeated fixes what they
// measure independently, their change from frame to frame (velocity and
// tilt), instead of counting their common error again at every frame.
// covariance() stays the 15 x 15 marginal; every update above also updates
// b through P_xb once a biased fix has been fused.
//
// THE POSE CLONE (CloneAnchorPose; stochastic cloning as OpenVINS does it):
// at an anchor frame A the position and attitude, and their errors
// c = (dp_A, dtheta_A) (6), are copied into the state: P_cc = P[s, s],
// P_xc = P[:, s], P_bc = P_xb[s, :]^T for s = (dp, dtheta); the clone is not
// propagated (P_xc <- Phi P_xc at each IMU step) and every update corrects
// it through P_xc (p_A += dp_A, q_A <- Exp(dtheta_A) q_A). The augmented
// order in an update is (x 15, b 3 when in use, c 6 when cloned).
// The relative update (UpdateShift2/1) at a later frame k: both frames were
// projected through the pose predicted before their updates (ProjectionPose
// j: p_j', q_j', lever L_j = the registered features' centroid minus the
// camera ground point), so a ground point G appears at
//   g_j = G + B_j e_j,   e_j = (p_true - p_j', Log(q_true q_j'^-1)) (6),
//   B(h, L) = [[-1, 0, L_n/h, L_n L_e/h, -h - L_n^2/h,  L_e],
//              [ 0,-1, L_e/h, h + L_e^2/h, -L_n L_e/h,   -L_n]]
// with h = h_agl of frame j (position: the features move against the
// position error; height: they scale by h_pred / h_true about the camera's
// ground point; tilt: the position fix's h_agl term, exact to first order
// for a ray L off the nadir, whose ground point moves by h + L^2/h along L
// for a tilt about the axis across it, so it holds in banked turns where
// L reaches h tan(bank); heading: they turn about the camera ground point,
// the fix's lever term). The registration measures the shift
// t = g_k - g_A, so with the corrections d_j = (p_j - p_j', Log(q_j q_j'^-1))
// the estimates (current state for k, clone for A) have made since the
// projection (e_j = dx_j + d_j):
//   z = t,  h = B_k d_k - B_A d_A  (PredictedShift),
//   H = [B_k at (dp, dtheta) | 0 | -B_A at c],  Rm = the registration's
//   covariance (dof 1: u^T, u^T Rm u).
// Fixes between A and k correct both the current pose and the clone through
// P_xc, so the update stays consistent across heading fixes (the ground
// velocity update above has to skip those pairs). Counted as kVelocity.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>

#include "survey/nav/matcher.h"

namespace survey::nav {

using Vector15d = Eigen::Matrix<double, 15, 1>;
using Matrix15d = Eigen::Matrix<double, 15, 15>;

// Indices of the error state.
inline constexpr int kErrP = 0;
inline constexpr int kErrV = 3;
inline constexpr int kErrTheta = 6;
inline constexpr int kErrBa = 9;
inline constexpr int kErrBg = 12;

// Continuous-time IMU noise densities (the model above). Defaults: EuRoC's
// ADIS16448 (industrial MEMS, FACTS "Navigation").
struct ImuNoise {
  double accel_noise_density = 2.0e-3;       // m/s^2/sqrt(Hz)
  double gyro_noise_density = 1.6968e-4;     // rad/s/sqrt(Hz)
  double accel_bias_random_walk = 3.0e-3;    // m/s^3/sqrt(Hz)
  double gyro_bias_random_walk = 1.9393e-5;  // rad/s^2/sqrt(Hz)
  void Check() const;                        // finite and >= 0; throws OptionError
};

// One IMU sample, body frame (FRD).
struct ImuSample {
  double time_s = 0.0;
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_radps = Eigen::Vector3d::Zero();
};

struct NominalState {
  double time_s = 0.0;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond ned_from_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
};

// The pose a frame was projected with (the prediction before the frame's
// updates), for the relative update.
struct ProjectionPose {
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond ned_from_body = Eigen::Quaterniond::Identity();
  // The centroid of the frame's registered features minus its camera ground
  // point (position_ned_m's north, east), metres.
  Eigen::Vector2d lever_ne_m = Eigen::Vector2d::Zero();
};

struct FilterOptions {
  ImuNoise imu;
  double gravity_mps2 = 9.80665;   // down; must match the IMU simulator's
  double gate_probability = 0.99;  // 0.95 or 0.99 (the chi-square table)
  double max_imu_gap_s = 0.5;      // a longer interval between samples throws
  void Check() const;              // throws OptionError naming the option
};

enum class UpdateKind { kHeight, kPosition, kHeading, kVelocity };
enum class UpdateStatus {
  kAccepted,  // fused
  kRejected,  // NIS above the gate: not fused
  kInvalid,   // a degenerate measurement (non-finite, covariance not positive)
};
const char* ToString(UpdateKind kind);
const char* ToString(UpdateStatus status);

struct UpdateResult {
  UpdateKind kind = UpdateKind::kPosition;
  UpdateStatus status = UpdateStatus::kInvalid;
  int dof = 0;
  double nis = 0.0;   // y^T S^-1 y (0 for kInvalid)
  double gate = 0.0;  // the chi-square threshold it was tested against
  bool accepted() const { return status == UpdateStatus::kAccepted; }
};

// Updates per kind and outcome, for the log and the summary.
struct UpdateCounts {
  std::array<int, 4> accepted{};  // by UpdateKind
  std::array<int, 4> rejected{};
  std::array<int, 4> invalid{};
};

// The chi-square quantile for `dof` in 1-3 at probability 0.95 or 0.99 (the
// table above); throws CheckError otherwise.
double ChiSquareGate(int dof, double probability);

// The split of one fix's error for UpdatePositionBiased (the FIX BIAS
// above), from the caller's model of how fixes share their features.
struct FixBiasStep {
  double correlation_ne = 0.0;       // rho_ne in [0, 1]
  double correlation_heading = 0.0;  // rho_psi in [0, 1]
  // C: covariance of the correlated part of this fix (north/east m^2, and
  // heading rad^2).
  Eigen::Matrix2d bias_covariance_ne_m2 = Eigen::Matrix2d::Zero();
  double bias_variance_heading_rad2 = 0.0;
  // Cov(v): the white part (dof 1 fixes use u^T white_covariance u).
  Eigen::Matrix2d white_covariance_ne_m2 = Eigen::Matrix2d::Identity();
  double white_variance_heading_rad2 = 0.0;
};

// Not thread-safe; cheap to copy (the navigator runs an unaided copy beside
// the aided one).
class ErrorStateEkf {
 public:
  // `initial` at its time_s, `initial_covariance` of the error state (must be
  // symmetric positive semi-definite). Throws OptionError for bad options.
  ErrorStateEkf(const FilterOptions& options,
                const NominalState& initial,
                const Matrix15d& initial_covariance);

  // Strapdown propagation of the nominal state and the covariance to
  // sample.time_s, with the previous sample (the first call only records the
  // sample when it is at the state's time; otherwise the interval uses this
  // sample alone). Throws InputError for a sample not after the last one or
  // more than max_imu_gap_s after it.
  void Propagate(const ImuSample& sample);

  // Barometric height as a NED down coordinate with its 1-sigma.
  UpdateResult UpdateHeight(double down_m, double sigma_m);

  // An absolute fix (dof 2 or 1) of the matcher; `ground_down_m` is the
  // ground plane the frame was projected on (for the tilt term of H). With
  // fix.has_heading and the position accepted, the heading is fused after it
  // (its own gate); `heading` receives that result (kInvalid when none).
  // `tilt_lever_ne_m`: the fix's features' centroid minus the camera's
  // nadir point, for the tilt term off the nadir (header; zero: at the nadir).
  UpdateResult UpdatePosition(const PositionFix& fix,
                              double ground_down_m,
                              UpdateResult* heading = nullptr,
                              const Eigen::Vector2d& tilt_lever_ne_m = Eigen::Vector2d::Zero());

  // The fix as UpdatePosition, with the fix bias model (header): `step`
  // moves the bias to this fix's features first (undone if the position is
  // rejected); the fix's own covariance and heading sigma are replaced by
  // step's white part. Throws CheckError for a step out of range.
  UpdateResult UpdatePositionBiased(
      const PositionFix& fix,
      double ground_down_m,
      const FixBiasStep& step,
      UpdateResult* heading = nullptr,
      const Eigen::Vector2d& tilt_lever_ne_m = Eigen::Vector2d::Zero());

  // Heading alone: true heading = predicted + correction_deg.
  UpdateResult UpdateHeading(double correction_deg, double sigma_deg);

  // Ground velocity from frame-to-frame registration, dof 2 (covariance) or
  // dof 1 (along unit `direction_ne`, `variance_m2ps2`).
  UpdateResult UpdateVelocity2(const Eigen::Vector2d& velocity_ne_mps,
                               const Eigen::Matrix2d& covariance_m2ps2);
  UpdateResult UpdateVelocity1(const Eigen::Vector2d& direction_ne,
                               double velocity_mps,
                               double variance_m2ps2);

  // The generic update of the header (y, H, Rm given); `dof` = rows of H.
  UpdateResult Update(UpdateKind kind,
                      const Eigen::VectorXd& innovation,
                      const Eigen::MatrixXd& h,
                      const Eigen::MatrixXd& measurement_covariance);

  // The generic update with a block of H on the fix bias too.
  UpdateResult Update(UpdateKind kind,
                      const Eigen::VectorXd& innovation,
                      const Eigen::MatrixXd& h,
                      const Eigen::MatrixXd& h_bias,
                      const Eigen::MatrixXd& measurement_covariance);

  // THE POSE CLONE (header): the current position and attitude, and their
  // errors, copied into the state as the anchor of the next relative update
  // (replaces a previous clone).
  void CloneAnchorPose();
  void DropAnchorClone();
  bool has_anchor_clone() const { return clone_active_; }
  // The feature shift t the header predicts from the current estimates, for
  // frames projected with `anchor` (the clone's frame) and `current`.
  Eigen::Vector2d PredictedShift(const ProjectionPose& anchor,
                                 const ProjectionPose& current,
                                 double ground_down_m) const;
  // The relative update of the header: the shift measured between the
  // clone's frame and the current one, dof 2 (covariance) or dof 1 (along
  // unit `direction_ne`); counted as UpdateKind::kVelocity. kInvalid without
  // a clone.
  UpdateResult UpdateShift2(const Eigen::Vector2d& shift_ne_m,
                            const Eigen::Matrix2d& covariance_m2,
                            const ProjectionPose& anchor,
                            const ProjectionPose& current,
                            double ground_down_m);
  UpdateResult UpdateShift1(const Eigen::Vector2d& direction_ne,
                            double shift_m,
                            double variance_m2,
                            const ProjectionPose& anchor,
                            const ProjectionPose& current,
                            double ground_down_m);
  // The clone's position and attitude (valid with has_anchor_clone()).
  const Eigen::Vector3d& clone_position_ned_m() const { return clone_position_; }
  const Eigen::Quaterniond& clone_ned_from_body() const { return clone_attitude_; }

  const NominalState& state() const { return state_; }
  const Matrix15d& covariance() const { return covariance_; }
  const UpdateCounts& counts() const { return counts_; }
  const FilterOptions& options() const { return options_; }
  // Yaw of the attitude, radians in (-pi, pi].
  double HeadingRad() const;
  // The fix bias (n, e in m, heading in rad), its covariance and its
  // cross-covariance with the 15 error states; zero until a biased fix.
  const Eigen::Vector3d& fix_bias() const { return fix_bias_; }
  const Eigen::Matrix3d& fix_bias_covariance() const { return fix_bias_covariance_; }
  const Eigen::Matrix<double, 15, 3>& fix_bias_cross_covariance() const { return fix_bias_cross_; }

 private:
  // The generic update with blocks of H on the fix bias and on the clone.
  UpdateResult Update(UpdateKind kind,
                      const Eigen::VectorXd& innovation,
                      const Eigen::MatrixXd& h,
                      const Eigen::MatrixXd& h_bias,
                      const Eigen::MatrixXd& h_clone,
                      const Eigen::MatrixXd& measurement_covariance);
  UpdateResult UpdateShift(const Eigen::Vector2d& shift_ne_m,
                           const Eigen::Matrix2d& covariance_m2,
                           const Eigen::Vector2d* direction_ne,
                           double variance_m2,
                           const ProjectionPose& anchor,
                           const ProjectionPose& current,
                           double ground_down_m);
  // The position fix (dof 2 or 1) with H on the fix bias `h_bias2` (rows
  // n, e), the measured position less `offset_ne_m`, Rm = covariance_ne_m2
  // (dof 2) or variance_m2 (dof 1).
  UpdateResult FusePosition(const PositionFix& fix,
                            double ground_down_m,
                            const Eigen::Matrix<double, 2, 3>& h_bias2,
                            const Eigen::Vector2d& offset_ne_m,
                            const Eigen::Matrix2d& covariance_ne_m2,
                            double variance_m2,
                            const Eigen::Vector2d& tilt_lever_ne_m);

  FilterOptions options_;
  NominalState state_;
  Matrix15d covariance_;
  UpdateCounts counts_;
  bool fix_bias_active_ = false;
  Eigen::Vector3d fix_bias_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d fix_bias_covariance_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 15, 3> fix_bias_cross_ = Eigen::Matrix<double, 15, 3>::Zero();
  // The pose clone (6 error states: dp, dtheta of the anchor), its
  // covariance, its cross-covariance with the 15 and with the fix bias.
  bool clone_active_ = false;
  Eigen::Vector3d clone_position_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond clone_attitude_ = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 6> clone_covariance_ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 15, 6> clone_cross_ = Eigen::Matrix<double, 15, 6>::Zero();
  Eigen::Matrix<double, 3, 6> clone_bias_cross_ = Eigen::Matrix<double, 3, 6>::Zero();
  bool have_last_sample_ = false;
  ImuSample last_sample_;
};

// Error of `estimate` against `truth` in the error-state convention above
// (truth = estimate + dx), e.g. for the NEES dx^T P^-1 dx.
Vector15d ErrorState(const NominalState& estimate, const NominalState& truth);

}  // namespace survey::nav
