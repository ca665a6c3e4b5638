// Procedural synthetic suburbs with exact ground truth (the project's test
// scenes, sample and demo data; no real imagery is ever committed).
//
// A scene is one area seen in several "years": the same road network (with a
// new and a removed road between years), buildings, greenery and a water body,
// rendered as an 8-bit RGB image at a chosen GSD in a projected CRS (UTM by
// default), with a per-pixel truth label raster and truth road centrelines and
// junctions. Later years add seasonal/radiometric change and a small global
// misregistration. Deterministic for a given seed.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "survey/raster/georef.h"

namespace survey::sim {

// Fine truth label codes written to the label raster. `ClassifierClass` maps
// them to the classifier's classes (classify/classes.h).
enum TruthLabel : uint8_t {
  kTruthNodata = 0,
  kTruthRoad = 1,         // carriageway (asphalt, markings, road in shadow)
  kTruthGreenery = 2,     // grass, trees (tree crowns over roads are greenery)
  kTruthWater = 3,        // water body without glare
  kTruthBackground = 4,   // houses, roofs, bare soil, pavements, anything else
  kTruthParking = 5,      // parking lot: asphalt, but not a road
  kTruthRoadLikeRoof = 6, // flat roof with road-like colour: not a road
  kTruthGlare = 7,        // bright glare patch on water: water, looks like road
};

struct SceneOptions {
  uint64_t seed = 1;
  double gsd_m = 0.5;           // metres per pixel, [0.3, 1.0]
  double width_m = 512.0;       // scene extent east-west, metres
  double height_m = 512.0;      // scene extent north-south, metres
  int epsg = 32615;             // projected CRS (metres); default UTM 15N
  double origin_easting_m = 362000.0;    // top-left corner, map coordinates
  double origin_northing_m = 4105000.0;
  int years = 2;                // number of epochs, [1, 8]
  double block_size_m = 110.0;  // street grid spacing
  double misregistration_m = 1.5;  // max global shift of later years, metres
  // Content toggles (all on by default; tests may switch parts off).
  bool curved_streets = true;
  bool cul_de_sacs = true;
  bool dual_carriageway = true;
  bool parking_lots = true;
  bool water = true;
  bool trees = true;
  bool shadows = true;

  // Throws OptionError naming the option and its allowed range.
  void Check() const;
};

enum class JunctionKind { kT, kX, kY, kOther };

// A road junction: node of degree >= 3 in the truth road graph.
struct TruthJunction {
  int id = 0;
  double x_m = 0.0;  // map coordinates (easting, northing), metres
  double y_m = 0.0;
  JunctionKind kind = JunctionKind::kOther;
  // One per branch, sorted ascending: azimuth clockwise from grid north of the
  // map CRS, degrees in [0, 360), and the branch's carriageway width.
  std::vector<double> branch_azimuths_deg;
  std::vector<double> branch_widths_m;
};

// A road centreline between two graph nodes (junctions or ends).
struct TruthRoad {
  int id = 0;
  std::vector<cv::Point2d> centreline_m;  // map coordinates, metres
  double width_m = 0.0;                   // carriageway width
  int from_junction = -1;                 // TruthJunction id, -1 for an end
  int to_junction = -1;
  bool dual_carriageway = false;          // one of the two carriageways
};

// Named rectangles/polygons of objects that must not become roads.
struct TruthObject {
  TruthLabel label = kTruthBackground;  // kTruthParking or kTruthRoadLikeRoof ...
  std::vector<cv::Point2d> outline_m;   // map coordinates
};

struct Epoch {
  std::string name;       // "year1", "year2", ...
  std::string date;       // ISO date, e.g. "2009-08-08"
  cv::Mat image;          // CV_8UC3, BGR
  cv::Mat labels;         // CV_8UC1, TruthLabel codes
  raster::GeoRef georef;  // including this epoch's misregistration
  double shift_x_m = 0.0; // misregistration applied to this epoch (image
  double shift_y_m = 0.0; // content is shifted by this in map coordinates)
  std::vector<TruthRoad> roads;          // in true map coordinates
  std::vector<TruthJunction> junctions;  // in true map coordinates
  std::vector<TruthObject> objects;      // parking lots, road-like roofs, glare
};

struct Scene {
  SceneOptions options;
  std::vector<Epoch> epochs;
};

// Generates a scene. Throws OptionError if options are invalid.
Scene GenerateScene(const SceneOptions& options);

// Writes every epoch to `out_dir` (created if missing):
//   <name>.tif            RGB GeoTIFF with CRS and geotransform
//   <name>_labels.tif     truth label raster (TruthLabel codes, colour table)
//   <name>_roads.geojson  truth centrelines (RFC 7946, WGS84 lon/lat) with
//                         properties id, width_m, from_junction, to_junction
//   <name>_junctions.geojson  truth junctions with kind, n_branches,
//                         branch_azimuths_deg, branch_widths_m, and x_m/y_m
//                         in the map CRS
//   scene.json            options, epochs, dates, shifts
// Throws OutputError.
void WriteScene(const Scene& scene, const std::string& out_dir);

const char* JunctionKindName(JunctionKind kind);

}  // namespace survey::sim
