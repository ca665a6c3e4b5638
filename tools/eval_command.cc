// survey eval: scores extracted road features against truth (junctions,
// Wiedemann centreline measures, APLS) and prints a JSON report.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "survey/eval/evaluate.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {

CLI::App* AddEvalCommand(CLI::App& app, EvalOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Score predicted road features against truth; prints a JSON report.\n"
      "Inputs are vector files (GeoJSON, WGS84): --pred holds Point junctions (properties\n"
      "n_branches, branch_azimuths_deg) and LineString/MultiLineString centrelines; --truth\n"
      "holds centrelines; --truth-junctions, if given, holds truth junction points, else\n"
      "truth junctions are derived from the truth centrelines (graph with vertices and ends\n"
      "within --graph-snap-m merged; nodes of degree >= 3; branch azimuth = chord over the\n"
      "first --branch-length-m of each incident edge, clockwise from true north).\n"
      "Everything is computed in metres in a local east-north tangent plane.\n"
      "Definitions:\n"
      "  junctions: pairs within --junction-radius-m matched greedily by increasing distance,\n"
      "    one-to-one; precision = matched/predicted, recall = matched/truth, F1 = 2PR/(P+R);\n"
      "    branch_count_agreement = share of matched pairs with equal n_branches; position\n"
      "    error median/mean of matched distances; azimuth error: for pairs with equal\n"
      "    counts, both azimuth lists sorted and paired by the cyclic shift of least total\n"
      "    error, median/mean over branches; azimuth_within_tolerance = share of those pairs\n"
      "    whose largest branch error < --azimuth-tolerance-deg.\n"
      "  centrelines (Wiedemann et al. 1998, length form, buffer --buffer-m, lines sampled\n"
      "    every 0.5 m): completeness = truth length within the buffer of the prediction /\n"
      "    truth length; correctness = prediction length within the buffer of the truth /\n"
      "    prediction length; quality = matched prediction length / (prediction length +\n"
      "    unmatched truth length) = TP/(TP+FP+FN); rms_m = RMS distance of matched\n"
      "    prediction.\n"
      "  apls (CosmiQ apls.py): control points = graph nodes plus points at most\n"
      "    --apls-spacing-m apart along each edge; each is snapped onto the nearest edge of\n"
      "    the other graph if within --apls-snap-m; every ordered pair of control points\n"
      "    connected in the source graph with path length L >= --apls-min-path-m scores\n"
      "    1 - min(1, |L - L'|/L), L' the path between the snapped points in the other graph,\n"
      "    0 if either is unsnapped or no path exists; gt_to_prop and prop_to_gt are the\n"
      "    means over pairs, apls their harmonic mean (0 if either is 0). More than\n"
      "    --apls-max-points control points per graph are subsampled deterministically.\n"
      "    Edges of identical geometry (two lines through the same vertices): with\n"
      "    --apls-duplicates remove-all (default) every copy is removed, cutting the road,\n"
      "    as apls.py's create_edge_linestrings does (published APLS figures); keep-one\n"
      "    removes only the extra copies (the corrected behaviour); keep-all keeps them.\n"
      "Undefined values (0/0) are null. Exit 3 if a file is missing or unreadable, the\n"
      "truth has no centrelines, or a coordinate lies more than 100 km from the centre of\n"
      "the inputs (one tangent plane holds one region; data across the antimeridian is\n"
      "fine).");
  sub->add_option("--pred,-p", o->pred, "Predicted features (junction points and centrelines)")
      ->required();
  sub->add_option("--truth,-t", o->truth, "Truth centrelines")->required();
  sub->add_option("--truth-junctions,-j",
                  o->truth_junctions,
                  "Truth junction points (default: derived from --truth)");
  sub->add_option("--report", o->report, "Write the JSON report here ('-' = stdout, default)");
  auto& e = o->evaluation;
  sub->add_option("--junction-radius-m",
                  e.junctions.radius_m,
                  "Largest distance of a junction match, metres (0, 1000]")
      ->capture_default_str();
  sub->add_option("--azimuth-tolerance-deg",
                  e.junctions.azimuth_tolerance_deg,
                  "Branch azimuth tolerance, degrees (0, 180]")
      ->capture_default_str();
  sub->add_option("--buffer-m", e.centrelines.buffer_m, "Centreline buffer width, metres (0, 100]")
      ->capture_default_str();
  sub->add_option("--apls-spacing-m",
                  e.apls.spacing_m,
                  "APLS control point spacing along edges, metres (0, 10000]")
      ->capture_default_str();
  sub->add_option("--apls-snap-m",
                  e.apls.snap_m,
                  "APLS snap distance of control points onto the other graph, metres (0, 100]")
      ->capture_default_str();
  sub->add_option("--apls-min-path-m",
                  e.apls.min_path_m,
                  "APLS: shorter paths are not scored, metres [0, 10000]")
      ->capture_default_str();
  sub->add_option("--apls-max-points",
                  e.apls.max_control_points,
                  "APLS control points per graph before subsampling [2, 100000]")
      ->capture_default_str();
  sub->add_option("--apls-duplicates",
                  e.apls.duplicates,
                  "APLS: edges of identical geometry: remove-all (as the CosmiQ reference), "
                  "keep-one (corrected), keep-all")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, eval::DuplicateEdges>{
              {"remove-all", eval::DuplicateEdges::kRemoveAll},
              {"keep-one", eval::DuplicateEdges::kKeepOne},
              {"keep-all", eval::DuplicateEdges::kKeepAll}},
          CLI::ignore_case))
      ->default_str("remove-all");
  sub->add_option("--graph-snap-m",
                  e.graph_snap_m,
                  "Line ends and vertices closer than this are one graph node, metres (0, 10]")
      ->capture_default_str();
  sub->add_option("--branch-length-m",
                  e.branch_length_m,
                  "Length over which a derived branch's azimuth is measured, metres (0, 100]")
      ->capture_default_str();
  sub->add_flag("--pred-junctions-from-lines",
                e.pred_junctions_from_lines,
                "Derive the predicted junctions from the predicted centrelines, as for the truth");
  sub->add_flag("--quiet,-q", o->quiet, "No summary on stderr");
  return sub;
}

int RunEval(const EvalOptions& o) {
  o.evaluation.Check();
  CheckOutputsAreNotInputs(
      {{"--report", o.report}},
      {{"--pred", o.pred}, {"--truth", o.truth}, {"--truth-junctions", o.truth_junctions}});
  const auto t0 = std::chrono::steady_clock::now();
  eval::EvaluationFiles files;
  files.pred = o.pred;
  files.truth = o.truth;
  files.truth_junctions = o.truth_junctions;
  const eval::EvaluationReport report = eval::EvaluateFiles(files, o.evaluation);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string json = report.ToJson(o.evaluation, 2) + "\n";
  if (o.report.empty() || o.report == "-") {
    std::fwrite(json.data(), 1, json.size(), stdout);
  } else {
    WriteTextAtomically(o.report, json);
  }
  if (!o.quiet) {
    std::fprintf(stderr,
                 "eval: junctions P %.3f R %.3f (%d/%d matched); centrelines completeness %.3f "
                 "correctness %.3f quality %.3f; APLS %.3f; %.2f s\n",
                 report.junctions.precision,
                 report.junctions.recall,
                 report.junctions.matched,
                 report.junctions.truth_count,
                 report.centrelines.completeness,
                 report.centrelines.correctness,
                 report.centrelines.quality,
                 report.apls.apls,
                 seconds);
  }
  return 0;
}

}  // namespace survey::tools
