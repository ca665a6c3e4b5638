// Road network descriptors (seed section 3.4): intersections
//   I = [position], n_b, psi_bN (branch azimuths from north), psi_b (angle
//       gaps between successive branches), branch widths         (eq. 4)
// and roads
//   R = [centreline nodes], w_r (mean width), n_i, i_i (connected
//       intersections)                                            (eq. 3)
// computed from a pruned road graph. Positions are kept in pixels and in the
// map CRS of `map_from_pixel`; azimuths are degrees clockwise from the map
// CRS's grid north (+y), in [0, 360). True-north correction and geodetic/ECEF
// coordinates come with georegistration (geo/georegistration.h), applied by
// the ingest (ingest/tile_features.h).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "survey/raster/georef.h"
#include "survey/roads/graph.h"
#include "survey/roads/spline.h"
#include "survey/util/angles.h"

namespace survey::features {

struct DescribeOptions {
  // Each branch's line: the principal axis of its skeleton pixels over
  // (azimuth_to_m - azimuth_from_m) of arc starting at max(azimuth_from_m,
  // 1.5 branch widths) from the junction, past the zone the junction distorts;
  // it gives the branch azimuth.
  double azimuth_from_m = 5.0;
  double azimuth_to_m = 20.0;
  // Junction correction (seed 3.3.3, T-junctions): move the junction to the
  // least-squares intersection of its branch lines, when they are not all
  // parallel and the move is at most max_correction_m.
  bool correct_junctions = true;
  double max_correction_m = 8.0;
  roads::SplineOptions spline;

  void Check() const;  // throws OptionError
};

struct Intersection {
  int id = 0;
  cv::Point2d position_px;      // after the junction correction
  cv::Point2d position_map;     // map CRS units (metres when projected)
  cv::Point2d raw_position_px;  // the skeleton's junction centroid
  int n_branches = 0;
  std::vector<double> branch_azimuths_deg;  // sorted ascending, [0, 360)
  std::vector<double> angle_gaps_deg;       // gap i: azimuth i+1 - azimuth i (cyclic)
  std::vector<double> branch_widths_m;      // same order as the azimuths
  std::vector<int> road_ids;                // same order as the azimuths
};

struct Road {
  int id = 0;
  // The B-spline centreline sampled every spline.sample_spacing_m, and its
  // curvature-based nodes (spline.h), in pixels and map coordinates.
  std::vector<cv::Point2d> centreline_px;
  std::vector<cv::Point2d> centreline_map;
  std::vector<cv::Point2d> nodes_px;
  std::vector<cv::Point2d> nodes_map;
  double width_m = 0.0;  // median carriageway width along the centreline
  double length_m = 0.0;
  int from_intersection = -1;  // Intersection id, -1 at a dead end
  int to_intersection = -1;
};

struct RoadNetwork {
  std::vector<Intersection> intersections;
  std::vector<Road> roads;
};

// `distance_px`: CV_32FC1 distance transform of the road mask (distance of
// each road pixel to the nearest non-road pixel), for widths. When
// `map_is_geographic`, map coordinates are longitude/latitude degrees and
// azimuths scale the longitude difference by cos(latitude).
RoadNetwork DescribeNetwork(const roads::RoadGraph& graph,
                            const cv::Mat& distance_px,
                            const raster::GeoTransform& map_from_pixel,
                            double gsd_m,
                            const DescribeOptions& options = {},
                            bool map_is_geographic = false);

// Azimuth, degrees clockwise from grid north in [0, 360), of the map-frame
// direction (dx east, dy north): util/angles.h's.
using survey::AzimuthDeg;

}  // namespace survey::features
