// The onboard matcher (seed paper section 4, Table 1): associates a frame's
// ground features (ground_features.h) with the map database and turns an
// unambiguous association into a position (and heading) fix for the filter.
//
// Threads, chosen by what the frame holds (Table 1):
//   kPattern             two or more intersections: per-intersection
//                        candidates by descriptor (eq. 5-6: equal n_b,
//                        branch angle difference < max_angle_deg, distance
//                        < max_distance_m, also bounded by the covariance),
//                        then pattern consistency (eq. 7-8: the angles and
//                        side lengths of the polygon of frame intersections
//                        against the polygon of their candidates);
//   kIntersectionSpline  one intersection: its candidate confirmed by the
//                        roads leaving it;
//   kSpline              roads only: curvature matching, high-curvature
//                        sections first; a straight section constrains only
//                        the across-track direction (a 1-dof fix).
// More than one consistent association: kAmbiguous, no fix (the paper: "If
// multiple possible matches cannot be discriminated, none of them will be
// used"). The transform between matched point sets comes from Eigen::umeyama.
//
// The map: the matcher reads the store through region queries
// (store::Store::QueryEllipse / QueryRoadsBox on the filter's k-sigma
// position ellipse), keeps the queried region in memory and refreshes it only
// when the search region leaves it.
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
  double max_angle_deg = 2.0;   // branch azimuth gate (paper: 2 deg)
  double max_distance_m = 8.0;  // position gate (paper: 8 m), also <= k sigma
  double search_sigma = 3.0;    // k of the k-sigma search ellipse
  store::SurveyId survey = store::kAllSurveys;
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
  std::string reason;  // why not kFix, for the log
};

// Not thread-safe (the region cache); one per navigator.
class Matcher {
 public:
  // `store` must outlive the matcher; `frame` converts the store's lon/lat to
  // the navigation NED frame. Throws OptionError for bad options.
  Matcher(const store::Store& store, const geo::LocalNed& frame, const MatcherOptions& options);
  ~Matcher();

  // Matches `features` against the map around the predicted position with
  // the filter's horizontal position covariance (north/east, m^2).
  MatchResult Match(const GroundFeatures& features,
                    const Eigen::Vector2d& predicted_position_ne_m,
                    const Eigen::Matrix2d& position_covariance_ne_m2);

  // Region queries run so far (the cache's misses), for the report.
  int64_t region_queries() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace survey::nav
