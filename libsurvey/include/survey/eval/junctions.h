// Junction (road intersection) detection scores against truth junctions.
//
// A junction is the seed paper's intersection descriptor (section 3.4.2,
// eq. (4)): a position, the number of branches n_b and the branch azimuths
// psi_bN relative to north. Matching uses the paper's position criterion
// (eq. (6), threshold delta L_thr = 8 m in section 5):
//  - Candidate pairs are all (truth, prediction) pairs at most radius_m
//    apart. They are accepted greedily in order of increasing distance (ties:
//    lower truth index, then lower prediction index), each junction used at
//    most once. matched = number of accepted pairs.
//  - precision = matched / predictions, recall = matched / truths,
//    F1 = 2 P R / (P + R). Undefined values (0 / 0) are NaN.
//  - branch_count_agreement: over matched pairs whose branch counts are both
//    known, the fraction with equal counts.
//  - Position error: distance of matched pairs, median and mean.
//  - Azimuth error: over matched pairs with equal branch counts whose
//    azimuth lists both have that many entries, branches are paired by
//    sorting both lists by azimuth and taking the cyclic shift with the
//    smallest sum of absolute angular differences (ties: smallest shift).
//    median and mean over all paired branches; azimuth_within_tolerance is
//    the fraction of those junction pairs whose largest branch error is
//    below azimuth_tolerance_deg (the paper's delta psi < 2 deg of section 5;
//    its eq. (5) sums signed differences, which can cancel, so the largest
//    absolute difference is used instead).
#pragma once

#include <vector>

#include "survey/eval/geometry.h"

namespace survey::eval {

struct Junction {
  Vec2 position_m = Vec2::Zero();  // local frame, metres
  int n_branches = -1;             // -1: unknown
  // Clockwise from north, degrees, any order and range; empty: unknown.
  std::vector<double> branch_azimuths_deg;
};

struct JunctionMatchOptions {
  double radius_m = 8.0;               // (0, 1000]
  double azimuth_tolerance_deg = 2.0;  // (0, 180]
  void Check() const;                  // throws OptionError
};

struct JunctionMatch {
  int truth = -1;
  int pred = -1;
  double distance_m = 0.0;
};

struct JunctionScores {
  int truth_count = 0;
  int pred_count = 0;
  int matched = 0;
  double precision = 0.0, recall = 0.0, f1 = 0.0;
  int branch_count_pairs = 0;  // matched pairs with both counts known
  double branch_count_agreement = 0.0;
  double median_position_error_m = 0.0, mean_position_error_m = 0.0;
  int azimuth_pairs = 0;     // matched pairs whose azimuths were compared
  int azimuth_branches = 0;  // branches paired over those
  double median_azimuth_error_deg = 0.0, mean_azimuth_error_deg = 0.0;
  double azimuth_within_tolerance = 0.0;
  std::vector<JunctionMatch> matches;  // in acceptance order
};

// Scores `pred` against `truth` (see the file comment). Throws OptionError on
// bad options.
JunctionScores ScoreJunctions(const std::vector<Junction>& truth,
                              const std::vector<Junction>& pred,
                              const JunctionMatchOptions& options);

// Branch errors (degrees, [0, 180]) of the best cyclic pairing of two
// azimuth sets of equal size (see the file comment), one per branch in the
// sorted order of `a`. Throws CheckError if the sizes differ.
std::vector<double> BranchAzimuthErrors(std::vector<double> a_deg, std::vector<double> b_deg);

// Median of the values (NaN if empty).
double Median(std::vector<double> values);

}  // namespace survey::eval
