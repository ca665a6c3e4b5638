// The onboard loop: IMU samples and camera frames in time order through the
// filter (filter.h), the frame feature extractor (frame_features.h) and the
// matcher (matcher.h).
//
// Per IMU sample: propagate; every baro_period_s the barometric height (as a
// NED down coordinate) is fused. The barometer's offset is not in the state:
// its 1-sigma (noise and offset together) is fused at a low rate, so the
// height is not over-trusted.
// Per frame (at the last IMU sample at or before it):
//   1. the camera pose predicted from the estimate (geo::CameraPoseFromBody);
//   2. FrameFeatureExtractor: the frame's road features on the ground plane;
//   3. relative update (with relative_updates), on disjoint pairs of frames
//      (an anchor A and the frame relative_baseline_frames later; then the
//      next frame is the new anchor). With relative_clone (default) the
//      filter clones the anchor's pose after A's updates and the
//      registration's shift t (started from the filter's PredictedShift) is
//      fused against the clone (filter.h, THE POSE CLONE), pairs across
//      heading fixes included. Without it: the features registered onto the
//      anchor's (RegisterGroundFeatures below) give the camera's true ground
//      displacement between the two frames
//        d = (p_k - p_A) - t,
//      p_k, p_A the predicted horizontal positions each frame was projected
//      with and t the shift taking the anchor's features onto this frame's
//      (both see the same ground, so their shift is the change of the
//      prediction's error, position jumps of fixes in between included).
//      Against the filter's own displacement D (its velocity integrated from
//      A to k) it measures the velocity error: the ground velocity
//        z = v_k + (d - D) / dt,  covariance Cov(t) / dt^2,
//      is fused (UpdateVelocity2, or UpdateVelocity1 along the constrained
//      direction when the features constrain only one, a straight road).
//      Pairs share no frame, as pairs that did would have correlated errors
//      (the shared frame's extraction noise enters both, opposite signs); a
//      pair across an accepted heading fix is skipped (rotated features; and
//      the fixes' tilt corrections shift one frame against the other by
//      h_agl times the step: fusing such pairs on the synthetic town, with
//      or without a first-order correction for the injected attitude steps,
//      raised the max error over the lake from 8.8 m to 15-17 m);
//   4. Matcher::Match with the predicted horizontal position and covariance;
//      a fix goes through UpdatePosition (gated; a rejected fix is logged
//      with its NIS and never fused), its covariance first inflated for the
//      fixes of the last seconds that saw the same map features
//      (fix_correlation_s), or with fix_bias through UpdatePositionBiased
//      (the fix bias model below); kSpline fixes only with spline_fixes
//      (logged as "spline_fix_off" otherwise).
// An unaided copy of the filter receives the same IMU and baro, nothing else,
// for the drift figures.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "survey/classify/model.h"
#include "survey/features/extract.h"
#include "survey/geo/camera.h"
#include "survey/nav/filter.h"
#include "survey/nav/frame_features.h"
#include "survey/nav/ground_features.h"
#include "survey/nav/matcher.h"
#include "survey/store/store.h"

namespace survey::nav {

// Frame-to-frame registration of two frames' ground features: translation
// only (the frames are 0.1-0.2 s apart), by a few iterations of nearest
// neighbours within `gate_m` (the last three within 3 point_sigma_m): intersections point to point,
// road centreline samples (every sample_spacing_m) point to the other frame's nearest centreline
// segment (along its normal only, so a straight road constrains only across itself).
struct RegistrationOptions {
  double gate_m = 4.0;            // nearest-neighbour gate
  double sample_spacing_m = 8.0;  // road samples (about independent errors)
  double point_sigma_m = 0.6;     // 1-sigma of one intersection or road sample
  int min_pairs = 3;              // intersections + road samples
  // A direction constrained to worse than this 1-sigma is left out (dof 1).
  double max_sigma_m = 1.0;
  // 1-sigma per axis common to all pairs, added in quadrature to the
  // covariance: measured against the truth on the synthetic town (tuning
  // data), the displacement error of registrations with 40-80 pairs was
  // 0.38 m RMS (2-D) where the pairs alone claimed about 0.1 m.
  double floor_sigma_m = 0.25;
  void Check() const;  // throws OptionError naming the option
};

struct Registration {
  bool ok = false;
  int dof = 0;                                              // 2, 1, or 0 when !ok
  Eigen::Vector2d shift_ne_m = Eigen::Vector2d::Zero();     // previous + shift = current
  Eigen::Matrix2d covariance_m2 = Eigen::Matrix2d::Zero();  // dof 2
  Eigen::Vector2d direction_ne = Eigen::Vector2d::UnitX();  // dof 1: the constrained one
  double variance_m2 = 0.0;                                 // dof 1, along direction_ne
  int pairs = 0;
  // The mean of the previous frame's points in the pairs (intersections and
  // road samples).
  Eigen::Vector2d centroid_ne_m = Eigen::Vector2d::Zero();
};

// `initial_shift_ne_m`: the shift the iterations start from (the filter's
// prediction).
Registration RegisterGroundFeatures(
    const GroundFeatures& previous,
    const GroundFeatures& current,
    const RegistrationOptions& options,
    const Eigen::Vector2d& initial_shift_ne_m = Eigen::Vector2d::Zero());

struct NavigatorOptions {
  FilterOptions filter;
  MatcherOptions matcher;
  features::ExtractOptions extract;
  FrameGridOptions grid;
  RegistrationOptions registration;
  bool relative_updates = true;
  // Frames from anchor to pair end, >= 1: 5 (1 s at 5 Hz) was the best of 2-20 on the first
  // town flight with relative_clone (README).
  int relative_baseline_frames = 5;
  // The relative update as the shift between the anchor's pose clone and the
  // current pose (filter.h, THE POSE CLONE), fused across heading fixes too;
  // false: the ground velocity against the integrated one (pairs across an
  // accepted heading fix skipped).
  bool relative_clone = true;
  bool absolute_updates = true;  // false: the matcher is not called
  // Fixes of the kSpline thread (roads only) are fused only with this: on
  // Joplin their curvature fit, started at the prediction, often settles near
  // it, so the fix follows the filter's own error (correlated with the state,
  // it passes the gate and makes the filter overconfident).
  bool spline_fixes = false;
  // Fixes of consecutive frames see the same map features with the same
  // extraction error (an intersection stays in view for 4-7 s, 20-35
  // frames), so they are not independent: a fix sharing a map feature with
  // k fixes fused within the last fix_correlation_s (roads-only fixes: any
  // roads-only fix) is fused with its covariance times (1 + w k), w =
  // fix_correlation_weight. With w = 1 the information of n repeats grows
  // like ln n, not n. fix_correlation_s 0 disables.
  double fix_correlation_s = 4.0;
  double fix_correlation_weight = 1.0;  // w, in [0, 10]
  // Instead of that inflation, the fix bias model (filter.h, THE FIX BIAS):
  // a fix's error is a bias shared with the fixes on the same map features
  // plus a white part. The bias of a fix on the map features S, after one
  // on T, has the correlation with the last one's that means of independent
  // per-feature errors plus a common shift (sigma_g) have:
  //   rho = (sigma_g^2 + sqrt(f_S f_T) o) / sqrt((sigma_g^2 + f_S)(sigma_g^2 + f_T)),
  //   o = |S and T| / sqrt(|S| |T|)   (two roads-only fixes: 1),
  // f = (1 - white fraction) of the fix's covariance (mean of its two
  // axes); C = sigma_g^2 I + (1 - white fraction) covariance, the white
  // part the rest; the heading's bias likewise with rho = o and no shift.
  bool fix_bias = false;
  double fix_white_fraction = 0.5;  // in (0, 1]; 0.5 measured best of 0.1-0.75 on the town (README)
  // sigma_g: the shift common to every map feature against the imagery
  // flown (the two surveys' misregistration), metres, >= 0.
  double fix_shift_sigma_m = 1.0;
  double baro_period_s = 1.0;
  double baro_sigma_m = 2.0;  // noise and offset together
  void Check() const;         // throws OptionError naming the option
};

// Wall time of one frame per module, milliseconds (Table 3).
struct ModuleTimes {
  double extraction_ms = 0.0;  // the core on the ground grid
  double projection_ms = 0.0;  // the grid warp with the predicted pose
  double matching_ms = 0.0;    // Matcher::Match, region queries included
  double query_ms = 0.0;       // of which region queries, when the matcher says
  double registration_ms = 0.0;
  double update_ms = 0.0;  // the filter updates of the frame
};

// The estimate and its 1-sigma at one time.
struct EstimateRow {
  NominalState state;
  Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Zero();  // N, E, D
  double heading_deg = 0.0;                                    // [0, 360)
  double heading_sigma_deg = 0.0;
  Vector15d sigma = Vector15d::Zero();  // 1-sigma of every error state (filter.h indices)
};

struct FrameLog {
  int index = 0;
  double time_s = 0.0;
  EstimateRow aided;    // after the frame's updates
  EstimateRow unaided;  // IMU and baro only
  int detected = 0;
  int matched = 0;
  MatchThread thread = MatchThread::kNone;
  MatchStatus match_status = MatchStatus::kNoFeatures;
  std::string reason;  // the matcher's reason, when no fix
  bool has_fix = false;
  PositionFix fix;      // as fused: the covariance inflated (fix_correlation_s)
  int fix_repeats = 0;  // k of fix_correlation_s
  std::vector<MatchedPair> pairs;
  UpdateResult fix_update;      // kInvalid when no fix
  UpdateResult heading_update;  // kInvalid when none
  UpdateResult velocity_update;
  Registration registration;
  // With registration.ok: the camera's ground displacement it measured, d
  // above, from the anchor frame at anchor_time_s to this one.
  Eigen::Vector2d displacement_ne_m = Eigen::Vector2d::Zero();
  double anchor_time_s = 0.0;
  Eigen::Vector2d predicted_ne_m = Eigen::Vector2d::Zero();  // before the updates
  ModuleTimes times;
  int region_queries = 0;  // the matcher's cache misses so far
  // "accepted", "no_features", "no_candidates", "ambiguous", "inconsistent",
  // "rejected_gate", "invalid": the fate of this frame's absolute update.
  std::string Outcome() const;
};

// Not thread-safe. `store` must outlive it.
class Navigator {
 public:
  // Throws OptionError for bad options, IncompatibleError for a model of
  // another band layout than the frames'.
  Navigator(const store::Store& store,
            const geo::LocalNed& frame,
            const classify::Model& model,
            const geo::PinholeCamera& camera,
            double ground_down_m,
            const NominalState& initial,
            const Matrix15d& initial_covariance,
            const NavigatorOptions& options);
  ~Navigator();

  // One IMU sample and the barometric NED down coordinate measured with it.
  // Throws InputError for time going back or a gap (filter.h).
  void AddImu(const ImuSample& sample, double baro_down_m);

  // One frame, at the current filter time (the caller feeds the IMU up to
  // the frame's time first).
  FrameLog AddFrame(int index, const raster::Image& frame);

  EstimateRow Aided() const;
  EstimateRow Unaided() const;
  const ErrorStateEkf& aided_filter() const;
  const ErrorStateEkf& unaided_filter() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace survey::nav
