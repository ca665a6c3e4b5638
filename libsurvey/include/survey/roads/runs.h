// Connected components of a binary mask as horizontal pixel runs.
//
// The road filter labels masks whose rows hold a few dozen runs: one pass
// over the pixels finds the runs (eight bytes at a time through uniform
// stretches), then union-find joins runs that touch a run of the row above
// (4-connectivity: they share a column; 8-connectivity: also diagonally). The
// per-pixel work is the scan alone, so it is several times faster than
// cv::connectedComponentsWithStats on such masks, and a component's area,
// bounding box and second moments come from its runs in closed form.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace survey::roads {

struct PixelRun {
  int y = 0;
  int x_begin = 0, x_end = 0;  // columns [x_begin, x_end)
};

struct RunComponents {
  std::vector<PixelRun> runs;  // in raster order
  std::vector<int> label;      // per run, 1..count
  // Runs of row y: [row_begin[y], row_begin[y + 1]).
  std::vector<int> row_begin;
  // Components are numbered in raster order of their first pixel.
  int count = 0;
};

// Components of the pixels of `mask` (CV_8UC1) that are non-zero if
// `foreground` is true, zero otherwise; `connectivity` 4 or 8. `out` is
// overwritten (its buffers are reused).
void LabelRuns(const cv::Mat& mask, bool foreground, int connectivity, RunComponents* out);

// A component's pixel count, bounding box and raw second moments about the
// box's top-left corner (x - box.x, y - box.y per pixel), exact in integers.
struct RunMoments {
  int64_t m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0;
  cv::Rect box;

  // Sums of x, y, x^2, x y and y^2 over the pixels (image coordinates).
  int64_t SumX() const { return m10 + box.x * m00; }
  int64_t SumY() const { return m01 + box.y * m00; }
  int64_t SumXX() const;
  int64_t SumXY() const;
  int64_t SumYY() const;
  // cv::moments(mask(box) == label, true)'s central moments mu20, mu11,
  // mu02, bit for bit: its raw moments are these exact integers, and its
  // formulas are repeated here.
  void Central(double* mu20, double* mu11, double* mu02) const;
};

// Per label (index 0 unused, size count + 1), from the runs in closed form.
std::vector<RunMoments> ComponentMoments(const RunComponents& components);

// Per label of `components` (index 0 unused, size count + 1): whether one of
// its pixels lies within the (2 radius + 1)^2 square centred on a pixel of a
// run of `others` (labelled on a mask of the same size), as dilating
// `others`' mask by that square and testing the component's pixels would
// say, without the dilation: a binary search of the runs of 2 radius + 1
// rows per run. radius >= 0.
std::vector<uint8_t> ComponentsNear(const RunComponents& components,
                                    const RunComponents& others,
                                    int radius);

// Sets the columns [x_begin, x_end) of row y of `image` (CV_8UC1) to `value`
// for every run whose component `select` (indexed by label, size count + 1)
// marks.
void PaintRuns(const RunComponents& components,
               const std::vector<uint8_t>& select,
               uint8_t value,
               cv::Mat* image);

}  // namespace survey::roads
