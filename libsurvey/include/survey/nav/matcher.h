// The onboard matcher (seed paper section 4, Table 1): associates a frame's
// ground features (ground_features.h) with the map database and turns an
// unambiguous association into a position (and heading) fix for the filter.
//
// Units and frames: everything is in the navigation NED frame of the
// `geo::LocalNed` given to the constructor, horizontal (north, east) metres;
// azimuths are degrees clockwise from that frame's north. Store records
// (lon/lat/height_m, azimuths from true north at the record) are converted
// once, when the region is loaded: positions through LocalNed, azimuths by
// the direction of true north there in NED (meridian convergence, < 0.1 deg
// within 10 km of the origin). One physical feature seen in several surveys
// (one lineage) is kept once: its record of the newest survey.
//
// Gates of a candidate (a map intersection for a frame intersection), eq. 5-6:
//   equal n_b;
//   branch azimuths: the MEAN absolute difference over the branches (eq. 5's
//     sum divided by n_b, at the best cyclic alignment of the sorted
//     azimuths) < max_angle_deg (the paper's 2 deg), OR, with
//     adaptive_angle_gate, the differences are within the 99% chi-square
//     bound of their own uncertainty:
//       d_i = map_i - frame_i = h + e_i (i = 1..n_b), h the filter's heading
//       error (1-sigma s_h, the `heading_sigma_deg` given to Match, common
//       to all branches), e_i the two extractions' errors, independent,
//       variance s^2 = s_b(g_frame)^2 + s_b(g_map)^2 with
//         s_b(g) = sqrt(2) centreline_sigma_px g / branch_window_m  (rad):
//       a branch's line is fitted over branch_window_m of centreline
//       (features::NetworkOptions, azimuth_to_m - azimuth_from_m), each end
//       of it located to centreline_sigma_px pixels of its imagery at GSD g
//       (frame: GroundFeatures::gsd_m; map: the record's survey's gsd_m, or
//       store_gsd_m). With C = s^2 I + s_h^2 1 1^T (Sherman-Morrison),
//         q = d^T C^-1 d = (sum d_i^2 - s_h^2 (sum d_i)^2 / (s^2 + n_b s_h^2)) / s^2
//       must be <= chi2_{n_b}(0.99) (6.63 for 1, 11.3 for 3, 13.3 for 4).
//       The paper's 2 deg stays the floor: a gate never narrower than it.
//       (Joplin, 0.25 m frames against a 0.45 m store, 1 px, 15 m, s_h 2 deg:
//       s_b 1.35 and 2.43 deg; a T passes with per-branch differences of
//       about 5 deg.) Pattern hypotheses may rotate by max_rotation_deg or
//       search_sigma s_h, whichever is larger;
//   distance dL = |map - frame| < max_distance_m AND inside the k-sigma
//     (search_sigma) ellipse of P + detection_sigma_m^2 I, P the filter's
//     horizontal position covariance. (A filter that starts with a larger
//     error than max_distance_m raises it: the pattern and ambiguity rules
//     then keep false matches out, see the ambiguity test.)
//
// Threads, chosen by what the frame holds (Table 1):
//   kPattern             two or more intersections. Hypotheses from every
//                        two candidate pairs whose side lengths agree within
//                        pattern_distance_m and whose rotation is within
//                        max_rotation_deg (the heading error the matcher
//                        allows); each collects the frame intersections whose
//                        candidate lies within pattern_distance_m of the
//                        transformed position (refitted twice). An
//                        association of >= 2 pairs is kept if its polygon
//                        (vertices in angular order about their centroid)
//                        agrees with its candidates' polygon: every side
//                        within pattern_distance_m (eq. 8) and every signed
//                        vertex angle within pattern_angle_deg plus the
//                        angle pattern_distance_m subtends on the shorter
//                        adjacent side (eq. 7); signed angles reject a
//                        mirrored pattern, per-vertex comparison a permuted
//                        one. With consensus_candidates, when this gives
//                        neither a fix nor an ambiguity, the same search
//                        runs again over loose candidates too (a map
//                        intersection in the position gate whose n_b is
//                        equal or one apart and whose mean absolute branch
//                        difference, over the fewer branches at the best
//                        subset of the other's, is < consensus_angle_deg:
//                        extraction repeats positions between years better
//                        than branch counts and azimuths), and the best
//                        association must then hold consensus_min_pairs
//                        (>= 3) pairs; the polygon tests and the ambiguity
//                        rule below are the same (rivals of two pairs
//                        count; a subset of the best's pairs, the same
//                        match fitted to fewer points, is no rival). Such
//                        a fix measures no heading: the two years' 1-3 m
//                        offsets turn a rotation fitted over a few tens of
//                        metres by degrees (on Joplin it made the heading
//                        1.4 deg wrong at a sigma of 0.27). If no
//                        association holds, each intersection is tried as
//                        in kIntersectionSpline.
//   kIntersectionSpline  one intersection (with one_intersection_max_gate_m
//                        > 0, only while the gate radius is at most it):
//                        each candidate gives a transform
//                        (translation of the intersection, rotation = the
//                        mean signed branch azimuth difference); it is
//                        confirmed when the roads leaving the intersection
//                        (>= min_confirm_length_m, at least two of them, or
//                        the one there is) lie on map roads: RMS distance to
//                        the nearest map centreline <= spline_tolerance_m.
//                        The fix is the translation alone: the branch
//                        azimuths were 1-1.3 deg off on the synthetic town,
//                        which over a 150 m lever moved fixes 5-12 m; the
//                        filter's heading error enters through
//                        PositionFix::heading_lever_ne_m instead, and the
//                        azimuths' heading is a separate measurement.
//   kSpline              roads only (or no intersection matched): curvature
//                        matching. Each frame road >= min_spline_length_m is
//                        cut to its section of largest turning over
//                        spline_section_m; sections are tried by decreasing
//                        turning (high curvature first; the first 8). A
//                        section is aligned to the map centrelines by
//                        point-to-line ICP
//                        (translation) from a grid of starts over the gate
//                        disc (every 1.5 spline_tolerance_m, at most 13 x 13); converged solutions
//                        with RMS <= spline_ tolerance_m are clustered. The information matrix A =
//                        sum n n^T of the matched normals decides the dof: lambda_min / lambda_max
//                        < straight_ratio is a straight section, a 1-dof fix along the road normal
//                        (PositionFix::dof = 1, constrained_direction_ne =
//                        the normal), else a 2-dof fix. A section's unique
//                        solution counts only when spline_min_sections
//                        sections (of different roads) agree on it: within
//                        pattern_distance_m, along a straight section's
//                        normal only (a fit that settled near the
//                        prediction on the wrong road does not repeat on a
//                        second road; two straight sections agree only when
//                        parallel within 30 deg). Then the first curved
//                        section so supported gives the fix; else two
//                        straight sections crossing at more than 30 deg
//                        give a 2-dof fix, the translation meeting both
//                        across-road offsets (information = sum of
//                        n n^T / variance of the two), when no other fitted
//                        section disagrees with it and the fitted sections
//                        number spline_min_sections (the pair of least
//                        covariance trace); else the supported straight one
//                        of least variance (1 dof).
//
// Ambiguity rule (the paper: "If multiple possible matches cannot be
// discriminated, none of them will be used"): kAmbiguous, no fix, when
//   kPattern: another kept association with at least half as many pairs as
//     the best one (best = most pairs, then lowest RMS residual) puts the
//     camera ground point more than pattern_distance_m away from the best
//     one's (a grid shifted by one block within the gates keeps half the
//     pairs; two coincidences beside a pattern of ten are no rival). And a
//     best association of two pairs is no evidence when the frame has more
//     than three intersections with candidates (two pairs fit any rigid
//     transform, a mirrored pattern two by two): kInconsistent;
//   kIntersectionSpline: more than one candidate is confirmed and their fixes
//     differ by more than pattern_distance_m;
//   kSpline: a section's solutions form more than one cluster (1-dof: more
//     than one across-track offset), e.g. parallel roads within the gate;
//     a section no second one agrees with: kInconsistent.
// When intersections are ambiguous the spline thread is not tried.
//
// The transform map_from_frame (x -> R x + t) between matched point sets comes
// from Eigen::umeyama (rigid, no scaling); for one intersection R comes from
// the branch azimuths instead. The fix: position = map_from_frame(camera
// ground point of the frame, GroundFeatures::camera_ground_ne_m), heading
// correction = the rotation angle of R (true heading = predicted + it).
//
// Fix covariance model (2 dof): per-point sigma s^2 = max(detection_sigma_m^2,
// sum |residual|^2 / (2N - 3)) (N >= 3; detection_sigma_m^2 for N <= 2),
// grown for few points by g = 1 + 2 / N; then
//   covariance = g s^2 (I / N + rho rho^T / S),  heading sigma^2 = g s^2 / S,
// rho = the perpendicular of (camera ground point - centroid of the frame
// points), S = sum |frame point - centroid|^2: the translation's uncertainty
// plus the lever arm of the rotation's. One intersection: covariance
// g s^2 I with g = 3, the lever to the camera ground point in
// heading_lever_ne_m, heading sigma = max(2 deg, std of the per-branch
// differences) / sqrt(n_b). Splines: s^2 = max(detection_sigma_m^2, RMS^2),
// covariance = g s^2 (A n_indep / N)^-1 with n_indep = section length / 10 m
// (the centreline's points are correlated over about that); 1 dof: variance
// = g s^2 / n_indep along the normal; no heading.
//
// The map: the matcher reads the store through region queries
// (store::Store::QueryEllipse for intersections, QueryRoadsBox for roads, one
// of each per refresh) around the predicted position. The region needed is
// the circle about the predicted position holding every frame feature plus
// the gate radius; the cached region is that circle grown by cache_margin_m,
// and it is refreshed only when a needed circle leaves it.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "survey/geo/camera.h"
#include "survey/nav/ground_features.h"
#include "survey/store/store.h"

namespace survey::nav {

struct MatcherOptions {
  double max_angle_deg = 2.0;  // mean branch azimuth difference gate (paper: 2 deg)
  // The gate from the descriptor's uncertainty (header), beside max_angle_deg.
  bool adaptive_angle_gate = false;
  double centreline_sigma_px = 1.0;  // a branch line's end, lateral 1-sigma, pixels, (0, 10]
  double branch_window_m = 15.0;     // arc of a branch's line fit, (0, 200]
  double store_gsd_m = 0.0;          // 0: the store's survey gsd_m; else [0.01, 100]
  double max_distance_m = 8.0;       // position gate (paper: 8 m), also <= k sigma
  double search_sigma = 3.0;         // k of the k-sigma search ellipse
  store::SurveyId survey = store::kAllSurveys;
  // Additions (see the header comment for their roles).
  double detection_sigma_m = 1.0;   // a detected feature's position noise, (0, 20]
  double pattern_distance_m = 3.0;  // side / residual tolerance, (0, 50]
  double pattern_angle_deg = 5.0;   // polygon vertex angle tolerance, (0, 45]
  double max_rotation_deg = 5.0;    // heading error a hypothesis may carry, [0, 45]
  double spline_tolerance_m = 2.0;  // RMS centreline distance of a road match, (0, 20]
  double min_spline_length_m = 40.0;
  double spline_section_m = 80.0;      // section length of curvature matching
  double straight_ratio = 0.02;        // lambda_min / lambda_max below: straight
  double min_confirm_length_m = 15.0;  // roads confirming one intersection
  double cache_margin_m = 200.0;       // cached region beyond the needed one, >= 0
  int spline_min_sections = 2;         // road sections that must agree on a spline fix, [1, 8]
  // Pattern thread: when the descriptor gates give no pattern, candidates
  // in the position gate whose n_b differs by at most one and whose mean
  // branch difference is below consensus_angle_deg form associations too;
  // a fix needs consensus_min_pairs of them under one rigid transform
  // (header).
  bool consensus_candidates = false;
  double consensus_angle_deg = 15.0;  // (0, 180]
  int consensus_min_pairs = 3;        // [3, 16]
  // kIntersectionSpline only while the position gate's radius is at most
  // this (0: always): one intersection and its roads cannot tell a map
  // intersection from its neighbours in a wide gate (header).
  double one_intersection_max_gate_m = 0.0;
  void Check() const;  // throws OptionError naming the option
};

enum class MatchThread { kNone, kPattern, kIntersectionSpline, kSpline };
enum class MatchStatus {
  kFix,           // an unambiguous association: `fix` is set
  kNoFeatures,    // nothing detected in the frame
  kNoCandidates,  // features, but nothing in the map within the gates
  kAmbiguous,     // more than one consistent association: rejected
  kInconsistent,  // candidates, but no pattern / shape agreement
};
const char* ToString(MatchThread thread);
const char* ToString(MatchStatus status);

// A measurement of the aircraft's horizontal position (and heading) in the
// navigation NED frame, from the rigid transform map_from_frame that takes
// the frame's features (seen through the predicted pose) onto their map
// matches: measured position = map_from_frame(predicted camera ground point).
struct PositionFix {
  // 2: both directions measured; 1: only the component along
  // `constrained_direction_ne` (unit) is (a straight road).
  int dof = 2;
  Eigen::Vector2d position_ne_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_ne_m2 = Eigen::Matrix2d::Identity();       // dof 2
  Eigen::Vector2d constrained_direction_ne = Eigen::Vector2d::UnitX();  // dof 1
  double variance_m2 = 1.0;                                             // dof 1
  bool has_heading = false;
  double heading_correction_deg = 0.0;  // true heading = predicted + this
  double heading_sigma_deg = 0.0;
  // A fix that did not estimate the rotation (one intersection: its
  // translation alone) moves with the filter's heading error: by
  // dtheta_d J lever (filter.h), lever = the matched frame feature minus the
  // camera ground point. Zero when the rotation was estimated and applied.
  Eigen::Vector2d heading_lever_ne_m = Eigen::Vector2d::Zero();
};

struct MatchedPair {
  Eigen::Vector2d frame_ne_m;  // as detected (predicted pose)
  Eigen::Vector2d map_ne_m;    // its database match
  int64_t map_id = 0;          // store IntersectionId (0 for spline points)
};

struct MatchResult {
  MatchStatus status = MatchStatus::kNoFeatures;
  MatchThread thread = MatchThread::kNone;
  int detected = 0;  // features the frame offered (intersections + roads)
  int matched = 0;   // features in the accepted association
  PositionFix fix;   // status == kFix only
  std::vector<MatchedPair> pairs;
  std::string reason;     // why not kFix, for the log
  double query_ms = 0.0;  // time in region queries this call (0 on a cache hit)
  double match_ms = 0.0;  // the rest of the call
};

// Not thread-safe (the region cache); one per navigator.
class Matcher {
 public:
  // `store` must outlive the matcher; `frame` converts the store's lon/lat to
  // the navigation NED frame. Throws OptionError for bad options.
  Matcher(const store::Store& store, const geo::LocalNed& frame, const MatcherOptions& options);
  ~Matcher();

  // Matches `features` against the map around the predicted position with
  // the filter's horizontal position covariance (north/east, m^2) and its
  // heading 1-sigma (degrees, >= 0; used by the adaptive angle gate and the
  // rotation a pattern may carry).
  MatchResult Match(const GroundFeatures& features,
                    const Eigen::Vector2d& predicted_position_ne_m,
                    const Eigen::Matrix2d& position_covariance_ne_m2,
                    double heading_sigma_deg = 0.0);

  // Region refreshes run so far (the cache's misses; each is one
  // QueryEllipse and one QueryRoadsBox), for the report.
  int64_t region_queries() const;
  // Map intersections and roads held by the cache now.
  int cached_intersections() const;
  int cached_roads() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace survey::nav
