// A camera frame's road features on the ground: the input of the matcher
// (matcher.h), produced by FrameFeatureExtractor (frame_features.h) from one
// run of the extraction core (features::NetworkExtractor) and the predicted
// camera pose.
//
// Frame: the navigator's local NED frame (geo::LocalNed); positions are
// (north, east) metres on the ground plane, azimuths degrees clockwise from
// true north in [0, 360), both as seen through the PREDICTED pose: a position
// error of the prediction shifts every feature by about the same vector, a
// heading error rotates them about the camera's ground point.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace survey::nav {

struct GroundIntersection {
  Eigen::Vector2d position_ne_m = Eigen::Vector2d::Zero();
  std::vector<double> branch_azimuths_deg;  // sorted ascending, [0, 360)
  std::vector<double> angle_gaps_deg;       // gap i: azimuth i+1 - azimuth i (cyclic)
  std::vector<double> branch_widths_m;      // same order as the azimuths
  int n_branches() const { return static_cast<int>(branch_azimuths_deg.size()); }
};

struct GroundRoad {
  std::vector<Eigen::Vector2d> centreline_ne_m;  // densely sampled, >= 2 points
  std::vector<Eigen::Vector2d> nodes_ne_m;       // curvature-based spline nodes
  double width_m = 0.0;
  double length_m = 0.0;
  int from_intersection = -1;  // index into GroundFeatures::intersections, -1 at an end
  int to_intersection = -1;
};

struct GroundFeatures {
  double time_s = 0.0;
  // The predicted camera centre's ground point (nadir), about which a heading
  // error rotates the features.
  Eigen::Vector2d camera_ground_ne_m = Eigen::Vector2d::Zero();
  // The ground sampling distance the features were extracted at (the ground
  // grid's), metres; 0 when unknown. The matcher's branch-angle gate scales
  // the descriptor's uncertainty with it.
  double gsd_m = 0.0;
  std::vector<GroundIntersection> intersections;
  std::vector<GroundRoad> roads;
};

}  // namespace survey::nav
