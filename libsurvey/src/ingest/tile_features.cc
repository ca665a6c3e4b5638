#include "survey/ingest/tile_features.h"

#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/LocalCartesian.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "survey/roads/spline.h"
#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::ingest {
namespace {

bool Inside(const cv::Rect& core, const cv::Point2d& p) {
  return p.x >= core.x && p.x < core.x + core.width && p.y >= core.y && p.y < core.y + core.height;
}

// Parameter t in [0, 1] where the segment a -> b leaves the core (a inside,
// b outside): the smallest crossing of the four border lines.
double ExitParameter(const cv::Rect& core, const cv::Point2d& a, const cv::Point2d& b) {
  double t = 1.0;
  const double x0 = core.x, x1 = core.x + core.width, y0 = core.y, y1 = core.y + core.height;
  const cv::Point2d d = b - a;
  if (d.x > 0 && b.x >= x1) t = std::min(t, (x1 - a.x) / d.x);
  if (d.x < 0 && b.x < x0) t = std::min(t, (x0 - a.x) / d.x);
  if (d.y > 0 && b.y >= y1) t = std::min(t, (y1 - a.y) / d.y);
  if (d.y < 0 && b.y < y0) t = std::min(t, (y0 - a.y) / d.y);
  return std::clamp(t, 0.0, 1.0);
}

store::IntersectionRecord RecordOf(const features::Intersection& in,
                                   const cv::Point2d& pixel,
                                   const geo::Georegistration& geo) {
  store::IntersectionRecord r;
  const geo::Geodetic g = geo.GeodeticFromPixel(pixel);
  r.position = {g.lon_deg, g.lat_deg};
  r.height_m = g.height_m;
  // Grid azimuths (the extraction's, already corrected for a rotated
  // geotransform) plus the grid convergence give true-north azimuths.
  const double convergence_deg = geo.GridConvergenceDeg(pixel);
  std::vector<std::pair<double, double>> branches;  // (true azimuth, width)
  for (size_t i = 0; i < in.branch_azimuths_deg.size(); ++i) {
    const double width = i < in.branch_widths_m.size() ? in.branch_widths_m[i] : 0.0;
    branches.emplace_back(Wrap360Deg(in.branch_azimuths_deg[i] + convergence_deg), width);
  }
  std::sort(branches.begin(), branches.end());
  for (const auto& [azimuth, width] : branches) {
    r.branch_azimuths_deg.push_back(azimuth);
    r.branch_widths_m.push_back(width);
  }
  const size_t n = branches.size();
  for (size_t i = 0; i < n; ++i) {
    const double next = branches[(i + 1) % n].first;
    r.angle_gaps_deg.push_back(n == 1 ? 360.0 : Wrap360Deg(next - branches[i].first));
  }
  return r;
}

}  // namespace

std::string TileKey(const raster::Tile& tile, const raster::TileGrid& grid) {
  return StrCat("r", tile.row, "c", tile.col, "/", grid.rows(), "x", grid.cols());
}

ParsedTileKey ParseTileKey(const std::string& key) {
  ParsedTileKey k;
  char tail = '\0';
  if (std::sscanf(key.c_str(), "r%dc%d/%dx%d%c", &k.row, &k.col, &k.rows, &k.cols, &tail) != 4 ||
      k.rows < 1 || k.cols < 1 || k.row < 0 || k.row >= k.rows || k.col < 0 || k.col >= k.cols) {
    throw InputError(StrCat("tile key '", key, "' is not r<row>c<col>/<rows>x<cols>"));
  }
  return k;
}

double PolylineLengthM(const std::vector<store::LonLat>& polyline) {
  const GeographicLib::Geodesic& wgs84 = GeographicLib::Geodesic::WGS84();
  double total = 0.0;
  for (size_t i = 1; i < polyline.size(); ++i) {
    double s12 = 0.0;
    wgs84.Inverse(polyline[i - 1].lat_deg,
                  polyline[i - 1].lon_deg,
                  polyline[i].lat_deg,
                  polyline[i].lon_deg,
                  s12);
    total += s12;
  }
  return total;
}

store::SplineRecord LinearSplineOf(const std::vector<store::LonLat>& polyline,
                                   double origin_height_m) {
  store::SplineRecord s;
  if (polyline.size() < 2) return s;
  s.degree = 1;
  s.origin = polyline.front();
  s.origin_height_m = origin_height_m;
  const GeographicLib::LocalCartesian plane(
      s.origin.lat_deg, s.origin.lon_deg, origin_height_m, GeographicLib::Geocentric::WGS84());
  double arc_m = 0.0;
  s.knots_m.push_back(0.0);
  for (size_t i = 0; i < polyline.size(); ++i) {
    double e = 0.0, n = 0.0, u = 0.0;
    plane.Forward(polyline[i].lat_deg, polyline[i].lon_deg, origin_height_m, e, n, u);
    if (i > 0) {
      const auto& prev = s.control_en_m.back();
      arc_m += std::hypot(e - prev[0], n - prev[1]);
    }
    s.control_en_m.push_back({e, n});
    s.knots_m.push_back(arc_m);
  }
  s.knots_m.push_back(arc_m);  // clamped: K = C + degree + 1
  return s;
}

store::SplineRecord CubicSplineOf(const std::vector<store::LonLat>& polyline,
                                  double origin_height_m) {
  store::SplineRecord linear = LinearSplineOf(polyline, origin_height_m);
  if (linear.control_en_m.size() < 2) return linear;
  // The extraction core's least-squares cubic fit (roads/spline.h), run in
  // the local east-north plane with metres as its pixels.
  std::vector<cv::Point2d> chain;
  for (const auto& en : linear.control_en_m) chain.emplace_back(en[0], en[1]);
  const roads::Centreline fit = roads::FitCentreline(chain, 1.0);
  if (fit.knots.size() != fit.control_px.size() + 4) return linear;  // too short for a cubic
  store::SplineRecord s;
  s.degree = 3;
  s.origin = linear.origin;
  s.origin_height_m = origin_height_m;
  s.knots_m = fit.knots;
  for (const cv::Point2d& c : fit.control_px) s.control_en_m.push_back({c.x, c.y});
  return s;
}

TileFeatures FeaturesOfTile(const features::RoadNetwork& network,
                            const raster::Tile& tile,
                            const raster::TileGrid& grid,
                            const geo::Georegistration& geo) {
  TileFeatures out;
  out.index = tile.index;
  // The network's pixel coordinates have integers at pixel centres; the
  // georegistration and the tile grid count from the top-left pixel corner.
  const cv::Point2d offset(tile.window.x + 0.5, tile.window.y + 0.5);
  // Intersection id -> index in out.intersections, for owned ones only.
  std::vector<int> owned_index;
  for (const features::Intersection& in : network.intersections) {
    const cv::Point2d pixel = in.position_px + offset;
    if (in.id >= static_cast<int>(owned_index.size())) owned_index.resize(in.id + 1, -1);
    if (grid.OwnerOf(pixel) != tile.index) continue;
    owned_index[in.id] = static_cast<int>(out.intersections.size());
    out.intersections.push_back(RecordOf(in, pixel, geo));
  }
  auto owned = [&](int id) {
    return id >= 0 && id < static_cast<int>(owned_index.size()) ? owned_index[id] : -1;
  };

  for (const features::Road& road : network.roads) {
    const auto& line = road.centreline_px;
    if (line.size() < 2) continue;
    // Maximal runs inside the core, in global pixels, cut on the border.
    struct Run {
      std::vector<cv::Point2d> points;
      bool starts_at_road_start = false, ends_at_road_end = false;
    };
    std::vector<Run> runs;
    Run current;
    bool inside_prev = false;
    for (size_t i = 0; i < line.size(); ++i) {
      const cv::Point2d p = line[i] + offset;
      const bool inside = Inside(tile.core, p);
      if (i > 0 && inside != inside_prev) {
        const cv::Point2d a = line[i - 1] + offset;
        // The border point, interpolated from the inside end of the segment.
        const cv::Point2d cut = inside_prev ? a + (p - a) * ExitParameter(tile.core, a, p)
                                            : p + (a - p) * ExitParameter(tile.core, p, a);
        if (inside_prev) {
          current.points.push_back(cut);
          runs.push_back(std::move(current));
          current = Run();
        } else {
          current.points.push_back(cut);
        }
      }
      if (inside) {
        if (i == 0) current.starts_at_road_start = true;
        current.points.push_back(p);
      }
      inside_prev = inside;
    }
    if (inside_prev) {
      current.ends_at_road_end = true;
      runs.push_back(std::move(current));
    }
    for (Run& run : runs) {
      // A run of one point plus its cut is a sliver of a segment; keep only
      // pieces with some length so ends have a direction.
      if (run.points.size() < 2 || cv::norm(run.points.front() - run.points.back()) < 0.5) continue;
      store::RoadRecord piece;
      for (const cv::Point2d& p : run.points) {
        const geo::Geodetic g = geo.GeodeticFromPixel(p);
        piece.polyline.push_back({g.lon_deg, g.lat_deg});
      }
      if (run.starts_at_road_start) piece.ends[0].tile_index = owned(road.from_intersection);
      if (run.ends_at_road_end) piece.ends[1].tile_index = owned(road.to_intersection);
      piece.width_m = road.width_m;
      piece.length_m = PolylineLengthM(piece.polyline);
      piece.spline =
          CubicSplineOf(piece.polyline, geo.GeodeticFromPixel(run.points.front()).height_m);
      out.pieces.push_back(std::move(piece));
    }
  }
  return out;
}

}  // namespace survey::ingest
