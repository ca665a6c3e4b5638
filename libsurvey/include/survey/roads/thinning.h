// Morphological thinning of the road class to one-pixel centreline candidates
// (seed section 3.3).
//
// Zhang-Suen thinning (Zhang and Suen 1984, CACM 27(3)): two sub-iterations,
// each deleting in parallel the foreground pixels P1 with neighbours
// P2..P9 (N, NE, E, SE, S, SW, W, NW) such that
//   2 <= B(P1) <= 6            B = number of foreground neighbours
//   A(P1) = 1                  A = 0->1 transitions in P2, P3, ..., P9, P2
//   sub-iteration 1: P2 P4 P6 = 0 and P4 P6 P8 = 0
//   sub-iteration 2: P2 P4 P8 = 0 and P2 P6 P8 = 0
// until nothing changes. The image is held as bits, 64 pixels to a word, and
// the conditions are evaluated for a whole word at once with bitwise logic
// (A as a bit-sliced count; given A = 1 the set neighbours form one arc, so
// 2 <= B <= 6 is two adjacent neighbours set and two clear); a word is revisited only after a pixel
// in it or next to it was deleted, so the cost follows the road area rather than the image area.
// The result equals OpenCV ximgproc's THINNING_ZHANGSUEN.
#pragma once

#include <opencv2/core.hpp>

namespace survey::roads {

// `mask`: CV_8UC1, non-zero = foreground. Returns CV_8UC1 with 255 on the
// skeleton, 0 elsewhere. Pixels on the image border are treated as having
// background outside.
cv::Mat Thin(const cv::Mat& mask);

}  // namespace survey::roads
