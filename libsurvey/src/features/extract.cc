#include "survey/features/extract.h"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <memory>

#include "survey/raster/reduce.h"
#include "survey/roads/distance.h"
#include "survey/roads/thinning.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

namespace survey::features {
namespace {

double MsSince(std::chrono::steady_clock::time_point* t) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - *t).count();
  *t = now;
  return ms;
}

// The network's pixel coordinates from working pixels to the input's.
void ToInputPixels(int scale, RoadNetwork* network) {
  auto full = [&](cv::Point2d& p) { p = raster::FullFromReduced(p, scale); };
  for (Intersection& in : network->intersections) {
    full(in.position_px);
    full(in.raw_position_px);
  }
  for (Road& road : network->roads) {
    for (cv::Point2d& p : road.centreline_px) full(p);
    for (cv::Point2d& p : road.nodes_px) full(p);
  }
}

}  // namespace

void ExtractOptions::Check() const {
  if (!(work_gsd_m >= 0.0 && work_gsd_m <= 10.0)) {
    throw OptionError(StrCat("work_gsd_m must be in [0, 10], got ", work_gsd_m));
  }
  filter.Check();
  describe.Check();
  join.Check();
  if (!(spur_length_m >= 0.0 && spur_length_m <= 1000.0)) {
    throw OptionError(StrCat("spur_length_m must be in [0, 1000], got ", spur_length_m));
  }
  if (!(min_road_width_m >= 0.0 && min_road_width_m <= 50.0)) {
    throw OptionError(StrCat("min_road_width_m must be in [0, 50], got ", min_road_width_m));
  }
  if (!(narrow_spur_length_m >= 0.0 && narrow_spur_length_m <= 1000.0)) {
    throw OptionError(
        StrCat("narrow_spur_length_m must be in [0, 1000], got ", narrow_spur_length_m));
  }
  if (!(min_isolated_length_m >= 0.0 && min_isolated_length_m <= 1000.0)) {
    throw OptionError("min_isolated_length_m must be in [0, 1000]");
  }
  if (!(junction_merge_widths >= 0.0 && junction_merge_widths <= 10.0)) {
    throw OptionError("junction_merge_widths must be in [0, 10]");
  }
}

NetworkExtractor::NetworkExtractor(const classify::Model& model, const ExtractOptions& options)
    : options_(options), classifier_(model) {
  options_.Check();
}

void NetworkExtractor::Extract(const raster::Image& input, double input_gsd_m, ExtractResult* r) {
  SURVEY_CHECK(r != nullptr);
  auto t = std::chrono::steady_clock::now();
  r->scale =
      options_.work_gsd_m > 0.0 && input_gsd_m > 0.0
          ? std::max(1, static_cast<int>(std::floor(options_.work_gsd_m / input_gsd_m + 0.05)))
          : 1;
  const raster::Image image = raster::ReduceImage(input, r->scale);
  const double gsd_m = input_gsd_m * r->scale;
  classifier_.Classify(image, gsd_m, &r->labels);
  r->times.classify_ms = MsSince(&t);
  r->filter = roads::FilterRoads(r->labels, gsd_m, options_.filter);
  r->times.filter_ms = MsSince(&t);
  r->skeleton = roads::Thin(r->filter.road_mask);
  r->times.thin_ms = MsSince(&t);
  cv::Mat& distance = distance_;  // kept: a fresh frame-sized buffer is page faults
  roads::ChamferDistance(r->filter.road_mask, &distance);
  r->graph = roads::BuildRoadGraph(r->skeleton);
  roads::SpurRule spurs;
  spurs.min_length_px = options_.spur_length_m / gsd_m;
  spurs.min_width_px = options_.min_road_width_m / gsd_m;
  spurs.max_narrow_length_px = options_.narrow_spur_length_m / gsd_m;
  const double min_isolated_px = options_.min_isolated_length_m / gsd_m;
  roads::PruneSpurs(&r->graph, distance, spurs, min_isolated_px);
  r->join = roads::JoinReport();
  if (options_.join_branches) r->join = roads::JoinBranches(&r->graph, gsd_m, options_.join);
  if (options_.junction_merge_widths > 0.0 &&
      roads::MergeCloseJunctions(&r->graph, distance, options_.junction_merge_widths) > 0) {
    // Merging can leave spurs and degree-2 nodes: prune again.
    roads::PruneSpurs(&r->graph, distance, spurs, min_isolated_px);
  }
  r->times.graph_ms = MsSince(&t);
  // Without georeferencing, a metric frame with north up the image
  // (in working pixels; the input's are scale times smaller).
  raster::GeoTransform pixel_frame;
  pixel_frame.gt = {0.0, gsd_m, 0.0, 0.0, 0.0, -gsd_m};
  const raster::GeoTransform& map_from_pixel =
      image.georef.valid ? image.georef.map_from_pixel : pixel_frame;
  r->network = DescribeNetwork(r->graph,
                               distance,
                               map_from_pixel,
                               gsd_m,
                               options_.describe,
                               image.georef.valid && image.georef.IsGeographic());
  if (r->scale > 1) ToInputPixels(r->scale, &r->network);
  r->times.describe_ms = MsSince(&t);
}

std::string NetworkToGeoJson(const RoadNetwork& network, const raster::GeoRef& georef) {
  std::unique_ptr<raster::CrsTransform> to_wgs84;
  if (georef.valid)
    to_wgs84 = std::make_unique<raster::CrsTransform>(georef.crs_wkt, raster::Wgs84Wkt());
  auto coords = [&](JsonWriter& w, cv::Point2d map, cv::Point2d px) {
    double x = map.x, y = map.y;
    if (to_wgs84) {
      to_wgs84->Transform(&x, &y);
    } else {
      x = px.x;
      y = px.y;
    }
    w.BeginArray().Double(x, 12).Double(y, 12).EndArray();
  };
  JsonWriter w(0);  // compact: coordinates dominate
  w.BeginObject();
  w.Key("type").String("FeatureCollection");
  if (!to_wgs84) {
    w.Key("crs").BeginObject().Key("type").String("name");
    w.Key("properties").BeginObject().Key("name").String("survey:pixel").EndObject().EndObject();
  }
  w.Key("features").BeginArray();
  for (const Intersection& in : network.intersections) {
    w.BeginObject().Key("type").String("Feature");
    w.Key("properties").BeginObject();
    w.Key("kind").String("intersection");
    w.Key("id").Int(in.id);
    w.Key("n_branches").Int(in.n_branches);
    w.Key("branch_azimuths_deg").DoubleArray(in.branch_azimuths_deg, 6);
    w.Key("angle_gaps_deg").DoubleArray(in.angle_gaps_deg, 6);
    w.Key("branch_widths_m").DoubleArray(in.branch_widths_m, 4);
    std::vector<double> roads(in.road_ids.begin(), in.road_ids.end());
    w.Key("road_ids").DoubleArray(roads, 10);
    w.Key("x_px").Double(in.position_px.x, 7).Key("y_px").Double(in.position_px.y, 7);
    w.EndObject();
    w.Key("geometry").BeginObject().Key("type").String("Point").Key("coordinates");
    coords(w, in.position_map, in.position_px);
    w.EndObject().EndObject();
  }
  for (const Road& r : network.roads) {
    w.BeginObject().Key("type").String("Feature");
    w.Key("properties").BeginObject();
    w.Key("kind").String("road");
    w.Key("id").Int(r.id);
    w.Key("width_m").Double(r.width_m, 4);
    w.Key("length_m").Double(r.length_m, 6);
    std::vector<double> ids;
    if (r.from_intersection >= 0) ids.push_back(r.from_intersection);
    if (r.to_intersection >= 0) ids.push_back(r.to_intersection);
    w.Key("intersection_ids").DoubleArray(ids, 10);
    w.Key("n_intersections").Int(static_cast<int64_t>(ids.size()));
    // Spline nodes (the descriptor's [X, Y, Z]_s) as [lon, lat] pairs.
    w.Key("nodes").BeginArray();
    for (size_t i = 0; i < r.nodes_map.size(); ++i) coords(w, r.nodes_map[i], r.nodes_px[i]);
    w.EndArray();
    w.EndObject();
    w.Key("geometry").BeginObject().Key("type").String("LineString").Key("coordinates");
    w.BeginArray();
    for (size_t i = 0; i < r.centreline_map.size(); ++i)
      coords(w, r.centreline_map[i], r.centreline_px[i]);
    w.EndArray();
    w.EndObject().EndObject();
  }
  w.EndArray();
  w.EndObject();
  return w.str() + "\n";
}

}  // namespace survey::features
