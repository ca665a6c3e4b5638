// The ship-file verbs of the `survey` tool (README "Ship files"): survey ship
// writes a compact verified ship file of a region of a store, survey verify
// checks one as the aircraft's open path does (store/ship_file.h). As the
// other verbs (commands.h): an options struct, Add*Command binding the
// flags, Run* doing the work and returning the exit code.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "survey/export/ship.h"

namespace survey::tools {

struct ShipCommandOptions {
  exports::ShipOptions ship;
  std::vector<double> bbox;  // W S E N
  std::string polygon;       // GeoJSON of polygons
  std::string corridor;      // GeoJSON of the flight track (lines)
  double buffer_m = 0.0;
  // --stable K: the road consensus (diff/stable.h); off: lineage ends only.
  bool road_consensus = true;
  double stable_overlap = 0.5;
  bool quiet = false;
};
CLI::App* AddShipCommand(CLI::App& app, ShipCommandOptions* options);
int RunShip(const ShipCommandOptions& options);

struct VerifyOptions {
  std::string ship_file;
  bool quiet = false;
};
CLI::App* AddVerifyCommand(CLI::App& app, VerifyOptions* options);
int RunVerify(const VerifyOptions& options);

// The polygons or lines of a vector file (GeoJSON or any OGR format),
// lon/lat WGS84. Throws InputError for an unreadable file or one without
// features of that kind.
std::vector<std::vector<std::vector<store::LonLat>>> ReadPolygons(const std::string& path);
std::vector<std::vector<store::LonLat>> ReadLines(const std::string& path);

}  // namespace survey::tools
