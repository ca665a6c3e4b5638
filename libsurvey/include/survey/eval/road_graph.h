// A planar road graph built from centreline polylines, for APLS and for
// deriving junctions from truth centrelines.
//
// Construction (BuildRoadGraph), all in the local metric frame:
//  1. Node candidates: every polyline end; every interior vertex within
//     snap_m of a vertex of another polyline (shared vertex), or of a vertex
//     of the same polyline more than 2 snap_m away along it; and, for every
//     polyline end within snap_m of the interior of another segment (a T)
//     but not of a vertex, the closest point of that segment.
//  2. Candidates within snap_m of each other are merged (transitively); a
//     node sits at the mean of its candidates. So a piece shorter than
//     snap_m collapses into one node (e.g. the sub-metre stubs to the scene
//     border at some junctions of `survey synth` truth, whose branch count
//     then drops by one).
//  3. Every polyline is split at its candidates into edges whose end points
//     are moved onto their nodes. Zero-length edges, and loops no longer than
//     2 snap_m (artefacts of merging), are dropped.
//  4. Edges of identical geometry (two input lines running through the same
//     vertices, coordinates equal to the last bit, either direction) are
//     handled as `duplicates` says: all kept as parallel edges (the default),
//     one kept, or all removed. The end nodes of such edges stay nodes in
//     step 5, as the reference's graph had them when it removed the copies.
//  5. Chains through nodes of degree 2 are merged into one edge (as osmnx's
//     simplify_graph does for the APLS reference), so nodes have degree 1 or
//     >= 3, except one node kept on each isolated cycle and the nodes kept in
//     step 4. Nodes left without edges are dropped.
// Segments that cross without a shared vertex are not connected: they are
// taken as bridges or tunnels, as in the SpaceNet truth and in APLS.
//
// Not roads::RoadGraph (roads/graph.h), deliberately: that one is traced
// from a one-pixel skeleton (pixel chains between junction-pixel clusters,
// spur pruning on the road mask's distance transform), this one from vector
// polylines in metres (vertices and ends merged within snap_m, T ends
// projected, duplicate edges handled as APLS needs). Their inputs, node rules
// and simplification differ, and one graph serving both would change either
// the extraction or the metrics.
#pragma once

#include <vector>

#include "survey/eval/geometry.h"
#include "survey/eval/junctions.h"

namespace survey::eval {

// What BuildRoadGraph does with edges of identical geometry (step 4).
enum class DuplicateEdges {
  kKeepAll,    // every copy, as parallel edges
  kKeepOne,    // the first copy in input order
  kRemoveAll,  // none: what CosmiQ apls.py's create_edge_linestrings(
               // remove_redundant=True) does (see apls.h)
};

// "keep-all", "keep-one", "remove-all" (the `survey eval` spellings).
const char* DuplicateEdgesName(DuplicateEdges d);

struct RoadGraph {
  struct Edge {
    int from = -1;
    int to = -1;  // == from for a loop
    // From nodes_m[from] to nodes_m[to], at least two points.
    Polyline points_m;
    double length_m = 0.0;
  };
  std::vector<Vec2> nodes_m;
  std::vector<Edge> edges;
  // Edges of identical geometry removed in step 4 (not counting the kept one).
  int removed_duplicates = 0;

  // Number of edge ends at `node` (a loop counts twice).
  int Degree(int node) const;
  double TotalLengthM() const;
};

// Builds the graph of `lines` (see the file comment). snap_m in (0, 10];
// throws CheckError otherwise. Polylines with fewer than two distinct points
// are ignored.
RoadGraph BuildRoadGraph(const std::vector<Polyline>& lines,
                         double snap_m,
                         DuplicateEdges duplicates = DuplicateEdges::kKeepAll);

// Junctions of a graph: nodes of degree >= 3. Each branch's azimuth is that of
// the chord from the node to the point branch_length_m along the incident edge
// (or the edge's far end if it is shorter), clockwise from north in [0, 360),
// sorted ascending; n_branches is the degree. branch_length_m > 0.
std::vector<Junction> DeriveJunctions(const RoadGraph& graph, double branch_length_m);

// The point at arc length s_m along `line` (clamped to its ends).
Vec2 PointAlong(const Polyline& line, double s_m);

}  // namespace survey::eval
