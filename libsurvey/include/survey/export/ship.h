// survey ship: a compact, verified ship file of one region and survey
// selection of a feature store, for the onboard matcher (store/ship_file.h
// is the format and the aircraft's open path).
//
// Selection:
//  - Region: a lon/lat box (edges included), polygons (lon/lat rings, even-odd
//    rule, edges treated as straight in lon/lat), or a corridor: the points
//    within buffer_m of a flight track (polylines of geodesic segments; the
//    distance is geodesic on WGS84, GeographicLib). An intersection is in the
//    region when its position is; a road when its centreline is: for a box
//    as Store::QueryRoadsBox (segment by segment), for polygons when a
//    centreline point is inside or a segment crosses a ring, for a corridor
//    when a centreline point is within the buffer (the store's centrelines
//    are sampled every ~1 m). Every road end that is an intersection is
//    shipped with the road, so connectivity never points out of the file:
//    the file holds the region's intersections plus those.
//  - Surveys: one base survey, `survey` by name or the latest complete one
//    (latest acquisition date, then latest ingested).
//  - Stable (min_surveys = K >= 1): only the consensus of at least K
//    surveys. An intersection of the base survey is stable when its lineage
//    persistence is >= K: the lineage (one physical intersection matched
//    across surveys after each survey's misregistration was removed,
//    ingest/lineage.h) was seen in at least K surveys up to and including
//    the base survey. Roads have no lineage across surveys, so a road of
//    the base survey is stable when it has at least one intersection end and
//    every intersection end is stable, or when the road consensus
//    (stable_roads, given) names it. K must not exceed the number of
//    surveys ingested up to the base survey.
//
// Writing: the file is built as OUTPUT.partial beside the target, VACUUMed,
// synced, verified (integrity_check, foreign_key_check, rtreecheck() of
// both R-trees, every feature against its R-tree box, the counts against the
// selection), hashed; then the manifest (OUTPUT.manifest.json, written
// through a temporary name and synced) and last the file itself are renamed
// into place and the directory synced. A failure or a kill at any point
// leaves no target file (or, with overwrite, the previous one, whose old
// manifest is removed first) and never a partial one under the target name.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "survey/store/ship_file.h"
#include "survey/store/store.h"

namespace survey::exports {

struct ShipRegion {
  enum class Kind { kBox, kPolygon, kCorridor };
  Kind kind = Kind::kBox;
  store::LonLatBox box;  // kBox
  // kPolygon: each polygon is its outer ring then its holes, lon/lat, closed
  // or not (the last point may repeat the first).
  std::vector<std::vector<std::vector<store::LonLat>>> polygons;
  std::vector<std::vector<store::LonLat>> tracks;  // kCorridor: >= 2 points each
  double buffer_m = 0.0;                           // kCorridor: (0, 50000]
  std::string source;  // where the region came from (file name), for the manifest

  void Check() const;  // throws OptionError
  // The region's bounding box (corridors: with the buffer).
  store::LonLatBox BoundingBox() const;
  // Boxes whose union holds the region: the bounding box, or for a
  // corridor one per track segment.
  std::vector<store::LonLatBox> CandidateBoxes() const;
  bool Contains(const store::LonLat& p) const;
  bool Touches(const std::vector<store::LonLat>& polyline) const;
  // Geodesic area, km^2 (a corridor: track length x 2 buffer + pi buffer^2,
  // overlaps of its own turns counted twice). The manifest's region area is
  // this, for a box the box clipped to the shipped features' extent.
  double AreaKm2() const;
};

struct ShipOptions {
  std::string store_path;
  std::string output;
  ShipRegion region;
  std::string survey;   // base survey by name, or
  bool latest = false;  // the latest complete survey
  int min_surveys = 0;  // stable: K >= 1; 0 = every feature of the base survey
  // Stable, optional: the road consensus, the base survey's roads seen in at
  // least K surveys by road matching after alignment (diff/stable.h; the
  // caller supplies it: export reads only the store). A road it names is
  // stable as well, and its intersection ends are shipped with it.
  std::function<std::vector<store::RoadId>(
      const store::Store& store, const store::SurveyRecord& base, int k)>
      stable_roads;
  bool overwrite = false;
  // Road geometry is the store's centreline simplified (Douglas-Peucker) to
  // within this many metres; the spline is shipped as it is.
  double simplify_m = 0.1;  // [0, 10]
  store::ShipWriteOptions write;
  // Checked between steps: a stop leaves no file (ShipSummary::interrupted).
  const std::atomic<bool>* stop = nullptr;

  void Check() const;  // throws OptionError
};

struct ShipSummary {
  bool interrupted = false;
  store::ShipManifest manifest;
  std::string manifest_path;
  int64_t region_intersections = 0;  // in the region
  int64_t end_intersections = 0;     // outside it, shipped as road ends
  int64_t store_bytes = 0;           // the source store's file size
};

// Throws OptionError (bad options, --stable K larger than the surveys),
// InputError (no such store or survey, an incomplete survey, an empty
// selection), OutputError (target exists without overwrite, cannot write,
// verification of the written file failed). The source store is only read.
ShipSummary Ship(const ShipOptions& options);

}  // namespace survey::exports
