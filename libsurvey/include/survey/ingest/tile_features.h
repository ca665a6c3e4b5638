// One tile's share of a survey: the features its core owns, georegistered
// into store records (seam ownership, clipping, pixel -> lon/lat/height,
// true-north azimuths), and the tile keys of the ingest log.
//
// Ownership (seam merging, first half; stitch.h is the second): an
// intersection belongs to the tile whose core holds its pixel position
// (raster::TileGrid::OwnerOf); the other tiles that see it in their overlap
// drop it. A road is clipped to the tile's core: each maximal run of its
// centreline inside the core becomes a piece, cut exactly on the core border
// (the segment crossing it is interpolated). A piece end keeps its road's
// intersection only when that intersection is owned by this tile; any other
// end is a dead end, which SeamStitcher joins to the neighbouring tile's piece.
#pragma once

#include <string>
#include <vector>

#include "survey/features/network.h"
#include "survey/geo/georegistration.h"
#include "survey/raster/tiling.h"
#include "survey/store/records.h"

namespace survey::ingest {

struct TileFeatures {
  int index = 0;  // raster::Tile::index
  std::vector<store::IntersectionRecord> intersections;
  // Road pieces; ends refer to `intersections` by tile_index or are dead.
  std::vector<store::RoadRecord> pieces;
};

// "r<row>c<col>/<rows>x<cols>", e.g. "r3c12/10x20": the ingest log's tile key,
// which also tells `survey merge` the tile grid.
std::string TileKey(const raster::Tile& tile, const raster::TileGrid& grid);
struct ParsedTileKey {
  int row = 0, col = 0, rows = 0, cols = 0;
  int index() const { return row * cols + col; }
};
// Throws InputError (naming the key) if it is not of that form.
ParsedTileKey ParseTileKey(const std::string& key);

// The features `tile` owns out of `network`, extracted from the tile's window
// (its pixel positions relative to tile.window's top-left corner).
// `georegistration` maps the whole source raster's pixels. Branch azimuths
// are converted from grid north to true north (plus the grid convergence at
// the intersection), and re-sorted with their widths; roads keep width_m and
// length_m scaled to the clipped share. Throws InputError if a position
// cannot be georegistered (e.g. outside the DEM).
TileFeatures FeaturesOfTile(const features::RoadNetwork& network,
                            const raster::Tile& tile,
                            const raster::TileGrid& grid,
                            const geo::Georegistration& georegistration);

// The piecewise-linear B-spline (degree 1, knots = arc length in metres) of
// a lon/lat polyline in the east/north plane at its first point: the
// densified centreline as the `roads.spline` blob, exactly.
store::SplineRecord LinearSplineOf(const std::vector<store::LonLat>& polyline,
                                   double origin_height_m);

// The road's cubic B-spline (the extraction core's least-squares fit, knots
// in arc length metres, control points east/north of the first point); the
// linear spline when the line is too short for a cubic.
store::SplineRecord CubicSplineOf(const std::vector<store::LonLat>& polyline,
                                  double origin_height_m);

// Geodesic length of a lon/lat polyline, metres (WGS84).
double PolylineLengthM(const std::vector<store::LonLat>& polyline);

}  // namespace survey::ingest
