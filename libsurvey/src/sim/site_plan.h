// Internal to sim: everything on the ground except the streets: the lake and
// its footpath, parking lots, houses and stores, driveways, trees and bare
// soil, in local metres (see road_network.h), with the epochs each exists in.
#pragma once

#include <vector>

#include "geometry.h"
#include "road_network.h"

namespace survey::sim::internal {

enum class RoofKind { kGable, kHip, kFlat };

struct House {
  Polygon footprint_m;  // oriented rectangle
  Vec2 centre_m;
  Vec2 axis;  // unit vector along the ridge (long roof axis)
  double half_along_m = 0.0;
  double half_across_m = 0.0;
  double height_m = 6.0;
  RoofKind roof = RoofKind::kGable;
  cv::Vec3d roof_rgb{150, 80, 60};
  bool road_like = false;  // flat roof of road-like colour (kTruthRoadLikeRoof)
  int first_epoch = 0;
};

struct Tree {
  Vec2 centre_m;
  double radius_m = 3.0;
  double height_m = 8.0;
  Polygon crown_m;
  cv::Vec3d rgb{50, 80, 40};
  int first_epoch = 0;
  int last_epoch = kForever;
  bool ExistsIn(int epoch) const { return first_epoch <= epoch && epoch <= last_epoch; }
};

struct StallSlot {
  Vec2 centre_m;
  Vec2 axis;  // unit, along the stall (car length)
};

struct ParkingLot {
  Polygon outline_m;  // lot plus its access strip, if any
  std::vector<Polyline> stall_lines_m;
  std::vector<StallSlot> slots;
  double asphalt_grey = 105.0;
};

struct Driveway {
  Polygon outline_m;
  int first_epoch = 0;
};

struct SitePlan {
  double verge_m = 2.0;     // grass between carriageway and sidewalk
  double sidewalk_m = 1.8;  // sidewalk width (streets with sidewalks)
  Polygon water_m;          // the lake; empty if none
  Polyline footpath_m;      // closed gravel path around the lake; may be empty
  double footpath_width_m = 2.2;
  std::vector<ParkingLot> parking;
  std::vector<House> houses;
  std::vector<Driveway> driveways;
  std::vector<Tree> trees;
  std::vector<Polygon> soil_m;
};

// Lays out the site for `network` (all epochs). Deterministic in `seed`.
SitePlan PlanSite(const Network& network, const SceneOptions& options, uint64_t seed);

// Glare patches on the lake for one epoch (they move with the sun): small
// ellipses at least 2 m inside the shore. Empty without a lake.
std::vector<Polygon> PlanGlare(const SitePlan& plan, uint64_t seed);

}  // namespace survey::sim::internal
