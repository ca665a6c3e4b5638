// Skeleton to road graph (seed section 3.3): junction nodes, end nodes and
// branches as pixel chains, with spur pruning.
//
// A skeleton pixel is classified by its 8-neighbourhood: the crossing number
// A (0->1 transitions around it, as in thinning.h) counts the separate
// skeleton runs that touch it, B the neighbour pixels. Redundant staircase
// pixels (A == 1, 2 <= B <= 6) are removed first, in one sequential pass.
//   end       B <= 1
//   junction  A >= 3 (three or more separate runs meet)
// 8-connected clusters of junction pixels form one junction node at their
// centroid. Branches are traced from node to node preferring 4-neighbours, so
// the staircases Zhang-Suen leaves are walked pixel by pixel. Closed loops
// without any node get one node of kind kLoop.
//
// eval::RoadGraph (eval/road_graph.h) is a different graph on purpose: built
// from vector centrelines in metres for the metrics, see there.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace survey::roads {

enum class NodeKind { kJunction, kEnd, kLoop };

struct GraphNode {
  NodeKind kind = NodeKind::kEnd;
  cv::Point2d position_px;    // pixel-centre coordinates (x right, y down)
  std::vector<int> branches;  // incident branch ids (a loop branch twice)
};

struct GraphBranch {
  int from = -1, to = -1;         // node ids
  std::vector<cv::Point> pixels;  // from the node at `from` to the node at `to`
  double length_px = 0.0;         // polyline length of `pixels`
};

struct RoadGraph {
  std::vector<GraphNode> nodes;
  std::vector<GraphBranch> branches;

  int Degree(int node) const { return static_cast<int>(nodes[node].branches.size()); }
};

// Length of a pixel chain, pixels.
double PolylineLength(const std::vector<cv::Point>& chain);

// Mean and principal axis (unit vector, sign arbitrary) of a point set of
// at least two points: the least-squares line through them.
void FitLine(const std::vector<cv::Point2d>& points, cv::Point2d* mean, cv::Point2d* axis);

// `skeleton`: CV_8UC1, non-zero = skeleton pixel (one pixel wide).
RoadGraph BuildRoadGraph(const cv::Mat& skeleton);

// Removes end branches shorter than `min_length_px` that hang off a junction
// (spurs of the thinning), repeatedly, merging the branches of nodes left
// with degree 2. Isolated branches (end to end) are removed when shorter than
// `min_isolated_length_px`, loops on one node (thinning's rings around small
// holes) when shorter than 2 x `min_length_px`. Node and branch ids are
// compacted.
void PruneSpurs(RoadGraph* graph, double min_length_px, double min_isolated_length_px);

// What makes an end branch hanging off a junction a spur rather than a road,
// judged with the road mask's distance transform. Its reach is its length
// beyond the edge of the road it leaves (length minus the junction's distance
// to the road edge), its width the lower quartile of twice the distance
// transform over that part. A spur reaches less than min_length_px, or is narrower
// than min_width_px and reaches less than max_narrow_length_px (driveways,
// footpaths, the necks of parking bays), or, at any reach, has a median
// width under lane_width_px: narrower over most of its length than one
// traffic lane, it is no carriageway (a driveway or tree line traced far
// into the yards, a joining bridge to a stub, a railway's ballast strip).
// 0 disables that test.
struct SpurRule {
  double min_length_px = 0.0;
  double min_width_px = 0.0;
  double max_narrow_length_px = 0.0;
  double lane_width_px = 0.0;
};

// As above with the spur rule; loops on one node shorter than twice
// rule.min_length_px are removed too, and (lane_width_px > 0) loops of any
// length whose median width is under lane_width_px.
void PruneSpurs(RoadGraph* graph,
                const cv::Mat& distance_px,
                const SpurRule& rule,
                double min_isolated_length_px);

// Merges junction clusters (seed 3.3.3): two junction nodes joined by a
// branch shorter than `width_factor` x the local road width (twice the
// distance transform at the branch's middle pixel) become one node at their
// mean position carrying the union of their other branches; repeated until
// none is left. `distance_px` is the road mask's CV_32FC1 distance transform.
// Pairs joined by a longer branch merge too when they are one crossing that
// thinning split in two (an X of wide roads or with rounded corners becomes
// two T's): the link is shorter than `crossing_width_factor` crossing widths
// (twice the largest distance transform along the link: a narrow street's X
// on a wide road is split along the street, and the link's middle may lie
// on the street's width), both have three branches and their other branches
// pair up as two straight roads through, each pair opposite within 30 deg,
// its two lines (fitted from half a crossing width to 3.5 widths out)
// passing the link's middle within one crossing width each and within 0.75
// of one another (the halves continue each other across the crossing);
// staggered T's (stems offset along the road by the whole link, when that is
// over 0.75 crossing widths) stay apart.
// Returns the number of merges.
int MergeCloseJunctions(RoadGraph* graph,
                        const cv::Mat& distance_px,
                        double width_factor,
                        double crossing_width_factor = 0.0);

}  // namespace survey::roads
