// Procedural synthetic suburbs with exact ground truth (the project's test
// scenes, sample and demo data; no real imagery is ever committed).
//
// A scene is one area seen in several "years": the same road network (with a
// new and a removed road between years), buildings, greenery and a water body,
// rendered as an 8-bit RGB image at a chosen GSD in a projected CRS (UTM by
// default), with a per-pixel truth label raster and truth road centrelines and
// junctions. Later years add seasonal/radiometric change and a small global
// misregistration. Deterministic for a given seed (same seed and options, same
// bytes; no threads or unordered containers decide anything).
//
// Content. A street grid (block_size_m, rotated by up to max_grid_rotation_deg
// and by 90 degrees at random) with one collector per direction, one gently
// waving street, a 2x2-block quarter with a curved crescent, a cul-de-sac off
// it and a Y-fork into two cul-de-sacs, one dual carriageway (two parallel
// TruthRoads with dual_carriageway = true, grass median; crossing streets give
// a pair of junctions, others end at one carriageway), a park with a lake
// (glare patches), parking lots (one touching a road, one near a road with an
// access strip) beside a store with a road-like flat roof, houses with gable,
// hip and flat roofs (some road-like), driveways, sidewalks on some streets,
// street, yard, park and median trees, bare soil patches, shadows.
// Road widths 6-12 m; junctions are >= 2 road widths apart; curved streets have
// radius of curvature >= 25 m. Features that do not fit a small scene are left
// out; the default 512 m x 512 m scene always has all of them.
//
// Rendering and labels. A pixel is labelled by what covers its centre (hard
// edges); the image anti-aliases edges by signed distance or area coverage,
// consistently with the labels (a pixel more than half covered by an object is
// labelled with it). Lane markings and zebra crossings are road, stall lines
// are parking, parked cars are background; shadows keep the label below;
// visible tree crowns are greenery even over roads.
//
// Years and change. Epoch k (0-based) is named "year<k+1>" and dated
// "<first_year + 2k>-MM-DD" with month in [5, 9] and day in [1, 28] drawn from
// the seed; grass dryness follows the month. From epoch 1 on, one grid street
// is removed (its place becomes lawn and new houses), one new street per epoch
// is built (a through street or a cul-de-sac across a block, with houses), a
// few houses are added and trees in the way are gone; radiometry (colour
// balance, contrast, haze, sun azimuth/elevation and so shadows, grass colour,
// glare positions) changes every epoch.
//
// Misregistration convention. Epoch::georef is the NOMINAL georeference, the
// same for every epoch (top-left corner at the origin options, north-up,
// gsd_m pixels). The image and label content of epoch k is displaced by
// (shift_x_m, shift_y_m) in map coordinates: a ground point at true map
// coordinates (x, y) appears at the pixel that georef maps to
// (x + shift_x_m, y + shift_y_m). So true = georef(pixel) - shift. Epoch 0 has
// shift (0, 0); later epochs have a shift of length in
// [0.4, 1.0] * misregistration_m. Truth roads, junctions and objects are always
// in true map coordinates. The label raster is displaced exactly like the
// image, so labels and image stay pixel-aligned.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "survey/raster/georef.h"
#include "survey/raster/raster.h"

namespace survey::sim {

// Fine truth label codes written to the label raster. `ClassifierClass` maps
// them to the classifier's classes (classify/classes.h).
enum TruthLabel : uint8_t {
  kTruthNodata = 0,
  kTruthRoad = 1,          // carriageway (asphalt, markings, road in shadow)
  kTruthGreenery = 2,      // grass, trees (tree crowns over roads are greenery)
  kTruthWater = 3,         // water body without glare
  kTruthBackground = 4,    // houses, roofs, bare soil, pavements, anything else
  kTruthParking = 5,       // parking lot: asphalt, but not a road
  kTruthRoadLikeRoof = 6,  // flat roof with road-like colour: not a road
  kTruthGlare = 7,         // bright glare patch on water: water, looks like road
};

struct SceneOptions {
  uint64_t seed = 1;
  double gsd_m = 0.5;                  // metres per pixel, [0.3, 1.0]
  double width_m = 512.0;              // scene extent east-west, metres
  double height_m = 512.0;             // scene extent north-south, metres
  int epsg = 32615;                    // projected CRS (metres); default UTM 15N
  double origin_easting_m = 362000.0;  // top-left corner, map coordinates
  double origin_northing_m = 4105000.0;
  int years = 2;                   // number of epochs, [1, 8]
  double block_size_m = 110.0;     // street grid spacing
  double misregistration_m = 1.5;  // max global shift of later years, metres
  // Content toggles (all on by default; tests may switch parts off).
  bool curved_streets = true;
  bool cul_de_sacs = true;
  bool dual_carriageway = true;
  bool parking_lots = true;
  bool water = true;
  bool trees = true;
  bool shadows = true;
  // Further knobs (additions).
  double max_grid_rotation_deg = 12.0;  // grid rotation drawn in [-max, max], [0, 45]
  int first_year = 2009;                // calendar year of epoch 0, [1950, 2100]
  // Addition (survey diff's synthetic truth, sim/changes.cc), for epochs >= 1:
  // an exact misregistration instead of the drawn one: the content is
  // shifted by (later_shift_east_m, later_shift_north_m) and then rotated by
  // later_rotation_deg (counter-clockwise) about the scene centre, so a
  // ground point at true map coordinates x appears at
  // c + R(later_rotation_deg) (x + shift - c). Used when any of the three is
  // non-zero; shifts in [-10, 10] m, rotation in [-2, 2] degrees.
  double later_shift_east_m = 0.0;
  double later_shift_north_m = 0.0;
  double later_rotation_deg = 0.0;
  // A square of nodata (image and labels 0; the GeoTIFF declares nodata 0)
  // of this side, metres, in every later epoch, centred on a junction that
  // is unchanged between the first two epochs; 0 = none, else [40, 200].
  double later_nodata_m = 0.0;
  // Re-routes one grid street between two junctions from epoch 1 on: its
  // middle 40% leaves the line for a 20 m detour into the block (away from
  // the lake and the parks); the old middle becomes lawn.
  bool later_reroute = false;
  // A T junction gains a fourth branch from epoch 1 on: a 40 m dead-end
  // street opposite its stem (the junction's truth change is "changed", the
  // stub's "added").
  bool later_branch = false;
  // A square of cloud of this side, metres, in every later epoch: bright,
  // textureless white over a junction unchanged between the first two
  // epochs, away from the changes and the nodata square; the pixels are
  // valid, the truth labels nodata (nothing is visible). 0 = none, else
  // [40, 200].
  double later_cloud_m = 0.0;

  // Throws OptionError naming the option and its allowed range: gsd_m
  // [0.3, 1.0]; width_m, height_m [200, 5000] and at most 16384 pixels;
  // epsg a projected CRS in metres; years [1, 8]; block_size_m [70, 250];
  // misregistration_m [0, 10]; max_grid_rotation_deg [0, 45]; first_year
  // [1950, 2100]; origin finite.
  void Check() const;
};

enum class JunctionKind { kT, kX, kY, kOther };

// A road junction: node of degree >= 3 in the truth road graph, strictly
// inside the scene. Its position is exactly a vertex (the first or last) of
// the centreline of each of its roads. kind: kX for 4 branches; for 3
// branches kT if two of them are within 25 degrees of collinear, else kY;
// kOther otherwise. A cul-de-sac end is not a junction.
struct TruthJunction {
  int id = 0;
  double x_m = 0.0;  // map coordinates (easting, northing), metres
  double y_m = 0.0;
  JunctionKind kind = JunctionKind::kOther;
  // One per branch, sorted ascending: azimuth clockwise from grid north of the
  // map CRS (+y), degrees in [0, 360), of the direction from the junction to
  // the branch's centreline point 12 m along it (or its far end if shorter),
  // and the branch's carriageway width.
  std::vector<double> branch_azimuths_deg;
  std::vector<double> branch_widths_m;
};

// A road centreline between two graph nodes (junctions or ends), clipped to
// the scene (an end on the scene border has junction -1). A through street is
// split at every junction; there are no degree-2 nodes. Rendered as the set of
// points within width_m / 2 of the centreline (round caps and joins), plus a
// disc of bulb_radius_m at a cul-de-sac end.
struct TruthRoad {
  int id = 0;
  std::vector<cv::Point2d> centreline_m;  // map coordinates, metres
  double width_m = 0.0;                   // carriageway width
  int from_junction = -1;                 // TruthJunction id, -1 for an end
  int to_junction = -1;
  bool dual_carriageway = false;  // one of the two carriageways
  // Additions.
  int street_id = -1;          // procedural street, the same in every epoch
  double bulb_radius_m = 0.0;  // > 0: cul-de-sac turning circle at the `to` end
};

// Named rectangles/polygons of objects that must not become roads:
// parking lots and their access strips (kTruthParking), road-like flat roofs
// (kTruthRoadLikeRoof) and glare patches (kTruthGlare). Pixels whose centre is
// inside the outline carry the label unless something on top (a road over a
// lot's edge, a tree crown, a parked car: background) covers them.
struct TruthObject {
  TruthLabel label = kTruthBackground;  // kTruthParking or kTruthRoadLikeRoof ...
  std::vector<cv::Point2d> outline_m;   // map coordinates
};

struct Epoch {
  std::string name;                        // "year1", "year2", ...
  std::string date;                        // ISO date, e.g. "2009-08-08"
  cv::Mat image;                           // CV_8UC3, BGR
  cv::Mat labels;                          // CV_8UC1, TruthLabel codes
  raster::GeoRef georef;                   // the nominal georeference (see the convention above)
  double shift_x_m = 0.0;                  // misregistration applied to this epoch (image
  double shift_y_m = 0.0;                  // content is shifted by this in map coordinates)
  double rotation_deg = 0.0;               // addition: then rotated about centre_m (see options)
  cv::Point2d rotation_centre_m;           // addition: map coordinates of the scene centre
  std::vector<cv::Rect2d> nodata_areas_m;  // addition: true map coordinates of nodata squares
  std::vector<cv::Rect2d> cloud_areas_m;   // addition: true map coordinates of cloud squares
  double sun_azimuth_deg = 0.0;            // addition: clockwise from north
  double sun_elevation_deg = 0.0;          // addition
  std::vector<TruthRoad> roads;            // in true map coordinates
  std::vector<TruthJunction> junctions;    // in true map coordinates
  std::vector<TruthObject> objects;        // parking lots, road-like roofs, glare
};

struct Scene {
  SceneOptions options;
  std::vector<Epoch> epochs;
};

// Generates a scene. Throws OptionError if options are invalid. Takes well
// under a second per epoch for the default scene (Release build).
Scene GenerateScene(const SceneOptions& options);

// Addition: the pixel (x right, y down, (0, 0) the top-left corner of the
// top-left pixel) at which the true map point (x_m, y_m) appears in `epoch`.
cv::Point2d PixelOfMapPoint(const Epoch& epoch, double x_m, double y_m);

// Addition: the label raster's colour table (index -> RGBA), as written by
// WriteScene.
std::vector<std::array<unsigned char, 4>> LabelColourTable();

// Writes every epoch to `out_dir` (created if missing):
//   <name>.tif            RGB GeoTIFF with CRS and geotransform
//   <name>_labels.tif     truth label raster (TruthLabel codes, colour table)
//   <name>_roads.geojson  truth centrelines (RFC 7946, WGS84 lon/lat) with
//                         properties id, width_m, from_junction, to_junction
//   <name>_junctions.geojson  truth junctions with kind, n_branches,
//                         branch_azimuths_deg, branch_widths_m, and x_m/y_m
//                         in the map CRS
//   <name>_objects.geojson  (addition) truth objects as polygons with label
//                         code and class name (parking, road_like_roof, glare)
//   scene.json            options, epochs (name, date, shift, sun, file names,
//                         counts), label codes
// GeoJSON is RFC 7946 (WGS84 lon/lat, no "crs" member); every feature also
// carries the EPSG code of the map CRS ("epsg"), and junctions their map
// coordinates x_m/y_m. The files are staged in a folder beside out_dir and
// moved in once all are written (util/atomic_file.h, StagedDirectory), so a
// failure leaves no half scene. Throws OutputError.
void WriteScene(const Scene& scene, const std::string& out_dir);

// Addition (survey diff's truth): the structural change from epoch `older`
// to `newer` of one scene, from their truth networks (true map coordinates,
// so the misregistration plays no part). Roads: a road of one epoch is
// sampled every 2 m and a sample matches when the other epoch has a
// centreline within 1.5 m; unmatched stretches shorter than 15 m are
// ignored; an older road with no stretch left is unchanged, with under 20%
// matched removed, else changed (shortened); a newer one added or changed
// (extended). Junctions: within 3 m and equal branch count unchanged,
// another count changed, else removed / added. Features inside a nodata or
// cloud area of the newer epoch (by their position, or a road by half its
// length) are not_observed instead.
struct TruthChange {
  std::string kind;  // unchanged, added, removed, changed, not_observed
  bool road = false;
  int older_id = -1;  // TruthRoad / TruthJunction id in `older`, -1 none
  int newer_id = -1;
  std::vector<cv::Point2d> geometry_m;  // true map coordinates
};
std::vector<TruthChange> TruthChanges(const Epoch& older, const Epoch& newer);

// Addition: writes TruthChanges(older, newer) as RFC 7946 GeoJSON (WGS84,
// properties kind, feature, older_id, newer_id). Throws OutputError.
void WriteTruthChanges(const Epoch& older, const Epoch& newer, const std::string& path);

// "T", "X", "Y", "other".
const char* JunctionKindName(JunctionKind kind);

// An epoch's image as the extraction core reads it: RGB layout, every pixel
// valid, the epoch's georeference and the scene's GSD.
raster::Image ImageOfEpoch(const Epoch& epoch, double gsd_m);

}  // namespace survey::sim
