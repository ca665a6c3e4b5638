#include "survey/eval/centrelines.h"

#include <cmath>
#include <limits>

#include "survey/util/error.h"

namespace survey::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Coverage {
  double length_m = 0.0;
  double matched_m = 0.0;
  double sum_sq_m3 = 0.0;  // sum of piece length * distance^2 over matched pieces
};

// Length of `lines` within buffer_m of the segments in `index`.
Coverage Cover(const std::vector<Polyline>& lines,
               const SegmentIndex& index,
               const CentrelineOptions& o) {
  Coverage c;
  for (const Polyline& line : lines) {
    for (size_t k = 0; k + 1 < line.size(); ++k) {
      const Vec2 a = line[k], d = line[k + 1] - line[k];
      const double len = d.norm();
      if (!(len > 0.0)) continue;
      c.length_m += len;
      const int n = static_cast<int>(std::ceil(len / o.step_m));
      const double piece = len / n;
      for (int i = 0; i < n; ++i) {
        const Vec2 mid = a + d * ((i + 0.5) / n);
        const NearestSegment hit = index.Nearest(mid, o.buffer_m);
        if (!hit.found) continue;
        c.matched_m += piece;
        c.sum_sq_m3 += piece * hit.distance_m * hit.distance_m;
      }
    }
  }
  return c;
}

}  // namespace

void CentrelineOptions::Check() const {
  if (!(buffer_m > 0.0 && buffer_m <= 100.0)) {
    throw OptionError(StrCat("--buffer-m must be in (0, 100] m, got ", buffer_m));
  }
  if (!(step_m > 0.0 && step_m <= 10.0)) {
    throw OptionError(StrCat("centreline sampling step must be in (0, 10] m, got ", step_m));
  }
}

CentrelineScores ScoreCentrelines(const std::vector<Polyline>& truth,
                                  const std::vector<Polyline>& pred,
                                  const CentrelineOptions& options) {
  options.Check();
  const SegmentIndex truth_index(truth, options.buffer_m);
  const SegmentIndex pred_index(pred, options.buffer_m);
  const Coverage t = Cover(truth, pred_index, options);
  const Coverage p = Cover(pred, truth_index, options);
  CentrelineScores s;
  s.truth_length_m = t.length_m;
  s.pred_length_m = p.length_m;
  s.matched_truth_length_m = t.matched_m;
  s.matched_pred_length_m = p.matched_m;
  s.completeness = t.length_m > 0.0 ? t.matched_m / t.length_m : kNaN;
  s.correctness = p.length_m > 0.0 ? p.matched_m / p.length_m : kNaN;
  const double den = p.length_m + (t.length_m - t.matched_m);
  s.quality = den > 0.0 ? p.matched_m / den : kNaN;
  s.rms_m = p.matched_m > 0.0 ? std::sqrt(p.sum_sq_m3 / p.matched_m) : kNaN;
  return s;
}

}  // namespace survey::eval
