#include "survey/roads/runs.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "survey/util/error.h"

#include "scan.h"

namespace survey::roads {
namespace {

// Union-find with the smaller index as root, so parent[i] <= i always.
inline int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

inline void Unite(std::vector<int>& parent, int a, int b) {
  a = Find(parent, a);
  b = Find(parent, b);
  if (a < b) {
    parent[b] = a;
  } else if (b < a) {
    parent[a] = b;
  }
}

// Sum of x for x in [0, n] (0 for n < 0), exact.
inline int64_t SumTo(int64_t n) { return n < 0 ? 0 : n * (n + 1) / 2; }

// Sum of x^2 for x in [0, n] (0 for n < 0), exact.
inline int64_t SumOfSquaresTo(int64_t n) { return n < 0 ? 0 : n * (n + 1) * (2 * n + 1) / 6; }

}  // namespace

int64_t RunMoments::SumXX() const {
  const int64_t x = box.x;
  return m20 + 2 * x * m10 + x * x * m00;
}

int64_t RunMoments::SumXY() const {
  const int64_t x = box.x, y = box.y;
  return m11 + y * m10 + x * m01 + x * y * m00;
}

int64_t RunMoments::SumYY() const {
  const int64_t y = box.y;
  return m02 + 2 * y * m01 + y * y * m00;
}

void RunMoments::Central(double* mu20, double* mu11, double* mu02) const {
  // OpenCV's completeMomentState (imgproc/src/moments.cpp).
  const double m00d = static_cast<double>(m00), m10d = static_cast<double>(m10);
  const double m01d = static_cast<double>(m01);
  double cx = 0.0, cy = 0.0;
  if (std::fabs(m00d) > DBL_EPSILON) {
    const double inv_m00 = 1.0 / m00d;
    cx = m10d * inv_m00;
    cy = m01d * inv_m00;
  }
  *mu20 = static_cast<double>(m20) - m10d * cx;
  *mu11 = static_cast<double>(m11) - m10d * cy;
  *mu02 = static_cast<double>(m02) - m01d * cy;
}

std::vector<RunMoments> ComponentMoments(const RunComponents& c) {
  std::vector<RunMoments> out(static_cast<size_t>(c.count) + 1);
  for (size_t k = 0; k < c.runs.size(); ++k) {
    const PixelRun& r = c.runs[k];
    out[c.label[k]].box |= cv::Rect(r.x_begin, r.y, r.x_end - r.x_begin, 1);
  }
  for (size_t k = 0; k < c.runs.size(); ++k) {
    const PixelRun& r = c.runs[k];
    RunMoments& m = out[c.label[k]];
    const int64_t n = r.x_end - r.x_begin, y = r.y - m.box.y;
    const int64_t b = r.x_begin - m.box.x, e = r.x_end - m.box.x;  // [b, e) about the box
    const int64_t sx = SumTo(e - 1) - SumTo(b - 1);
    m.m00 += n;
    m.m10 += sx;
    m.m01 += n * y;
    m.m20 += SumOfSquaresTo(e - 1) - SumOfSquaresTo(b - 1);
    m.m11 += sx * y;
    m.m02 += n * y * y;
  }
  return out;
}

std::vector<uint8_t> ComponentsNear(const RunComponents& components,
                                    const RunComponents& others,
                                    int radius) {
  SURVEY_CHECK(radius >= 0);
  std::vector<uint8_t> near(static_cast<size_t>(components.count) + 1, 0);
  const int rows = static_cast<int>(others.row_begin.size()) - 1;
  if (others.runs.empty()) return near;
  auto run_x_end = [](const PixelRun& r, int x) { return r.x_end <= x; };
  for (size_t k = 0; k < components.runs.size(); ++k) {
    const PixelRun& r = components.runs[k];
    uint8_t& flag = near[components.label[k]];
    // Some run of those rows meets columns [r.x_begin - radius, r.x_end + radius).
    for (int y = std::max(0, r.y - radius); !flag && y <= std::min(rows - 1, r.y + radius); ++y) {
      const auto begin = others.runs.begin() + others.row_begin[y];
      const auto end = others.runs.begin() + others.row_begin[y + 1];
      // The row's runs are sorted and disjoint: the first ending past the
      // window's left edge is the only one to test.
      const auto it = std::lower_bound(begin, end, r.x_begin - radius, run_x_end);
      flag = it != end && it->x_begin < r.x_end + radius;
    }
  }
  return near;
}

void LabelRuns(const cv::Mat& mask, bool foreground, int connectivity, RunComponents* out) {
  SURVEY_CHECK(out != nullptr);
  SURVEY_CHECK(mask.type() == CV_8UC1);
  SURVEY_CHECK(connectivity == 4 || connectivity == 8) << "connectivity " << connectivity;
  const int w = mask.cols, h = mask.rows;
  // Runs of the row above touch a run [b, e) if they overlap [b - k, e + k).
  const int k = connectivity == 8 ? 1 : 0;
  std::vector<PixelRun>& runs = out->runs;
  std::vector<int>& parent = out->label;  // union-find parents, then labels
  runs.clear();
  parent.clear();
  out->row_begin.assign(h + 1, 0);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    const int first = static_cast<int>(runs.size());
    out->row_begin[y] = first;
    for (int x = 0; x < w;) {
      const int b = foreground ? FirstNonZero(row, x, w) : FirstZero(row, x, w);
      if (b >= w) break;
      const int e = foreground ? FirstZero(row, b, w) : FirstNonZero(row, b, w);
      parent.push_back(static_cast<int>(runs.size()));
      runs.push_back({y, b, e});
      x = e;
    }
    if (y == 0) continue;
    // Both rows are sorted: skip the runs above that end before this one
    // (they end before every later one too), then join those that overlap.
    int j = out->row_begin[y - 1];
    for (int i = first; i < static_cast<int>(runs.size()); ++i) {
      const PixelRun& r = runs[i];
      while (j < first && runs[j].x_end + k <= r.x_begin) ++j;
      for (int a = j; a < first && runs[a].x_begin < r.x_end + k; ++a) Unite(parent, i, a);
    }
  }
  out->row_begin[h] = static_cast<int>(runs.size());
  // Flatten: a run's parent precedes it and already holds its final label;
  // roots, met in raster order, take the next one.
  int count = 0;
  for (size_t i = 0; i < parent.size(); ++i) {
    parent[i] = parent[i] == static_cast<int>(i) ? ++count : parent[parent[i]];
  }
  out->count = count;
}

void PaintRuns(const RunComponents& components,
               const std::vector<uint8_t>& select,
               uint8_t value,
               cv::Mat* image) {
  SURVEY_CHECK(image != nullptr && image->type() == CV_8UC1);
  SURVEY_CHECK(select.size() == static_cast<size_t>(components.count) + 1);
  for (size_t i = 0; i < components.runs.size(); ++i) {
    if (!select[components.label[i]]) continue;
    const PixelRun& r = components.runs[i];
    std::memset(image->ptr<uint8_t>(r.y) + r.x_begin, value, r.x_end - r.x_begin);
  }
}

}  // namespace survey::roads
