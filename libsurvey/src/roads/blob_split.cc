#include "survey/roads/blob_split.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "survey/util/error.h"

namespace survey::roads {
namespace {

// One profile across the strip direction: row `row` of the rotated frame,
// columns [x0, x1].
struct Run {
  int row, x0, x1;
  double mean;                               // of the averaged road fraction
  std::vector<std::pair<int, int>> medians;  // [first, last] columns not painted
  int width() const { return x1 - x0 + 1; }
};

// The least float at least e: for a float a, a >= e exactly when a >= it
// (comparing floats, without widening each to double).
float FloatAtLeast(double e) {
  float f = static_cast<float>(e);
  if (f < e) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Widths of one road agree: within 25 % plus 2 px (the rotation's rounding).
bool SameWidth(int a, int b) { return std::abs(a - b) <= 0.25 * std::max(a, b) + 2.0; }

// Four lanes (GCC/Clang vector extensions, as classify/features.cc uses).
typedef float V4f __attribute__((vector_size(16)));
typedef int V4i __attribute__((vector_size(16)));
typedef uint8_t V4u8 __attribute__((vector_size(4)));

inline void Add4(V4i v, int* sum) {
  V4i s;
  std::memcpy(&s, sum, sizeof(s));
  s += v;
  std::memcpy(sum, &s, sizeof(s));
}

// The first x in [x, end) with a[x] >= e, or end.
inline int FirstAtLeast(const float* a, int x, int end, float e) {
  const V4f e4 = {e, e, e, e};
  for (; x + 4 <= end; x += 4) {
    V4f v;
    std::memcpy(&v, a + x, sizeof(v));
    const V4i ge = v >= e4;
    uint64_t half[2];
    std::memcpy(half, &ge, sizeof(half));
    if (half[0] | half[1]) break;
  }
  while (x < end && a[x] < e) ++x;
  return x;
}

// Columns [begin, end) of each row of the rotated frame that lie inside the
// image (an interval: the frame is a rotated rectangle); empty rows have
// begin >= end.
struct Spans {
  std::vector<int> begin, end;
};

// The maximal stretches [begin[k], end[k]) of each row's span where the
// averaged road fraction is at least the lowest edge level (every profile
// of every level lies in one); row y's are k in [row_begin[y],
// row_begin[y + 1]).
struct Stretches {
  std::vector<int> row_begin, begin, end;
};

// Bounded, clean, road-wide profiles of each row of `mean` (the road fraction
// averaged along the strip direction, +y here; set on `spans` only, outside
// the image elsewhere) that do not overlap a strip painted on `score` (of a
// higher edge level).
std::vector<Run> Profiles(const cv::Mat& mean,
                          const Spans& spans,
                          const Stretches& stretches,
                          const cv::Mat& score,
                          double edge_fraction,
                          const StripOptions& o,
                          double px_m) {
  std::vector<Run> runs;
  const int min_w = static_cast<int>(std::ceil(o.min_width_m / px_m));
  const int max_w = static_cast<int>(std::floor(o.max_width_m / px_m));
  const float edge = FloatAtLeast(edge_fraction);
  const float top_edge =
      FloatAtLeast(*std::max_element(o.edge_fractions.begin(), o.edge_fractions.end()));
  for (int y = 0; y < mean.rows; ++y) {
    const float* a = mean.ptr<float>(y);
    const int begin = spans.begin[y], end = spans.end[y];
    for (int k = stretches.row_begin[y]; k < stretches.row_begin[y + 1]; ++k) {
      const int stretch_end = stretches.end[k];
      int x = stretches.begin[k];
      while ((x = FirstAtLeast(a, x, stretch_end, edge)) < stretch_end) {
        const int x0 = x;
        double sum = 0.0;
        while (x < stretch_end && a[x] >= edge) sum += a[x++];
        // An edge is a pixel inside the image below edge_fraction; a run that
        // ends at the image or the frame's border is not bounded.
        const bool bounded = x0 > begin && x < end;
        Run run{y, x0, x - 1, sum / (x - x0), {}};
        if (bounded && run.width() >= min_w && run.width() <= max_w &&
            sum / run.width() >= o.clean_fraction &&
            cv::countNonZero(score.row(y).colRange(x0, x)) == 0) {
          // Medians: dips below the highest edge level between two parts of
          // the profile at least min_width_m wide that stay above it.
          int last_end = -1;
          for (int u = x0; u <= run.x1;) {
            if (a[u] < top_edge) {
              ++u;
              continue;
            }
            const int u0 = u;
            while (u <= run.x1 && a[u] >= top_edge) ++u;
            if (u - u0 < min_w) continue;
            if (last_end >= 0 && u0 > last_end + 1) run.medians.emplace_back(last_end + 1, u0 - 1);
            last_end = u - 1;
          }
          runs.push_back(std::move(run));
        }
      }
    }
  }
  return runs;
}

// Groups runs of adjacent rows that overlap and agree in width; paints the
// groups long enough for a road of their width onto `score` (CV_32FC1,
// rotated frame): their mean averaged road fraction, negated on medians.
// `painted` grows to hold every pixel painted.
void PaintStrips(const std::vector<Run>& runs,
                 const StripOptions& o,
                 double px_m,
                 cv::Mat* score,
                 cv::Rect* painted) {
  std::vector<int> parent(runs.size());
  std::iota(parent.begin(), parent.end(), 0);
  // Runs are in row order, then column order: compare each row with the next.
  size_t row_begin = 0;
  while (row_begin < runs.size()) {
    size_t row_end = row_begin;
    while (row_end < runs.size() && runs[row_end].row == runs[row_begin].row) ++row_end;
    size_t next_end = row_end;
    while (next_end < runs.size() && runs[next_end].row == runs[row_begin].row + 1) ++next_end;
    size_t j = row_end;
    for (size_t i = row_begin; i < row_end; ++i) {
      while (j < next_end && runs[j].x1 < runs[i].x0) ++j;
      for (size_t k = j; k < next_end && runs[k].x0 <= runs[i].x1; ++k) {
        if (SameWidth(runs[i].width(), runs[k].width())) {
          parent[Find(parent, static_cast<int>(k))] = Find(parent, static_cast<int>(i));
        }
      }
    }
    row_begin = row_end;
  }
  std::vector<std::vector<int>> widths(runs.size());
  std::vector<int> first(runs.size(), INT32_MAX), last(runs.size(), -1);
  std::vector<double> sum(runs.size(), 0.0);
  for (size_t i = 0; i < runs.size(); ++i) {
    const int r = Find(parent, static_cast<int>(i));
    widths[r].push_back(runs[i].width());
    sum[r] += runs[i].mean * runs[i].width();
    first[r] = std::min(first[r], runs[i].row);
    last[r] = std::max(last[r], runs[i].row);
  }
  std::vector<float> keep_score(runs.size(), 0.0f);
  for (size_t r = 0; r < runs.size(); ++r) {
    if (widths[r].empty()) continue;
    std::vector<int>& w = widths[r];
    const double area_px = std::accumulate(w.begin(), w.end(), 0.0);
    std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
    const double width_m = w[w.size() / 2] * px_m;
    const double length_m = (last[r] - first[r] + 1) * px_m;
    if (length_m >= std::max(o.min_length_m, o.min_elongation * width_m)) {
      keep_score[r] = static_cast<float>(sum[r] / area_px);
    }
  }
  for (size_t i = 0; i < runs.size(); ++i) {
    const float l = keep_score[Find(parent, static_cast<int>(i))];
    if (l == 0.0f) continue;
    float* row = score->ptr<float>(runs[i].row);
    std::fill(row + runs[i].x0, row + runs[i].x1 + 1, l);
    *painted |= cv::Rect(runs[i].x0, runs[i].row, runs[i].width(), 1);
    for (const auto& [m0, m1] : runs[i].medians) std::fill(row + m0, row + m1 + 1, -l);
  }
}

// Columns [*begin, *end) of a row of n pixels outside which v = c + x * slope
// is surely not in [lo, hi): the interval solved in real arithmetic, widened
// by two pixels for rounding (callers test each pixel in it).
void Candidates(double c, double slope, double lo, double hi, int n, int* begin, int* end) {
  double b = 0.0, e = n;
  if (std::abs(slope) > 1e-9) {
    double t0 = (lo - c) / slope, t1 = (hi - c) / slope;
    if (t0 > t1) std::swap(t0, t1);
    b = std::max(b, std::floor(t0) - 2.0);
    e = std::min(e, std::ceil(t1) + 2.0);
  } else if (!(c >= lo - 1.0 && c < hi + 1.0)) {
    e = b;
  }
  *begin = static_cast<int>(b);
  *end = std::max(*begin, static_cast<int>(e));
}

// Calls f(x, sx, sy) for the pixels x of row y of a destination `width`
// pixels wide whose nearest source pixel (sx, sy) = round(src_from_dst (x,
// y)) lies in `src` (a rectangle of source pixels), in increasing x; returns
// them as [*begin, *end), an interval of the row (both coordinates are
// monotonic in x). Rounded as floor(v + 0.5), the same on a map and its
// inverse, with v evaluated afresh per pixel (not accumulated along the row),
// so the rounding of a pixel does not depend on where a row starts. (cv::
// warpAffine's nearest neighbour is fixed-point, so a map and its inverse
// need not round to inverse pixel maps even at 0 and 90 deg.)
template <typename F>
void ForEachNearest(
    const cv::Mat& src_from_dst, int y, int width, cv::Rect src, int* begin, int* end, F&& f) {
  const double* a = src_from_dst.ptr<double>(0);
  const double* b = src_from_dst.ptr<double>(1);
  const double cx = a[1] * y + a[2] + 0.5, cy = b[1] * y + b[2] + 0.5;
  int x0, x1, y0, y1;
  Candidates(cx, a[0], src.x, src.x + src.width, width, &x0, &x1);
  Candidates(cy, b[0], src.y, src.y + src.height, width, &y0, &y1);
  const double left = src.x, right = src.x + src.width;
  const double top = src.y, bottom = src.y + src.height;
  auto inside = [&](int x) {
    const double sx = cx + x * a[0], sy = cy + x * b[0];
    return sx >= left && sx < right && sy >= top && sy < bottom;
  };
  int x = std::max(x0, y0), last = std::min(x1, y1);
  while (x < last && !inside(x)) ++x;
  while (last > x && !inside(last - 1)) --last;
  *begin = x;
  *end = last;
  for (; x < last; ++x) {
    // Truncation is floor here: both are at least 0.
    f(x, static_cast<int>(cx + x * a[0]), static_cast<int>(cy + x * b[0]));
  }
}

// A gap narrower than `max_gap_px` between two strips of one row is a median
// (below every edge level, it bounds both): painted as one, with the
// stronger score, so no askew strip claims it.
void MarkMedians(int max_gap_px, const cv::Rect& painted, cv::Mat* score) {
  for (int y = painted.y; y < painted.y + painted.height; ++y) {
    float* row = score->ptr<float>(y);
    int last = -1;  // last column of the previous strip
    for (int x = painted.x; x < painted.x + painted.width; ++x) {
      if (row[x] <= 0.0f) continue;
      if (last >= 0 && x - last - 1 > 0 && x - last - 1 < max_gap_px) {
        const float s = -std::max(row[last], row[x]);
        for (int u = last + 1; u < x; ++u) row[u] = std::min(row[u], s);
      }
      last = x;
    }
  }
}

}  // namespace

void StripOptions::Check() const {
  auto in_range = [](double v, double lo, double hi, const char* name) {
    if (!(v >= lo && v <= hi)) {
      throw OptionError(StrCat(name, " must be in [", lo, ", ", hi, "], got ", v));
    }
  };
  if (orientations < 4 || orientations > 90) {
    throw OptionError(StrCat("orientations must be in [4, 90], got ", orientations));
  }
  if (!(line_m > 0.0 && line_m <= 2000.0)) {
    throw OptionError(StrCat("line_m must be in (0, 2000], got ", line_m));
  }
  if (edge_fractions.empty()) throw OptionError("edge_fractions must not be empty");
  for (double edge : edge_fractions) {
    if (!(edge > 0.0 && edge < 1.0)) {
      throw OptionError(StrCat("edge_fractions must be in (0, 1), got ", edge));
    }
    in_range(clean_fraction, edge, 1.0, "clean_fraction (at least every edge fraction)");
  }
  if (!(max_width_m > 0.0 && max_width_m <= 500.0)) {
    throw OptionError(StrCat("max_width_m must be in (0, 500], got ", max_width_m));
  }
  if (!(min_width_m > 0.0 && min_width_m <= max_width_m)) {
    throw OptionError(
        StrCat("min_width_m must be in (0, max_width_m = ", max_width_m, "], got ", min_width_m));
  }
  if (!(min_length_m > 0.0 && min_length_m <= 1e4)) {
    throw OptionError(StrCat("min_length_m must be in (0, 10000], got ", min_length_m));
  }
  in_range(min_elongation, 1.0, 100.0, "min_elongation");
}

cv::Mat FindRoadStrips(const cv::Mat& road,
                       const cv::Mat& roi,
                       double px_m,
                       const StripOptions& o) {
  o.Check();
  SURVEY_CHECK(road.type() == CV_8UC1 && roi.type() == CV_8UC1 && road.size() == roi.size());
  if (!(px_m > 0.0)) throw OptionError(StrCat("pixel size must be positive, got ", px_m));
  cv::Mat strips = cv::Mat::zeros(road.size(), CV_8UC1);
  if (cv::countNonZero(roi) == 0) return strips;
  // The averaging segment reaches line_m / 2 beyond the roi, and a strip
  // through it runs on: search the roi's box grown by line_m.
  const int line_px = std::max(3, static_cast<int>(std::lround(o.line_m / px_m)) | 1);
  const cv::Rect box = cv::boundingRect(roi);
  const cv::Rect area =
      cv::Rect(
          box.x - line_px, box.y - line_px, box.width + 2 * line_px, box.height + 2 * line_px) &
      cv::Rect(0, 0, road.cols, road.rows);
  cv::Mat road01;  // 0/1
  cv::min(road(area), 1, road01);
  const uint8_t* road01_px = road01.ptr<uint8_t>(0);
  const size_t road_step = road01.step;
  // The rotated frame: a square canvas holding the area at any angle, with
  // the strip direction theta along +y, so each profile across is a row.
  const int d = static_cast<int>(std::ceil(std::hypot(area.width, area.height))) + 2;
  // About a whole pixel: at 90 deg a half-pixel centre leaves x.5 positions
  // that round differently one way and back.
  const cv::Point2f centre(static_cast<float>(area.width / 2), static_cast<float>(area.height / 2));
  // Where strips of several directions overlap, the cleanest one decides: a
  // road seen along its own direction has the sharpest edges and medians
  // (askew, they blur into a wider, less clean strip), so the medians of a
  // divided road stay cut.
  cv::Mat best = cv::Mat::zeros(area.size(), CV_32F);
  // Per direction, on the canvas: the road mask rotated (0/1, set on the
  // spans only), the averaged road fraction (likewise) and the strips
  // painted (0 outside `painted_box`, cleared after each direction).
  cv::Mat rotated(d, d, CV_8UC1), mean(d, d, CV_32F);
  cv::Mat painted = cv::Mat::zeros(d, d, CV_32F);
  Spans spans;
  spans.begin.resize(d);
  spans.end.resize(d);
  Stretches stretches;
  const float lowest_edge =
      FloatAtLeast(*std::min_element(o.edge_fractions.begin(), o.edge_fractions.end()));
  // Running sums down each column of the segment's road pixels and image
  // pixels: a box filter of line_px rows with OpenCV's default border
  // (reflected about the edge row), exact in integers.
  std::vector<int> sum_road(d), sum_inside(d);
  const int half = line_px / 2;
  auto add_row = [&](int row, int sign) {
    row = cv::borderInterpolate(row, d, cv::BORDER_REFLECT_101);
    const uint8_t* r = rotated.ptr<uint8_t>(row);
    int x = spans.begin[row];
    const int end = spans.end[row];
    for (; x + 4 <= end; x += 4) {
      V4u8 v;
      std::memcpy(&v, r + x, sizeof(v));
      Add4(__builtin_convertvector(v, V4i) * sign, &sum_road[x]);
      Add4(V4i{sign, sign, sign, sign}, &sum_inside[x]);
    }
    for (; x < end; ++x) {
      sum_road[x] += sign * r[x];
      sum_inside[x] += sign;
    }
  };
  for (int k = 0; k < o.orientations; ++k) {
    const double angle_deg = 180.0 * k / o.orientations;
    cv::Mat rotation = cv::getRotationMatrix2D(centre, angle_deg, 1.0);
    // Whole-pixel shifts, so at 0 and 90 deg the frame maps pixels onto
    // pixels both ways (a half-pixel shift would double some rows).
    rotation.at<double>(0, 2) += (d - area.width) / 2;
    rotation.at<double>(1, 2) += (d - area.height) / 2;
    cv::Mat inverse;
    cv::invertAffineTransform(rotation, inverse);
    for (int y = 0; y < d; ++y) {
      uint8_t* r = rotated.ptr<uint8_t>(y);
      ForEachNearest(inverse,
                     y,
                     d,
                     cv::Rect(cv::Point(0, 0), area.size()),
                     &spans.begin[y],
                     &spans.end[y],
                     [&](int x, int sx, int sy) { r[x] = road01_px[sy * road_step + sx]; });
    }
    // Road fraction along the segment, counting only pixels of the image
    // (outside it no profile is bounded by the image's edge).
    std::fill(sum_road.begin(), sum_road.end(), 0);
    std::fill(sum_inside.begin(), sum_inside.end(), 0);
    for (int y = -half; y <= half; ++y) add_row(y, 1);
    for (int y = 0; y < d; ++y) {
      if (y > 0) {
        add_row(y + half, 1);
        add_row(y - half - 1, -1);
      }
      float* a = mean.ptr<float>(y);
      int x = spans.begin[y];
      for (; x + 4 <= spans.end[y]; x += 4) {
        V4i s, n;
        std::memcpy(&s, &sum_road[x], sizeof(s));
        std::memcpy(&n, &sum_inside[x], sizeof(n));
        // Four IEEE divisions at once: the same quotients as one by one.
        const V4f q = __builtin_convertvector(s, V4f) / __builtin_convertvector(n, V4f);
        std::memcpy(a + x, &q, sizeof(q));
      }
      for (; x < spans.end[y]; ++x) {
        a[x] = static_cast<float>(sum_road[x]) / static_cast<float>(sum_inside[x]);
      }
    }
    // One scan for the lowest level; the levels then scan its stretches.
    stretches.row_begin.assign(1, 0);
    stretches.begin.clear();
    stretches.end.clear();
    for (int y = 0; y < d; ++y) {
      const float* a = mean.ptr<float>(y);
      for (int x = spans.begin[y];
           (x = FirstAtLeast(a, x, spans.end[y], lowest_edge)) < spans.end[y];) {
        stretches.begin.push_back(x);
        while (x < spans.end[y] && a[x] >= lowest_edge) ++x;
        stretches.end.push_back(x);
      }
      stretches.row_begin.push_back(static_cast<int>(stretches.begin.size()));
    }
    cv::Rect painted_box;
    for (double edge : o.edge_fractions) {
      PaintStrips(Profiles(mean, spans, stretches, painted, edge, o, px_m),
                  o,
                  px_m,
                  &painted,
                  &painted_box);
    }
    if (painted_box.empty()) continue;
    MarkMedians(static_cast<int>(std::ceil(o.min_width_m / px_m)), painted_box, &painted);
    // Back onto the area: only its pixels whose nearest canvas pixel is in
    // the painted box can take a strip.
    for (int y = 0; y < area.height; ++y) {
      float* b = best.ptr<float>(y);
      int begin, end;
      ForEachNearest(
          rotation, y, area.width, painted_box, &begin, &end, [&](int x, int sx, int sy) {
            const float l = painted.at<float>(sy, sx);
            if (std::abs(l) > std::abs(b[x])) b[x] = l;
          });
    }
    painted(painted_box).setTo(0.0f);
  }
  strips(area).setTo(255, best > 0.0f);
  strips &= road != 0;
  return strips;
}

}  // namespace survey::roads
