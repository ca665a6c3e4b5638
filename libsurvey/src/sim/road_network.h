// Internal to sim: the procedural street network of a scene (all epochs) and
// the per-epoch truth road graph derived from it.
//
// Frame: "local metres", x east from the scene's left edge and y north from
// its top edge, so the scene covers [0, width_m] x [-height_m, 0] and map
// coordinates are (origin_easting_m + x, origin_northing_m + y).
#pragma once

#include <string>
#include <vector>

#include "survey/sim/scene.h"

#include "geometry.h"

namespace survey::sim::internal {

constexpr int kForever = 1 << 20;
// Streets continue this far beyond the scene so that no end cap is visible,
// whatever the misregistration.
constexpr double kOutsideMargin_m = 40.0;
// Smallest gap between the carriageways of two streets that do not meet.
constexpr double kStreetClearance_m = 8.0;
// Length over which a branch direction is measured from its junction.
constexpr double kBranchDirectionLength_m = 12.0;
// Branch pairs within this of 180 degrees are "collinear" (T-junctions).
constexpr double kCollinearTolerance_deg = 25.0;
constexpr double kMinRadiusOfCurvature_m = 25.0;
constexpr double kMinBranchSeparation_deg = 30.0;

enum class Markings {
  kNone,
  kCentreDashes,    // dashed centre line
  kCentreAndEdges,  // dashed centre line and solid edge lines
  kCarriageway,     // one carriageway of a dual road: lane dashes and edges
};

// Appearance and hierarchy shared by the edges of one street.
struct Street {
  double width_m = 7.0;
  bool dual_carriageway = false;
  bool sidewalks = false;
  bool street_trees = false;
  bool yellow_centre = false;
  bool curved = false;
  Markings markings = Markings::kNone;
  double asphalt_grey = 105.0;      // base grey level, 0-255
  cv::Vec3d asphalt_tint{0, 0, 0};  // added to (R, G, B)
  int built_epoch = 0;              // first epoch it exists in (fresh asphalt)
};

// A piece of street between two network nodes. The polyline starts exactly at
// nodes_m[from] and ends exactly at nodes_m[to].
struct Edge {
  int from = -1;
  int to = -1;
  Polyline points_m;
  int street = -1;
  int first_epoch = 0;
  int last_epoch = kForever;
  double bulb_radius_m = 0.0;  // > 0: cul-de-sac turning circle centred at `to`
  bool removed = false;        // scratch flag of the builder

  bool ActiveIn(int epoch) const { return !removed && first_epoch <= epoch && epoch <= last_epoch; }
};

struct Network {
  double grid_rotation_rad = 0.0;  // of the street grid, counter-clockwise
  std::vector<Vec2> nodes_m;
  std::vector<Edge> edges;
  std::vector<Street> streets;
  Polygon water_area;                   // cell area for the lake; empty: none
  std::vector<Polygon> no_house_areas;  // parks: greenery only
  std::vector<Polygon> special_areas;   // curved quarter, park: no parking lots
  std::vector<int> removed_edges;       // edges that disappear in a later epoch
  Polyline median_m;                    // centre of the dual carriageway's median
  double median_width_m = 0.0;          // between the carriageway edges
};

// Generates the network for `options` (already checked). Deterministic in
// `seed`. Throws CheckError if no valid layout is found (a bug).
Network GenerateNetwork(const SceneOptions& options, uint64_t seed);

// Empty if the network satisfies the layout rules in every epoch (junction
// spacing >= 2 widths, branch separation, clearances, curvature); otherwise
// the first violation.
std::string CheckNetwork(const Network& network, int epochs);

// A maximal street path between graph nodes of degree != 2 in one epoch.
struct Chain {
  Polyline points_m;  // local metres, unclipped
  int street = -1;
  int from_node = -1;
  int to_node = -1;
  double bulb_radius_m = 0.0;  // cul-de-sac at the `to` end
  // Distance from each end over which markings are left out (junction area).
  double clear_from_m = 0.0;
  double clear_to_m = 0.0;
};

struct EpochGraph {
  std::vector<Chain> chains;
  std::vector<TruthRoad> roads;          // map coordinates, clipped to the scene
  std::vector<TruthJunction> junctions;  // map coordinates, inside the scene
};

EpochGraph BuildEpochGraph(const Network& network, int epoch, const SceneOptions& options);

JunctionKind ClassifyJunction(const std::vector<double>& sorted_azimuths_deg);

}  // namespace survey::sim::internal
