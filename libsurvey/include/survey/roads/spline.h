// B-spline road centrelines with curvature-based nodes (seed section 3.3.2).
//
// A branch's pixel chain p(s), parameterised by arc length s in [0, L], is
// fitted in least squares by a clamped cubic B-spline with uniform knots
// every `knot_spacing_m`, with a small second-difference penalty on the
// control points (lambda * |D2 c|^2, second differences taken at the
// Greville abscissae so straight lines cost nothing) so noisy chains stay
// smooth:   min_c |B c - p|^2 + lambda |D2 c|^2. The chain is then
// re-parameterised by arc length along the fit (foot points) and fitted
// again, twice, since pixel staircases inflate the chain's own arc length.
// The spline is sampled every `sample_spacing_m`; the discrete curvature at
// each sample is the turning angle between its two chords over their mean
// length (as Kroon's LineCurvature2D, which the paper uses). Nodes are placed
// at both ends and wherever the accumulated absolute turning since the last
// node passes `node_turn_deg` (the paper's scale-dependent curvature
// threshold, here an angle, so one setting holds at any GSD), and at least
// every `max_node_spacing_m`.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "survey/util/error.h"

namespace survey::roads {

struct SplineOptions {
  double knot_spacing_m = 12.0;      // (0, 1000]
  double smoothing = 0.005;          // lambda, relative to the data term, >= 0
  double sample_spacing_m = 1.0;     // (0, 100]
  double node_turn_deg = 8.0;        // (0, 180]
  double max_node_spacing_m = 60.0;  // > 0

  void Check() const;  // throws OptionError
};

struct Centreline {
  std::vector<cv::Point2d> control_px;   // B-spline control points
  std::vector<double> knots;             // clamped knot vector, arc length in px
  std::vector<cv::Point2d> samples_px;   // evaluated every sample_spacing_m
  std::vector<double> curvature_per_px;  // signed, at each sample (0 at ends)
  std::vector<int> node_indices;         // indices into samples_px
  double length_px = 0.0;                // of the sampled spline

  std::vector<cv::Point2d> Nodes() const;
};

// Fits a chain of at least two points. `gsd_m` converts the options' metres.
Centreline FitCentreline(const std::vector<cv::Point2d>& chain,
                         double gsd_m,
                         const SplineOptions& options = {});

}  // namespace survey::roads
