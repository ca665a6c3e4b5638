// A flight-sized synthetic world: the suburb of scene.h over a few km^2 with
// a large lake and a forest carved out of it, the featureless stretches
// where a road-matching navigator gets no fixes and drift must grow (the
// seed paper's frames 90-100 and 154-180).
//
// Layout, in fractions of the scene (x east from the left edge, y down from
// the top edge): the lake, an irregular blob centred at (0.22, 0.35) with
// radii 0.14 x 0.15 of the width and height (840 m x 600 m in the default
// 3 km x 2 km world: 12-17 s to cross at 50 m/s); the forest, a blob centred
// at (0.72, 0.72) with radii 0.15 x 0.14 (900 m x 560 m), a closed canopy of
// trees 2.8-4.2 m in crown radius. Streets that come within 15 m of either
// are removed whole (edge by edge, up to the junction before), with the
// houses, lots and trees on them; the truth road graph is built from what
// is left, so streets end in cul-de-sac-less dead ends short of the shore
// and the forest edge. The park's small lake gives way to the big one.
// Years and change are those of scene.h (a street removed, new streets and
// houses, radiometry, misregistration), plus a clearing felled in the forest
// after the first year.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "survey/sim/scene.h"

namespace survey::sim {

// The default flight world's options: 3000 m x 2000 m at 0.5 m (6000 x 4000
// px), 2 years, seed 1, UTM 15N at the scene.h default origin.
SceneOptions FlightWorldOptions();

struct FlightWorld {
  Scene scene;
  // Outlines in map coordinates (the scene's CRS), true positions.
  std::vector<cv::Point2d> lake_m;
  std::vector<cv::Point2d> forest_m;
  std::vector<cv::Point2d> clearing_m;  // felled after the first year
};

// Generates the world. Throws OptionError if options are invalid or the
// scene is smaller than 1500 m x 1000 m (the lake and forest would not fit).
FlightWorld GenerateFlightWorld(const SceneOptions& options);

// Writes the scene (WriteScene) and world.geojson: the lake, forest and
// clearing as WGS84 polygons with a "kind" property. Throws OutputError.
void WriteFlightWorld(const FlightWorld& world, const std::string& out_dir);

}  // namespace survey::sim
