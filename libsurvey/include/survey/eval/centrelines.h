// Buffer-based centreline scores of Wiedemann, Heipke, Mayer & Jamet (1998),
// "Empirical evaluation of automatically extracted road axes", in the length
// form they define:
//
//   completeness = matched truth length / truth length
//   correctness  = matched prediction length / prediction length
//   quality      = matched prediction length
//                  / (prediction length + unmatched truth length)
//   rms_m        = sqrt(sum of l_i d_i^2 / sum of l_i) over matched
//                  prediction pieces (their "RMS difference")
//
// i.e. quality = TP / (TP + FP + FN) with TP the matched extraction length,
// FP the unmatched extraction length and FN the unmatched reference length.
// A piece of truth is matched if it lies within buffer_m of the prediction
// (closed buffer: distance <= buffer_m) and vice versa. Lengths are measured
// by cutting every segment into equal pieces no longer than step_m and
// testing each piece's midpoint, so a length is exact up to one piece per
// buffer crossing. Undefined ratios (0 / 0) are NaN.
#pragma once

#include <vector>

#include "survey/eval/geometry.h"

namespace survey::eval {

struct CentrelineOptions {
  double buffer_m = 3.0;  // (0, 100]
  double step_m = 0.5;    // (0, 10]
  void Check() const;     // throws OptionError
};

struct CentrelineScores {
  double truth_length_m = 0.0;
  double pred_length_m = 0.0;
  double matched_truth_length_m = 0.0;
  double matched_pred_length_m = 0.0;
  double completeness = 0.0;
  double correctness = 0.0;
  double quality = 0.0;
  double rms_m = 0.0;
};

// Polylines in the local frame. O((truth + prediction length) / step_m)
// nearest-segment queries.
CentrelineScores ScoreCentrelines(const std::vector<Polyline>& truth,
                                  const std::vector<Polyline>& pred,
                                  const CentrelineOptions& options);

}  // namespace survey::eval
