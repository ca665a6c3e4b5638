// Average Path Length Similarity (APLS), Van Etten, Lindenbaum & Bacastow
// (2018), "SpaceNet: A Remote Sensing Dataset and Challenge Series", as the
// CosmiQ reference apls/apls.py computes it (make_graphs, path_sim_metric,
// compute_apls_metric). Not Sat2Graph's variant (10 m snap, 100 m minimum
// path, arithmetic mean).
//
// For a source graph A and a target graph B (one direction):
//  1. Control points of A: all its nodes, plus points inserted along each
//     edge of length L as create_graph_midpoints does with is_curved_eps < 0
//     (curved or not): none if L < 0.75 spacing, the midpoint if
//     L <= spacing, else ceil(L / spacing) - 1 evenly spaced interior points
//     (np.linspace(0, L, ceil(L / spacing) + 1)[1:-1]).
//  2. Each control point is snapped onto B as insert_control_points does:
//     onto the closest point of B's edges if that is within snap_m (inserting
//     a node there, splitting the edge), else it stays unmatched.
//  3. For every ordered pair (i, j), i != j, of control points connected in
//     A with path length L_A(i, j) >= min_path_m, the pair scores
//       1 - min(1, |L_A - L_B| / L_A)
//     where L_B is the shortest path in B between the snapped points; 0 if
//     either point is unmatched or they are not connected in B. Pairs not
//     connected in A are not scored. The direction's score is the mean over
//     scored pairs (0 if there are none).
//  gt_to_prop is this with A = truth, prop_to_gt with A = prediction;
//  apls = harmonic mean of the two, 0 if either is 0.
//
// Duplicate edges (AplsOptions::duplicates). apls.py builds both graphs
// through create_edge_linestrings(remove_redundant=True), whose intent is
// "if identical edges exist, remove extras", but it records an edge as
// redundant once for every stored geometry it equals, and every first-seen
// edge stores both directions; so two identical copies are flagged twice and
// remove_edge(u, v) runs twice: every copy goes and the road is cut there.
// (SpaceNet Vegas img0's features 7 and 20 share 2.55 m of identical vertices;
// the reference cuts them out of the truth.) kRemoveAll, the default, does
// the same, so scores are those of published APLS figures; kKeepOne keeps one
// copy, the corrected behaviour; kKeepAll keeps parallel copies (they add
// control points, no path length). The one case not reproduced: when a
// duplicated edge is the first edge networkx iterates, apls.py stores only
// its forward geometry and removes one copy. Graphs must be built with
// BuildRoadGraph(lines, snap, options.duplicates) (Evaluate does).
//
// The reference's defaults (CosmiQ/apls apls.py) and ours:
//  - Spacing (linestring_delta): 50 m in make_graphs, execute and
//    create_graph_midpoints (the SpaceNet value, used here); apls.py's command
//    line (main) passes 200 m.
//  - Snap (max_snap_dist): 4 m everywhere, as here.
//  - Minimum path (min_path_length): 10 m in execute, compute_apls_metric and
//    path_sim_metric, as here; the command line passes 0.001 m.
//  - Curvature test (is_curved_eps): apls.py inserts edge points only on edges
//    whose (length - bounding-box diagonal) / length is at least is_curved_eps:
//    0.012 in make_graphs, 10^3 in execute (no edge points at all), 0.12 on
//    the command line (so straight edges get none). Here every edge of
//    0.75 spacing or more gets them, as with is_curved_eps < 0.
//  - allow_renaming: False in make_graphs and insert_point_into_G, True in
//    execute and on the command line. With True, several control points
//    snapping to the same node of B rename it each time, so only the last one
//    is found; here every one keeps it.
//  - path_sim_metric skips the minimum-length test for pairs whose start
//    point is unmatched (so it also zeroes their short paths); here every
//    pair shorter than min_path_m is skipped.
//  - Graphs come from BuildRoadGraph (road_graph.h): line vertices and ends
//    within graph_snap_m are joined, where the reference's GeoJSON and WKT
//    readers join only identical coordinates.
//  - Node ids of the two graphs are separate (the reference silently skips a
//    control point whose id collides with a node id of the other graph).
//  - No subgraph cleaning (_clean_sub_graphs drops components whose longest
//    path is under 5 m in a GeoJSON graph, 10 pixels in a WKT proposal):
//    their own pairs are below the minimum path and skipped anyway; they can
//    only catch a snap of the other graph's control point.
//  - With 500 truth nodes or more the reference (make_graphs_yuge) drops the
//    edge points and samples 500 nodes at random. Here all control points
//    are kept up to max_control_points per graph; above it the points
//    floor(k n / max), k = 0 .. max - 1, of the ordered list (nodes, then
//    edge points in edge order) are kept, so results are reproducible.
//    `sampled` reports it.
//  Path lengths are arc lengths along the edges (weight = 'length').
#pragma once

#include <cstdint>
#include <vector>

#include "survey/eval/road_graph.h"

namespace survey::eval {

struct AplsOptions {
  double spacing_m = 50.0;        // control point spacing along edges, (0, 10000]
  double snap_m = 4.0;            // (0, 100]
  double min_path_m = 10.0;       // [0, 10000]
  int max_control_points = 2000;  // per graph, [2, 100000]
  // Edges of identical geometry (see above); the default is the reference's.
  DuplicateEdges duplicates = DuplicateEdges::kRemoveAll;
  void Check() const;  // throws OptionError
};

// A point on a graph: a node, or a point s_m along an edge (from its start).
struct GraphPoint {
  int node = -1;  // >= 0: this node
  int edge = -1;  // else this edge ...
  double s_m = 0.0;
  Vec2 position_m = Vec2::Zero();
};

struct AplsDirection {
  int control_points = 0;  // of the source graph (after sampling)
  int snapped = 0;         // of those, snapped onto the target graph
  int64_t paths = 0;       // ordered pairs scored
  double score = 0.0;
  bool sampled = false;  // control points were subsampled
};

struct AplsScores {
  double apls = 0.0;
  AplsDirection gt_to_prop;
  AplsDirection prop_to_gt;
};

// Control points of `graph` (step 1): nodes in order, then edge points in
// edge order.
std::vector<GraphPoint> ControlPoints(const RoadGraph& graph, double spacing_m);

// One direction (steps 1-3) with A = source, B = target.
AplsDirection AplsOneWay(const RoadGraph& source, const RoadGraph& target, const AplsOptions& o);

// Both directions and their harmonic mean, of graphs built with
// options.duplicates. Throws OptionError on bad options. Cost: one Dijkstra per control point in
// each of the four graphs involved, O(n_cp (V + E) log V).
AplsScores ComputeApls(const RoadGraph& truth, const RoadGraph& pred, const AplsOptions& options);

}  // namespace survey::eval
