// The named steps of DescribeNetwork (network.h), in the order it runs them:
//   1. IntersectionsOfJunctions: an intersection per junction node;
//   2. DescribeRoad: a road per graph branch (centreline, nodes, width);
//   3. per intersection: BranchLines fitted past the junction's distortion,
//      CorrectJunction (seed 3.3.3) with ThroughLines, then
//      SetBranchDescriptors (azimuths, angle gaps, widths);
//   4. SnapRoadEnds: roads end on their (corrected) intersections.
// Pixel coordinates are pixel centres of the graph's chains (x right, y
// down); `distance_px` is the road mask's CV_32FC1 distance transform (empty:
// widths 0 and no width-dependent window start).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "survey/features/network.h"
#include "survey/raster/georef.h"
#include "survey/roads/graph.h"

namespace survey::features {

// Map coordinates of a chain pixel (its centre).
cv::Point2d MapOfPixel(const raster::GeoTransform& map_from_pixel, const cv::Point2d& px);

// Appends an intersection (id = its index) for every kJunction node of
// `graph`, at the node's position; returns each node's intersection id, -1
// for other nodes.
std::vector<int> IntersectionsOfJunctions(const roads::RoadGraph& graph,
                                          const raster::GeoTransform& map_from_pixel,
                                          RoadNetwork* network);

// Road `id` of branch `branch`: the B-spline centreline and its nodes (the
// chain itself for a chain of fewer than two pixels), its length, the
// median of twice the distance transform along the chain as its width, and
// the intersections of its end nodes (`intersection_of`, from
// IntersectionsOfJunctions).
Road DescribeRoad(const roads::GraphBranch& branch,
                  int id,
                  const std::vector<int>& intersection_of,
                  const cv::Mat& distance_px,
                  const raster::GeoTransform& map_from_pixel,
                  double gsd_m,
                  const DescribeOptions& options);

// One branch's line at a junction.
struct BranchLine {
  cv::Point2d mean_px, dir_px;      // a point of the branch line and its unit direction
  double width_m = 0.0;             // median road width over the window
  int road = -1;                    // the branch (= road) id
  std::vector<cv::Point2d> window;  // the skeleton pixels it was fitted to
};

// The lines of the branches leaving node `node` (a loop branch twice, once
// from each end): the principal axis of each branch's pixels over
// (azimuth_to_m - azimuth_from_m) of arc starting at max(azimuth_from_m,
// 1.5 road widths) from the junction, oriented away from `junction_px`.
std::vector<BranchLine> BranchLines(const roads::RoadGraph& graph,
                                    int node,
                                    const cv::Point2d& junction_px,
                                    const cv::Mat& distance_px,
                                    double gsd_m,
                                    const DescribeOptions& options);

// The lines a junction's position is corrected with: two branches leaving in
// opposite directions (within 15 deg; each window of at least 3 pixels) are
// one road passing through, fitted as one line over both windows, which
// averages out the skeleton's wobble on either side; the other branches keep
// their own lines.
std::vector<BranchLine> ThroughLines(const std::vector<BranchLine>& lines);

// Junction correction (seed 3.3.3): for three or more lines, the point
// closest in least squares to the through lines that pass within half their
// road width of `*position_px`, when at least two take part, they are not
// all parallel and the move is at most max_correction_m; returns whether
// `*position_px` moved.
bool CorrectJunction(const std::vector<BranchLine>& lines,
                     double gsd_m,
                     double max_correction_m,
                     cv::Point2d* position_px);

// The intersection's branch descriptors (eq. 4) from its lines: azimuths in
// the map frame (rotated geotransforms included; with `map_is_geographic`
// the longitude difference is scaled by cos(latitude)) sorted ascending,
// the widths and road ids in the same order, the cyclic angle gaps, and
// n_branches.
void SetBranchDescriptors(const std::vector<BranchLine>& lines,
                          const raster::GeoTransform& map_from_pixel,
                          bool map_is_geographic,
                          Intersection* intersection);

// Moves the first and last centreline sample and node of each road onto its
// intersections, so the network is connected where the skeleton was.
void SnapRoadEnds(RoadNetwork* network);

}  // namespace survey::features
