// Splitting a wide road-class blob along its straight road strips: the
// filter (filter.h) cuts every region wider than a road as a parking lot, but
// a wide arterial often touches a lot along its whole side (entrances, a
// landscaped strip the classifier calls road in places) and then the two are
// one blob. The paper's rule is that roads are elongated; a lot is wide in
// both directions. Here that is applied inside the blob, per direction:
//
// For each of `orientations` directions theta in [0, 180) deg, on the
// road mask M (0/1, pixels of px_m):
//   A_theta(p) = mean of M over the segment of length line_m along theta
//                centred at p (pixels outside the image not counted);
//   a strip profile is a maximal run of A_theta >= e across
//                theta (one row of the frame rotated so theta is +y),
//                with width w = run length x px_m, bounded on both sides by
//                pixels inside the image with A_theta < e (a
//                kerb, verge or landscaped strip: a road has edges, a lot
//                runs on into more lot), mean A_theta over the run >=
//                clean_fraction, and min_width_m <= w <= max_width_m;
//   a strip is a set of such runs in adjacent columns that overlap and whose
//                widths agree (within 25 % + 2 px): a road's width is
//                constant along it. It is kept if its extent along theta is
//                >= max(min_length_m, min_elongation x its median width).
// The edge level e takes each value of edge_fractions in turn, highest
// first, and profiles overlapping a strip of an earlier level are dropped:
// a divided road whose median lowers A_theta a little is two strips (its two
// carriageways, as road maps draw them) rather than one, and a road with
// porous edges (entrances, a landscaped strip) is found at a lower level.
// A lot is wide in both directions: no bounded profile across it is narrow
// enough, or the narrow ones (bays between planted islands) are not
// min_elongation times as long as they are wide. A lot shorter than line_m
// along a street (the usual lot) lowers A_theta on its rows to about its
// length over line_m, so it bounds the street's strip instead of joining it.
//
// Cost: per orientation, one nearest-neighbour rotation of the roi's box
// grown by line_m into a square canvas of its diagonal (only the canvas
// pixels inside the box are visited), running column sums over them, scans
// of their rows, and a rotation back of the pixels that can take a painted
// strip (BENCHMARKS.md: one of the largest costs of a frame); nothing when
// there is no roi (the filter calls it only for blobs that are not
// elongated).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace survey::roads {

struct StripOptions {
  int orientations = 16;  // [4, 90]: 11.25 deg steps
  double line_m = 100.0;  // (0, 2000]: averaging segment along theta
  // Each in (0, 1), highest first: below e, a profile's edge.
  std::vector<double> edge_fractions = {0.9, 0.8, 0.7};
  double clean_fraction = 0.95;  // [max edge fraction, 1]: mean inside a strip
  double min_width_m = 5.0;      // (0, max_width_m]
  double max_width_m = 40.0;     // (0, 500]
  double min_length_m = 60.0;    // (0, 10000]
  double min_elongation = 6.0;   // [1, 100]: length / width

  void Check() const;  // throws OptionError naming the option and its range
};

// `road`: CV_8UC1 mask (non-zero = road) of pixels px_m > 0 wide; `roi`:
// CV_8UC1 of the same size, non-zero where strips are wanted (the blobs).
// Returns CV_8UC1, 255 on road pixels of strips that meet `roi`, 0 elsewhere.
// Throws OptionError on bad options.
cv::Mat FindRoadStrips(const cv::Mat& road,
                       const cv::Mat& roi,
                       double px_m,
                       const StripOptions& options);

}  // namespace survey::roads
