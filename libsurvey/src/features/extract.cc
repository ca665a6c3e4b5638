#include "survey/features/extract.h"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <memory>

#include "survey/raster/reduce.h"
#include "survey/roads/distance.h"
#include "survey/roads/thinning.h"
#include "survey/util/elapsed.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

namespace survey::features {
namespace {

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

void WriteOptionsJson(const ExtractOptions& o, JsonWriter* json) {
  JsonWriter& w = *json;
  w.BeginObject();
  w.Key("work_gsd_m").Double(o.work_gsd_m);
  const roads::FilterOptions& f = o.filter;
  w.Key("filter").BeginObject();
  w.Key("min_area_m2").Double(f.min_area_m2).Key("min_aspect_ratio").Double(f.min_aspect_ratio);
  w.Key("max_road_ratio")
      .Double(f.max_road_ratio)
      .Key("max_road_width_m")
      .Double(f.max_road_width_m);
  w.Key("close_m").Double(f.close_m).Key("blob_close_m").Double(f.blob_close_m);
  w.Key("blob_margin_m").Double(f.blob_margin_m).Key("glare_ring_m").Double(f.glare_ring_m);
  w.Key("max_hole_m2").Double(f.max_hole_m2);
  w.Key("glare_water_fraction").Double(f.glare_water_fraction);
  w.Key("glare_max_area_m2").Double(f.glare_max_area_m2);
  const roads::StripOptions& s = f.strips;
  w.Key("strips").BeginObject();
  w.Key("orientations").Int(s.orientations).Key("line_m").Double(s.line_m);
  w.Key("edge_fractions").DoubleArray(s.edge_fractions);
  w.Key("clean_fraction").Double(s.clean_fraction);
  w.Key("min_width_m").Double(s.min_width_m).Key("max_width_m").Double(s.max_width_m);
  w.Key("min_length_m").Double(s.min_length_m).Key("min_elongation").Double(s.min_elongation);
  w.EndObject().EndObject();
  w.Key("spur_length_m").Double(o.spur_length_m);
  w.Key("min_road_width_m").Double(o.min_road_width_m);
  w.Key("narrow_spur_length_m").Double(o.narrow_spur_length_m);
  w.Key("lane_width_m").Double(o.lane_width_m);
  w.Key("min_isolated_length_m").Double(o.min_isolated_length_m);
  w.Key("join_branches").Bool(o.join_branches);
  const roads::JoinOptions& j = o.join;
  w.Key("join").BeginObject();
  w.Key("fit_length_m").Double(j.fit_length_m).Key("search_length_m").Double(j.search_length_m);
  w.Key("search_half_width_m").Double(j.search_half_width_m);
  w.Key("tee_length_m").Double(j.tee_length_m).Key("tee_half_width_m").Double(j.tee_half_width_m);
  w.Key("tee_min_angle_deg").Double(j.tee_min_angle_deg);
  w.EndObject();
  if (o.teach.enabled) {
    const TeachOptions& t = o.teach;
    w.Key("teach").BeginObject();
    w.Key("rounds").Int(t.rounds).Key("min_width_m").Double(t.min_width_m);
    w.Key("max_width_m").Double(t.max_width_m).Key("min_length_m").Double(t.min_length_m);
    w.Key("far_m").Double(t.far_m).Key("min_road_fraction").Double(t.min_road_fraction);
    w.Key("relevance").Double(t.adapt.relevance).Key("max_shift").Double(t.adapt.max_shift);
    w.Key("samples").Int(t.adapt.max_samples);
    // Only with self-training, so the bounded EM teacher's record is as it was.
    if (t.retrain) w.Key("retrain").Bool(true).Key("retrain_samples").Int(t.retrain_samples);
    w.EndObject();
  }
  w.Key("junction_merge_widths").Double(o.junction_merge_widths);
  w.Key("crossing_merge_widths").Double(o.crossing_merge_widths);
  const DescribeOptions& d = o.describe;
  w.Key("describe").BeginObject();
  w.Key("azimuth_from_m").Double(d.azimuth_from_m).Key("azimuth_to_m").Double(d.azimuth_to_m);
  w.Key("correct_junctions").Bool(d.correct_junctions);
  w.Key("max_correction_m").Double(d.max_correction_m);
  const roads::SplineOptions& sp = d.spline;
  w.Key("spline").BeginObject();
  w.Key("knot_spacing_m").Double(sp.knot_spacing_m).Key("smoothing").Double(sp.smoothing);
  w.Key("sample_spacing_m").Double(sp.sample_spacing_m);
  w.Key("node_turn_deg").Double(sp.node_turn_deg);
  w.Key("max_node_spacing_m").Double(sp.max_node_spacing_m);
  w.EndObject().EndObject();
  w.EndObject();
}

int WorkingScale(const ExtractOptions& options, double input_gsd_m) {
  return options.work_gsd_m > 0.0 && input_gsd_m > 0.0
             ? std::max(1, static_cast<int>(std::floor(options.work_gsd_m / input_gsd_m + 0.05)))
             : 1;
}

int TileAlignment(const ExtractOptions& options, double input_gsd_m) {
  return 32 * WorkingScale(options, input_gsd_m);
}

void ExtractOptions::Check() const {
  if (!(work_gsd_m >= 0.0 && work_gsd_m <= 10.0)) {
    throw OptionError(StrCat("work_gsd_m must be in [0, 10], got ", work_gsd_m));
  }
  filter.Check();
  describe.Check();
  join.Check();
  if (teach.enabled) teach.Check();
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
  if (!(lane_width_m >= 0.0 && lane_width_m <= 50.0)) {
    throw OptionError(StrCat("lane_width_m must be in [0, 50], got ", lane_width_m));
  }
  if (!(min_isolated_length_m >= 0.0 && min_isolated_length_m <= 1000.0)) {
    throw OptionError("min_isolated_length_m must be in [0, 1000]");
  }
  if (!(junction_merge_widths >= 0.0 && junction_merge_widths <= 10.0)) {
    throw OptionError("junction_merge_widths must be in [0, 10]");
  }
  if (!(crossing_merge_widths >= 0.0 && crossing_merge_widths <= 10.0)) {
    throw OptionError("crossing_merge_widths must be in [0, 10]");
  }
}

NetworkExtractor::NetworkExtractor(const classify::Model& model, const ExtractOptions& options)
    : options_(options), classifier_(model) {
  options_.Check();
}

void NetworkExtractor::Extract(const raster::Image& input, double input_gsd_m, ExtractResult* r) {
  SURVEY_CHECK(r != nullptr);
  auto t = std::chrono::steady_clock::now();
  r->scale = WorkingScale(options_, input_gsd_m);
  const raster::Image image = raster::ReduceImage(input, r->scale);
  const double gsd_m = input_gsd_m * r->scale;
  r->teach = TeachReport();
  if (options_.teach.enabled) {
    const classify::Model taught = TeachFromStructure(
        classifier_.model(), image, gsd_m, options_.filter, options_.teach, &r->teach);
    if (r->teach.applied) {
      classify::ImageClassifier(taught).Classify(image, gsd_m, &r->labels);
    } else {
      classifier_.Classify(image, gsd_m, &r->labels);
    }
  } else {
    classifier_.Classify(image, gsd_m, &r->labels);
  }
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
  spurs.lane_width_px = options_.lane_width_m / gsd_m;
  const double min_isolated_px = options_.min_isolated_length_m / gsd_m;
  roads::PruneSpurs(&r->graph, distance, spurs, min_isolated_px);
  r->join = roads::JoinReport();
  if (options_.join_branches) r->join = roads::JoinBranches(&r->graph, gsd_m, options_.join);
  if (options_.junction_merge_widths > 0.0) {
    roads::MergeCloseJunctions(
        &r->graph, distance, options_.junction_merge_widths, options_.crossing_merge_widths);
  }
  // Joining and merging can leave spurs and degree-2 nodes: prune again,
  // always (pruning only when something merged somewhere made every
  // junction depend on the whole image, and a tile's result on the tiling).
  roads::PruneSpurs(&r->graph, distance, spurs, min_isolated_px);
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
