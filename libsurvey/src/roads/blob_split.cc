#include "survey/roads/blob_split.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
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

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Widths of one road agree: within 25 % plus 2 px (the rotation's rounding).
bool SameWidth(int a, int b) { return std::abs(a - b) <= 0.25 * std::max(a, b) + 2.0; }

// Bounded, clean, road-wide profiles of each row of `mean` (the road fraction
// averaged along the strip direction, +y here; negative outside the image)
// that do not overlap a strip painted on `score` (of a higher edge level).
std::vector<Run> Profiles(const cv::Mat& mean,
                          const cv::Mat& score,
                          double edge_fraction,
                          const StripOptions& o,
                          double px_m) {
  std::vector<Run> runs;
  const int min_w = static_cast<int>(std::ceil(o.min_width_m / px_m));
  const int max_w = static_cast<int>(std::floor(o.max_width_m / px_m));
  const double top_edge = *std::max_element(o.edge_fractions.begin(), o.edge_fractions.end());
  for (int y = 0; y < mean.rows; ++y) {
    const float* a = mean.ptr<float>(y);
    int x = 0;
    while (x < mean.cols) {
      if (a[x] < edge_fraction) {
        ++x;
        continue;
      }
      const int x0 = x;
      double sum = 0.0;
      while (x < mean.cols && a[x] >= edge_fraction) sum += a[x++];
      // An edge is a pixel inside the image below edge_fraction; a run that
      // ends at the image or the frame's border is not bounded.
      const bool bounded = x0 > 0 && a[x0 - 1] >= 0.0f && x < mean.cols && a[x] >= 0.0f;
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
  return runs;
}

// Groups runs of adjacent rows that overlap and agree in width; paints the
// groups long enough for a road of their width onto `score` (CV_32FC1,
// rotated frame): their mean averaged road fraction, negated on medians.
void PaintStrips(const std::vector<Run>& runs,
                 const StripOptions& o,
                 double px_m,
                 cv::Mat* score) {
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
    for (const auto& [m0, m1] : runs[i].medians) std::fill(row + m0, row + m1 + 1, -l);
  }
}

// dst(q) = src(round(src_from_dst q)), 0 outside src; CV_32FC1. (cv::
// warpAffine's nearest neighbour is fixed-point, so a map and its inverse
// need not round to inverse pixel maps even at 0 and 90 deg.)
void WarpNearest(const cv::Mat& src, const cv::Mat& src_from_dst, cv::Size size, cv::Mat* dst) {
  dst->create(size, CV_32F);
  const double* a = src_from_dst.ptr<double>(0);
  const double* b = src_from_dst.ptr<double>(1);
  for (int y = 0; y < size.height; ++y) {
    float* out = dst->ptr<float>(y);
    // Rounded as floor(v + 0.5): the same on both maps, and cheaper than
    // lround per pixel.
    double sx = a[1] * y + a[2] + 0.5, sy = b[1] * y + b[2] + 0.5;
    for (int x = 0; x < size.width; ++x, sx += a[0], sy += b[0]) {
      const int ix = static_cast<int>(std::floor(sx)), iy = static_cast<int>(std::floor(sy));
      out[x] = ix >= 0 && iy >= 0 && ix < src.cols && iy < src.rows ? src.at<float>(iy, ix) : 0.0f;
    }
  }
}

// A gap narrower than `max_gap_px` between two strips of one row is a median
// (below every edge level, it bounds both): painted as one, with the
// stronger score, so no askew strip claims it.
void MarkMedians(int max_gap_px, cv::Mat* score) {
  for (int y = 0; y < score->rows; ++y) {
    float* row = score->ptr<float>(y);
    int last = -1;  // last column of the previous strip
    for (int x = 0; x < score->cols; ++x) {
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
  const cv::Rect area = cv::Rect(box.x - line_px,
                                 box.y - line_px,
                                 box.width + 2 * line_px,
                                 box.height + 2 * line_px) &
                        cv::Rect(0, 0, road.cols, road.rows);
  cv::Mat m;
  const cv::Mat road_area = road(area) != 0;
  road_area.convertTo(m, CV_32F, 1.0 / 255.0);
  const cv::Mat inside = cv::Mat::ones(area.size(), CV_32F);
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
  cv::Mat rm, rin, sum_m, sum_in, mean, painted, back;
  for (int k = 0; k < o.orientations; ++k) {
    const double angle_deg = 180.0 * k / o.orientations;
    cv::Mat rotation = cv::getRotationMatrix2D(centre, angle_deg, 1.0);
    // Whole-pixel shifts, so at 0 and 90 deg the frame maps pixels onto
    // pixels both ways (a half-pixel shift would double some rows).
    rotation.at<double>(0, 2) += (d - area.width) / 2;
    rotation.at<double>(1, 2) += (d - area.height) / 2;
    cv::Mat inverse;
    cv::invertAffineTransform(rotation, inverse);
    WarpNearest(m, inverse, cv::Size(d, d), &rm);
    WarpNearest(inside, inverse, cv::Size(d, d), &rin);
    // Road fraction along the segment, counting only pixels of the image;
    // -1 outside it, so no profile is bounded by the image's edge.
    cv::boxFilter(rm, sum_m, CV_32F, cv::Size(1, line_px), cv::Point(-1, -1), false);
    cv::boxFilter(rin, sum_in, CV_32F, cv::Size(1, line_px), cv::Point(-1, -1), false);
    mean.create(rm.size(), CV_32F);
    for (int y = 0; y < d; ++y) {
      const float* s = sum_m.ptr<float>(y);
      const float* n = sum_in.ptr<float>(y);
      const float* in = rin.ptr<float>(y);
      float* a = mean.ptr<float>(y);
      for (int x = 0; x < d; ++x) a[x] = in[x] > 0.5f && n[x] > 0.5f ? s[x] / n[x] : -1.0f;
    }
    painted.create(rm.size(), CV_32F);  // the same size every direction: reused
    painted.setTo(0.0f);
    for (double edge : o.edge_fractions) {
      PaintStrips(Profiles(mean, painted, edge, o, px_m), o, px_m, &painted);
    }
    MarkMedians(static_cast<int>(std::ceil(o.min_width_m / px_m)), &painted);
    WarpNearest(painted, rotation, area.size(), &back);
    for (int y = 0; y < area.height; ++y) {
      const float* l = back.ptr<float>(y);
      float* b = best.ptr<float>(y);
      for (int x = 0; x < area.width; ++x) {
        if (std::abs(l[x]) > std::abs(b[x])) b[x] = l[x];
      }
    }
  }
  strips(area).setTo(255, best > 0.0f);
  strips &= road != 0;
  return strips;
}

}  // namespace survey::roads
