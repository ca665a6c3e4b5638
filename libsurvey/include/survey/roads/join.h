// Extrapolation-based segment joining (seed section 3.3.1): branches broken by
// occlusions (trees, shadows) or a change of road surface are rejoined.
//
// At each branch tip (end node), the tip's direction is the principal axis of
// the branch pixels within `fit_length_m` of the tip, pointing outwards. The
// search region is the rectangle from the tip along that direction, of length
// `search_length_m` and half-width `search_half_width_m` (the paper's Fig. 5).
// Tip A proposes tip B if B lies inside A's region; the two are joined only
// on mutual confirmation (A proposes B and B proposes A). Each tip joins at
// most once, closest pairs first. A joined pair becomes one branch through a
// straight bridge, and the two end nodes disappear.
//
// T revision (seed 3.3.3): a tip still unjoined whose ray meets another
// branch within tee_length_m (tee_half_width_m either side), at an angle of
// at least tee_min_angle_deg, ends on it: that branch is split at a new
// junction there and a bridge joins the tip to it (tee_length_m = 0: off).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <vector>

#include "survey/roads/graph.h"
#include "survey/util/error.h"

namespace survey::roads {

struct JoinOptions {
  double fit_length_m = 15.0;        // (0, 200]
  double search_length_m = 40.0;     // (0, 500]
  double search_half_width_m = 4.0;  // (0, 50]
  double tee_length_m = 40.0;        // [0, 200], as far as tip-to-tip joining reaches
  double tee_half_width_m = 1.5;     // (0, 20]
  double tee_min_angle_deg = 30.0;   // [0, 90]

  void Check() const;  // throws OptionError
};

struct SearchRegion {
  int node = -1;                       // the tip's node id (before joining)
  std::array<cv::Point2f, 4> corners;  // pixel coordinates, for drawing
};

struct JoinReport {
  int joins = 0;  // tip-to-tip
  int tees = 0;   // tip-to-branch (T revision)
  std::vector<SearchRegion> regions;
  std::vector<std::pair<cv::Point2d, cv::Point2d>> bridges;  // joined tip pairs, px
};

// Joins in place; node and branch ids are compacted afterwards.
JoinReport JoinBranches(RoadGraph* graph, double gsd_m, const JoinOptions& options = {});

}  // namespace survey::roads
