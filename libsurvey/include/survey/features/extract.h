// The extraction core, one for satellite tiles and camera frames: image ->
// classification (classify) -> road filtering, thinning, road graph, spur
// pruning, extrapolation joining, junction-cluster merging (roads) ->
// B-spline centrelines, junction correction and descriptors (network.h).
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "survey/classify/classifier.h"
#include "survey/features/network.h"
#include "survey/features/teach.h"
#include "survey/raster/raster.h"
#include "survey/roads/filter.h"
#include "survey/roads/graph.h"
#include "survey/roads/join.h"
#include "survey/util/json_writer.h"

namespace survey::features {

struct ExtractOptions {
  // Working resolution: imagery finer than this is block-reduced by the
  // integer factor floor(work_gsd_m / GSD + 0.05) (a geodesic GSD of 0.5001 m
  // still halves at 1 m) before classification, so every
  // stage runs on pixels of about work_gsd_m (0.5 m imagery at 1 m, 0.3 m at
  // 0.9 m): 4-9 times fewer pixels, and the metric thresholds and the
  // model's Gabor wavelengths hold as they are. 0 = always the input's GSD.
  // Off by default: at 1 m the synthetic floors of Extract.SyntheticAccuracy
  // Floors fail on 0.5 m scenes (junction precision and azimuth error;
  // BENCHMARKS.md has the figures).
  double work_gsd_m = 0.0;
  roads::FilterOptions filter;
  // End branches reaching less than this beyond the road they leave are
  // pruned, and narrower ones (driveways, footpaths) reaching less than
  // narrow_spur_length_m (roads::SpurRule). The 60 m was chosen on the
  // Joplin street truth (tests/data; figures in BENCHMARKS.md): driveways
  // under trees trace as long narrow dead ends. A real dead-end street
  // narrower than 4 m and shorter than 60 m is lost with it.
  double spur_length_m = 10.0;
  double min_road_width_m = 4.0;
  double narrow_spur_length_m = 60.0;
  // Dead ends of any length with a median width under this are pruned too
  // (roads::SpurRule::lane_width_px): one traffic lane is about 3 m, and a
  // dead end narrower than that over most of its length is a driveway or
  // tree line traced into the yards, a bridge to a stub or a railway's
  // ballast strip. On the Joplin street truth (tests/data, BENCHMARKS.md) it
  // removed 3 (2009) and 2 (2011) false junctions and no true one; 2.5-3.5 m
  // gave the same; the sample scene and Vegas did not move. 0 = off.
  double lane_width_m = 3.0;
  double min_isolated_length_m = 25.0;  // isolated pieces shorter than this too
  roads::JoinOptions join;
  bool join_branches = true;
  // Junctions joined by a branch shorter than this many road widths merge.
  double junction_merge_widths = 1.0;
  // Split crossings (roads::MergeCloseJunctions) merge up to this many; 0 = off.
  double crossing_merge_widths = 2.0;
  DescribeOptions describe;
  // Structure as a teacher (teach.h): per image, the model is re-estimated
  // from the road-shaped components of its own classification before the
  // classification the rest uses. Off by default.
  TeachOptions teach;

  void Check() const;  // throws OptionError
};

// The working resolution's reduction factor for imagery of `input_gsd_m`
// (ExtractOptions::work_gsd_m; 1 when off).
int WorkingScale(const ExtractOptions& options, double input_gsd_m);

// Tiles whose windows start on multiples of this many input pixels get, away
// from their borders, the features (so the classes) of the whole image: the
// classifier's pyramid decimates by up to 16 (a 16 m wavelength at 0.3 m),
// 32 leaves one level spare, times the working resolution's factor.
int TileAlignment(const ExtractOptions& options, double input_gsd_m);

// Every option above as one JSON object (nested as the structs are), e.g.
// for a survey's recorded extraction parameters ("teach" only when enabled,
// so the parameters of a survey without it are as before).
void WriteOptionsJson(const ExtractOptions& options, JsonWriter* json);

// Wall time of each stage of one Extract call, milliseconds.
struct StageTimes {
  double classify_ms = 0, filter_ms = 0, thin_ms = 0, graph_ms = 0, describe_ms = 0;
  double total_ms() const { return classify_ms + filter_ms + thin_ms + graph_ms + describe_ms; }
};

// The stage rasters (labels, filter, skeleton, graph pixels, join regions)
// are at the working resolution, `scale` times coarser than the input; the
// network's pixel coordinates are the input's.
struct ExtractResult {
  int scale = 1;               // input pixels per working pixel, per axis
  cv::Mat labels;              // classifier output (classes.h codes)
  roads::FilterResult filter;  // road mask, corrected labels, components
  cv::Mat skeleton;            // CV_8UC1, 255 on the thinned road mask
  roads::RoadGraph graph;      // pruned, joined, junction clusters merged
  roads::JoinReport join;      // search regions and bridges (Fig. 5)
  RoadNetwork network;
  StageTimes times;   // classify_ms includes the teaching rounds
  TeachReport teach;  // ExtractOptions::teach; empty when off
};

// Not thread-safe (keeps buffers): one per thread.
class NetworkExtractor {
 public:
  // Throws OptionError for bad options, IncompatibleError for a bad model.
  NetworkExtractor(const classify::Model& model, const ExtractOptions& options);

  // Throws IncompatibleError if the image's band layout is not the model's.
  void Extract(const raster::Image& image, double gsd_m, ExtractResult* result);

 private:
  ExtractOptions options_;
  classify::ImageClassifier classifier_;
  cv::Mat distance_;  // per frame: distance of road pixels to the background
};

// RFC 7946 GeoJSON of a network: Point features for intersections
// (properties id, n_branches, branch_azimuths_deg, angle_gaps_deg,
// branch_widths_m, road_ids) and LineString features for centrelines (id,
// width_m, length_m, intersection_ids), in WGS84 lon/lat when `georef` is
// valid, else in pixel coordinates (and then not RFC 7946: a "crs" member
// says so). Azimuths are relative to the map CRS's grid north.
std::string NetworkToGeoJson(const RoadNetwork& network, const raster::GeoRef& georef);

}  // namespace survey::features
