#include "survey/eval/evaluate.h"

#include <GeographicLib/Geodesic.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "survey/eval/vector_io.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

namespace survey::eval {
namespace {

// A coordinate of an input with the file and feature it came from.
struct InputPoint {
  const std::string* path;
  int64_t fid;
  LonLat lonlat_deg;
};

// `lon` moved by a multiple of 360 into [ref - 180, ref + 180].
double Unwrap(double lon, double ref) { return ref + std::remainder(lon - ref, 360.0); }

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double DistanceM(double lon1, double lat1, double lon2, double lat2) {
  double s12 = 0.0;
  GeographicLib::Geodesic::WGS84().Inverse(lat1, lon1, lat2, lon2, s12);
  return s12;
}

// The frame origin (evaluate.h): the centre of the bounding box of `points`
// with longitudes taken within 180 deg of their median, so that data across
// the antimeridian has a box around it, not around the globe. Throws
// InputError naming the outlying feature if a point lies farther than
// kMaxFrameRadiusM from the origin.
LonLat FrameOrigin(const std::vector<InputPoint>& points) {
  SURVEY_CHECK(!points.empty());
  const double ref = points.front().lonlat_deg.x();
  std::vector<double> lons, lats;
  for (const InputPoint& p : points) {
    lons.push_back(Unwrap(p.lonlat_deg.x(), ref));
    lats.push_back(p.lonlat_deg.y());
  }
  const double lon_median = Median(lons), lat_median = Median(lats);
  double lon0 = std::numeric_limits<double>::infinity(), lon1 = -lon0;
  double lat0 = lon0, lat1 = -lon0;
  for (const InputPoint& p : points) {
    const double lon = Unwrap(p.lonlat_deg.x(), lon_median);
    lon0 = std::min(lon0, lon);
    lon1 = std::max(lon1, lon);
    lat0 = std::min(lat0, p.lonlat_deg.y());
    lat1 = std::max(lat1, p.lonlat_deg.y());
  }
  const LonLat origin(std::remainder(0.5 * (lon0 + lon1), 360.0), 0.5 * (lat0 + lat1));
  double farthest = 0.0;
  for (const InputPoint& p : points) {
    farthest =
        std::max(farthest, DistanceM(origin.x(), origin.y(), p.lonlat_deg.x(), p.lonlat_deg.y()));
  }
  if (farthest <= kMaxFrameRadiusM) return origin;
  // Name the point farthest from the median: with one stray feature, that is
  // the stray one.
  const InputPoint* stray = &points.front();
  double stray_m = -1.0;
  for (const InputPoint& p : points) {
    const double d = DistanceM(lon_median, lat_median, p.lonlat_deg.x(), p.lonlat_deg.y());
    if (d > stray_m) {
      stray_m = d;
      stray = &p;
    }
  }
  throw InputError(StrCat(*stray->path,
                          ": feature ",
                          stray->fid,
                          " at (",
                          stray->lonlat_deg.x(),
                          ", ",
                          stray->lonlat_deg.y(),
                          ") is ",
                          std::llround(stray_m / 1000.0),
                          " km from the median of the inputs: eval scores in one tangent plane, "
                          "so all inputs must lie within ",
                          kMaxFrameRadiusM / 1000.0,
                          " km of its centre (evaluate each region on its own)"));
}

}  // namespace

void EvaluationOptions::Check() const {
  junctions.Check();
  centrelines.Check();
  apls.Check();
  if (!(graph_snap_m > 0.0 && graph_snap_m <= 10.0)) {
    throw OptionError(StrCat("--graph-snap-m must be in (0, 10] m, got ", graph_snap_m));
  }
  if (!(branch_length_m > 0.0 && branch_length_m <= 100.0)) {
    throw OptionError(StrCat("--branch-length-m must be in (0, 100] m, got ", branch_length_m));
  }
}

EvaluationReport Evaluate(const EvaluationInputs& in, const EvaluationOptions& options) {
  options.Check();
  double truth_length = 0.0;
  for (const Polyline& l : in.truth_lines) truth_length += PolylineLength(l);
  if (!(truth_length > 0.0)) throw InputError("the truth has no centreline of positive length");

  EvaluationReport r;
  // Junctions are derived from graphs with every edge; APLS scores graphs
  // whose duplicate edges are handled as options.apls.duplicates says.
  const RoadGraph truth_graph = BuildRoadGraph(in.truth_lines, options.graph_snap_m);
  const RoadGraph pred_graph = BuildRoadGraph(in.pred_lines, options.graph_snap_m);
  const bool same_graphs = options.apls.duplicates == DuplicateEdges::kKeepAll;
  const RoadGraph truth_apls =
      same_graphs ? RoadGraph{}
                  : BuildRoadGraph(in.truth_lines, options.graph_snap_m, options.apls.duplicates);
  const RoadGraph pred_apls =
      same_graphs ? RoadGraph{}
                  : BuildRoadGraph(in.pred_lines, options.graph_snap_m, options.apls.duplicates);
  const RoadGraph& truth_scored = same_graphs ? truth_graph : truth_apls;
  const RoadGraph& pred_scored = same_graphs ? pred_graph : pred_apls;
  r.truth_graph_nodes = static_cast<int>(truth_scored.nodes_m.size());
  r.truth_graph_edges = static_cast<int>(truth_scored.edges.size());
  r.pred_graph_nodes = static_cast<int>(pred_scored.nodes_m.size());
  r.pred_graph_edges = static_cast<int>(pred_scored.edges.size());
  r.truth_removed_duplicates = truth_scored.removed_duplicates;
  r.pred_removed_duplicates = pred_scored.removed_duplicates;

  std::vector<Junction> derived_truth, derived_pred;
  if (!in.truth_junctions_given)
    derived_truth = DeriveJunctions(truth_graph, options.branch_length_m);
  if (options.pred_junctions_from_lines) {
    derived_pred = DeriveJunctions(pred_graph, options.branch_length_m);
  }
  r.truth_junction_source = in.truth_junctions_given ? "file" : "derived";
  r.pred_junction_source = options.pred_junctions_from_lines ? "derived" : "file";
  r.junctions = ScoreJunctions(in.truth_junctions_given ? in.truth_junctions : derived_truth,
                               options.pred_junctions_from_lines ? derived_pred : in.pred_junctions,
                               options.junctions);
  r.centrelines = ScoreCentrelines(in.truth_lines, in.pred_lines, options.centrelines);
  r.apls = ComputeApls(truth_scored, pred_scored, options.apls);
  return r;
}

EvaluationReport EvaluateFiles(const EvaluationFiles& files, const EvaluationOptions& options) {
  options.Check();
  const VectorFeatures truth = ReadVectorFeatures(files.truth);
  const VectorFeatures pred = ReadVectorFeatures(files.pred);
  VectorFeatures junctions;
  if (!files.truth_junctions.empty()) {
    junctions = ReadVectorFeatures(files.truth_junctions);
    if (junctions.points.empty()) {
      throw InputError(StrCat(files.truth_junctions, ": no point features (truth junctions)"));
    }
  }
  if (truth.lines.empty()) {
    throw InputError(StrCat(files.truth, ": no line features (truth centrelines)"));
  }

  // Frame origin: centre of the bounding box of all centreline and junction
  // coordinates.
  std::vector<InputPoint> points;
  const std::pair<const VectorFeatures*, const std::string*> all[] = {
      {&truth, &files.truth}, {&pred, &files.pred}, {&junctions, &files.truth_junctions}};
  for (const auto& [f, path] : all) {
    for (size_t i = 0; i < f->lines.size(); ++i) {
      for (const LonLat& p : f->lines[i]) points.push_back({path, f->line_fids[i], p});
    }
    for (size_t i = 0; i < f->points.size(); ++i) {
      points.push_back({path, f->point_fids[i], f->points[i].lonlat_deg});
    }
  }
  const LonLat origin = FrameOrigin(points);
  const LocalFrame frame(origin.x(), origin.y());

  auto project_lines = [&](const VectorFeatures& f) {
    std::vector<Polyline> out;
    for (const auto& line : f.lines) {
      Polyline p;
      for (const LonLat& q : line) p.push_back(frame.EnuFromLonLat(q.x(), q.y()));
      out.push_back(std::move(p));
    }
    return out;
  };
  auto project_points = [&](const VectorFeatures& f) {
    std::vector<Junction> out;
    for (const JunctionRecord& r : f.points) {
      Junction j;
      j.position_m = frame.EnuFromLonLat(r.lonlat_deg.x(), r.lonlat_deg.y());
      j.n_branches = r.n_branches;
      j.branch_azimuths_deg = r.branch_azimuths_deg;
      out.push_back(std::move(j));
    }
    return out;
  };
  EvaluationInputs in;
  in.truth_lines = project_lines(truth);
  in.pred_lines = project_lines(pred);
  in.pred_junctions = project_points(pred);
  in.truth_junctions_given = !files.truth_junctions.empty();
  if (in.truth_junctions_given) in.truth_junctions = project_points(junctions);

  EvaluationReport r;
  try {
    r = Evaluate(in, options);
  } catch (const InputError& e) {
    throw InputError(StrCat(files.truth, ": ", e.what()));
  }
  r.truth_path = files.truth;
  r.pred_path = files.pred;
  r.truth_junctions_path = files.truth_junctions;
  r.truth_lines = static_cast<int>(truth.lines.size());
  r.pred_lines = static_cast<int>(pred.lines.size());
  r.ignored_features = truth.ignored_features + pred.ignored_features + junctions.ignored_features;
  r.frame_origin_lon_deg = origin.x();
  r.frame_origin_lat_deg = origin.y();
  return r;
}

std::string EvaluationReport::ToJson(const EvaluationOptions& o, int indent) const {
  JsonWriter w(indent);
  w.BeginObject();
  const JunctionScores& j = junctions;
  w.Key("junctions").BeginObject();
  w.Key("truth_source").String(truth_junction_source);
  w.Key("pred_source").String(pred_junction_source);
  w.Key("truth_count").Int(j.truth_count);
  w.Key("pred_count").Int(j.pred_count);
  w.Key("matched").Int(j.matched);
  w.Key("precision").Double(j.precision);
  w.Key("recall").Double(j.recall);
  w.Key("f1").Double(j.f1);
  w.Key("branch_count_pairs").Int(j.branch_count_pairs);
  w.Key("branch_count_agreement").Double(j.branch_count_agreement);
  w.Key("median_position_error_m").Double(j.median_position_error_m);
  w.Key("mean_position_error_m").Double(j.mean_position_error_m);
  w.Key("azimuth_pairs").Int(j.azimuth_pairs);
  w.Key("azimuth_branches").Int(j.azimuth_branches);
  w.Key("median_azimuth_error_deg").Double(j.median_azimuth_error_deg);
  w.Key("mean_azimuth_error_deg").Double(j.mean_azimuth_error_deg);
  w.Key("azimuth_within_tolerance").Double(j.azimuth_within_tolerance);
  w.EndObject();

  const CentrelineScores& c = centrelines;
  w.Key("centrelines").BeginObject();
  w.Key("truth_length_m").Double(c.truth_length_m);
  w.Key("pred_length_m").Double(c.pred_length_m);
  w.Key("matched_truth_length_m").Double(c.matched_truth_length_m);
  w.Key("matched_pred_length_m").Double(c.matched_pred_length_m);
  w.Key("completeness").Double(c.completeness);
  w.Key("correctness").Double(c.correctness);
  w.Key("quality").Double(c.quality);
  w.Key("rms_m").Double(c.rms_m);
  w.EndObject();

  w.Key("apls").BeginObject();
  w.Key("apls").Double(apls.apls);
  w.Key("gt_to_prop").Double(apls.gt_to_prop.score);
  w.Key("prop_to_gt").Double(apls.prop_to_gt.score);
  w.Key("control_points_gt").Int(apls.gt_to_prop.control_points);
  w.Key("control_points_prop").Int(apls.prop_to_gt.control_points);
  w.Key("snapped_gt").Int(apls.gt_to_prop.snapped);
  w.Key("snapped_prop").Int(apls.prop_to_gt.snapped);
  w.Key("paths_gt_to_prop").Int(apls.gt_to_prop.paths);
  w.Key("paths_prop_to_gt").Int(apls.prop_to_gt.paths);
  w.Key("sampled").Bool(apls.gt_to_prop.sampled || apls.prop_to_gt.sampled);
  w.Key("graph_nodes_gt").Int(truth_graph_nodes);
  w.Key("graph_edges_gt").Int(truth_graph_edges);
  w.Key("graph_nodes_prop").Int(pred_graph_nodes);
  w.Key("graph_edges_prop").Int(pred_graph_edges);
  w.Key("removed_duplicates_gt").Int(truth_removed_duplicates);
  w.Key("removed_duplicates_prop").Int(pred_removed_duplicates);
  w.EndObject();

  w.Key("parameters").BeginObject();
  w.Key("junction_radius_m").Double(o.junctions.radius_m);
  w.Key("azimuth_tolerance_deg").Double(o.junctions.azimuth_tolerance_deg);
  w.Key("buffer_m").Double(o.centrelines.buffer_m);
  w.Key("sample_step_m").Double(o.centrelines.step_m);
  w.Key("graph_snap_m").Double(o.graph_snap_m);
  w.Key("branch_length_m").Double(o.branch_length_m);
  w.Key("apls_spacing_m").Double(o.apls.spacing_m);
  w.Key("apls_snap_m").Double(o.apls.snap_m);
  w.Key("apls_min_path_m").Double(o.apls.min_path_m);
  w.Key("apls_max_points").Int(o.apls.max_control_points);
  w.Key("apls_duplicates").String(DuplicateEdgesName(o.apls.duplicates));
  w.EndObject();

  w.Key("inputs").BeginObject();
  w.Key("truth").String(truth_path);
  w.Key("pred").String(pred_path);
  if (truth_junctions_path.empty()) {
    w.Key("truth_junctions").Null();
  } else {
    w.Key("truth_junctions").String(truth_junctions_path);
  }
  w.Key("truth_lines").Int(truth_lines);
  w.Key("pred_lines").Int(pred_lines);
  w.Key("ignored_features").Int(ignored_features);
  w.Key("frame_origin_lon_deg").Double(frame_origin_lon_deg, 12);
  w.Key("frame_origin_lat_deg").Double(frame_origin_lat_deg, 12);
  w.EndObject();
  w.EndObject();
  return w.str();
}

}  // namespace survey::eval
