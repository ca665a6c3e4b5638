// Evaluation of extracted road features against truth: junction detection
// (junctions.h), centreline completeness/correctness/quality (Wiedemann,
// centrelines.h) and APLS (apls.h), as one report.
//
// Inputs are read as WGS84 (vector_io.h) and projected into one local ENU
// frame (geometry.h) whose origin is the centre of the longitude/latitude
// bounding box of all truth and predicted coordinates, longitudes taken
// within 180 deg of their median (so data across the antimeridian is boxed
// where it is). One tangent plane holds only a region: every coordinate must
// lie within kMaxFrameRadiusM of the origin (there the plane's scale error
// is 1.2e-4, 12 cm per km), else EvaluateFiles refuses the input, naming the
// feature farthest from the median. Truth junctions come from a junction file,
// or are derived from the truth centrelines (road_graph.h: graph snapped at
// graph_snap_m, nodes of degree >= 3, branch azimuths over branch_length_m).
// Azimuths of a junction file are compared as given; derived ones are from
// true north (the synthetic scenes of `survey synth` give grid north of
// their UTM zone, which differs by the meridian convergence, about 1 deg
// there).
#pragma once

#include <string>
#include <vector>

#include "survey/eval/apls.h"
#include "survey/eval/centrelines.h"
#include "survey/eval/geometry.h"
#include "survey/eval/junctions.h"
#include "survey/eval/road_graph.h"

namespace survey::eval {

// Largest distance of an input coordinate from the frame origin, metres.
inline constexpr double kMaxFrameRadiusM = 100e3;

struct EvaluationOptions {
  JunctionMatchOptions junctions;
  CentrelineOptions centrelines;
  AplsOptions apls;
  double graph_snap_m = 1.0;      // (0, 10]: merge distance when building graphs
  double branch_length_m = 10.0;  // (0, 100]: azimuth chord of derived branches
  // Also derive the predicted junctions from the predicted centrelines
  // (instead of reading the prediction's points).
  bool pred_junctions_from_lines = false;

  void Check() const;  // throws OptionError naming the option and its range
};

// Inputs in the local frame.
struct EvaluationInputs {
  std::vector<Polyline> truth_lines;
  std::vector<Polyline> pred_lines;
  std::vector<Junction> truth_junctions;  // used if truth_junctions_given
  bool truth_junctions_given = false;     // else derived from truth_lines
  std::vector<Junction> pred_junctions;   // ignored if pred_junctions_from_lines
};

struct EvaluationReport {
  JunctionScores junctions;
  CentrelineScores centrelines;
  AplsScores apls;
  std::string truth_junction_source;  // "file" or "derived"
  std::string pred_junction_source;   // "file" or "derived"
  int truth_graph_nodes = 0, truth_graph_edges = 0;
  int pred_graph_nodes = 0, pred_graph_edges = 0;  // the graphs APLS scored
  int truth_removed_duplicates = 0, pred_removed_duplicates = 0;
  // Set by EvaluateFiles.
  std::string truth_path, pred_path, truth_junctions_path;
  int truth_lines = 0, pred_lines = 0;
  int ignored_features = 0;  // features of other geometry types, all files
  double frame_origin_lon_deg = 0.0, frame_origin_lat_deg = 0.0;

  // {"junctions": {...}, "centrelines": {...}, "apls": {...},
  //  "parameters": {...}, "inputs": {...}}; NaN (undefined) values are null.
  std::string ToJson(const EvaluationOptions& options, int indent = 2) const;
};

// Throws OptionError on bad options, InputError if the truth has no
// centreline of positive length.
EvaluationReport Evaluate(const EvaluationInputs& inputs, const EvaluationOptions& options);

struct EvaluationFiles {
  std::string pred;             // predicted features: lines and junction points
  std::string truth;            // truth centrelines (points ignored)
  std::string truth_junctions;  // optional truth junction points ("" = derive)
};

// Reads, projects and evaluates. Throws InputError for a missing or unreadable
// file, a truth file without lines, a junction file without points, or inputs
// farther than kMaxFrameRadiusM from the frame origin;
// OptionError on bad options.
EvaluationReport EvaluateFiles(const EvaluationFiles& files, const EvaluationOptions& options);

}  // namespace survey::eval
