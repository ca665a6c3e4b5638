// The misregistration between two surveys' intersections: the one robust
// estimator that lineage matching (lineage.h) and survey diff (diff/diff.h)
// share.
//
// Points are in metres in one east/north tangent plane. The transform maps a
// point p of the newer survey onto the reference survey:
//   A(p) = c + t + s R(theta) (p - c)
// with c the centroid of the newer survey's points, t the offset at c,
// theta the rotation (radians counter-clockwise in the plane, so an azimuth,
// clockwise from north, changes by -theta) and s the scale.
//  1. Translation (a trimmed location M-estimator): pairs are the nearest
//     reference of equal branch count within search_radius_m of p + t
//     (t = 0 first); t becomes their component-wise median, then the mean of
//     the pairs within inlier_m of that median, iterated `iterations` times.
//     Fewer than min_pairs pairs in any iteration: t = 0, pairs = 0.
//  2. With estimate_rotation (and estimate_scale), starting from step 1:
//     pairs are the nearest equal-branch-count references of A(p) within
//     inlier_m; the rigid (similarity) transform of the pairs is fitted in
//     least squares (Umeyama), `iterations` times; a fit from fewer than
//     min_pairs pairs (or with |theta| > max_rotation_deg) is not taken.
// Uncertainty: sigma^2 = sum |residual|^2 / (2n - dof) over the n inlier
// pairs (dof 2, 3 or 4); t's standard deviation per axis is sigma / sqrt(n),
// theta's sigma / sqrt(sum |p_i - c|^2).
//
// From road centrelines (EstimateMisregistrationFromCentrelines), for scenes
// with too few intersections (a hillside suburb of winding streets):
//  1. Coarse: a truncated oriented chamfer score of the newer survey's
//     centreline samples (every sample_step_m) against distance transforms of
//     the reference centrelines (grid_m cells, one per direction band of
//     22.5 deg, each holding the segments within 30 deg of it), over every
//     translation within search_radius_m on a grid_m lattice; the best one
//     (ties: the smallest shift).
//  2. Fine: point-to-line ICP from there: each sample's nearest reference
//     centreline point within inlier_m in a direction within direction_deg
//     gives a residual along that centreline's normal; translation (and with
//     estimate_rotation the rotation about c) by iteratively reweighted
//     least squares (Huber, k = huber_m), `icp_iterations` times.
// Uncertainty: sigma^2 = sum w r^2 / (n - dof) over the n matched samples,
// covariance sigma^2 (J^T W J)^-1, samples taken as independent (the step
// of 5 m keeps them roughly so; closer samples would understate it).
// offset_sigma_m is the larger axis of the translation's covariance;
// pairs counts the matched samples. The translation along a direction no
// centreline crosses is unobservable: when the smaller eigenvalue of the
// translation's information is under 1/25 of the larger (every road runs
// one way), the result is the identity with pairs = 0 and `note` says why.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace survey::ingest {

struct AlignmentPoint {
  cv::Point2d en_m;  // east, north in the common tangent plane
  int n_branches = 0;
};

// A centreline (road) in the same plane, vertices in order.
using AlignmentLine = std::vector<cv::Point2d>;

struct MisregistrationOptions {
  double search_radius_m = 20.0;
  double inlier_m = 3.0;
  int iterations = 5;
  int min_pairs = 5;
  bool estimate_rotation = false;
  bool estimate_scale = false;  // only with estimate_rotation
  double max_rotation_deg = 5.0;
  // Centrelines only.
  double sample_step_m = 5.0;
  double grid_m = 1.0;
  double direction_deg = 30.0;
  double huber_m = 1.0;
  int icp_iterations = 15;
  int min_samples = 20;
  void Check() const;  // throws OptionError
};

struct Misregistration {
  cv::Point2d centre_m{0, 0};   // c
  cv::Point2d offset_m{0, 0};   // t
  double rotation_rad = 0.0;    // theta
  double scale = 1.0;           // s
  int pairs = 0;                // inlier pairs behind the estimate (0: none, identity)
  double sigma_m = 0.0;         // residual standard deviation per axis
  double offset_sigma_m = 0.0;  // per axis
  double rotation_sigma_rad = 0.0;
  double rms_m = 0.0;  // of the inlier residuals
  // "intersections", "centrelines" or "" (none: the identity).
  std::string method;
  std::string note;  // why there is no estimate, when there is none
  // The translation's covariance, m^2: east-east, east-north, north-north.
  double offset_cov_m2[3] = {0, 0, 0};

  double rotation_deg() const { return rotation_rad * 180.0 / CV_PI; }
  cv::Point2d Apply(const cv::Point2d& p) const;   // A(p)
  cv::Point2d Invert(const cv::Point2d& q) const;  // A^-1(q)
  // An azimuth of the newer survey (degrees clockwise from north) in the
  // reference's frame, in [0, 360).
  double ApplyAzimuthDeg(double azimuth_deg) const;
  // One line: "(E, N) m +- S, rotation R deg +- S, K inliers (method)",
  // method "none" for the identity.
  std::string Summary() const;
};

// Throws OptionError for bad options. Empty inputs give the identity.
Misregistration EstimateMisregistration(const std::vector<AlignmentPoint>& fresh,
                                        const std::vector<AlignmentPoint>& reference,
                                        const MisregistrationOptions& options);

// The same transform from centrelines (see above). Scale is not estimated
// (options.estimate_scale is ignored). Throws OptionError for bad options;
// empty inputs or too few matched samples give the identity.
Misregistration EstimateMisregistrationFromCentrelines(const std::vector<AlignmentLine>& fresh,
                                                       const std::vector<AlignmentLine>& reference,
                                                       const MisregistrationOptions& options);

}  // namespace survey::ingest
