#include "survey/eval/geometry.h"

#include <GeographicLib/LocalCartesian.hpp>

#include <algorithm>
#include <cmath>

#include "survey/util/error.h"

namespace survey::eval {

struct LocalFrame::Impl {
  GeographicLib::LocalCartesian enu;
};

LocalFrame::LocalFrame(double lon0_deg, double lat0_deg) : impl_(std::make_unique<Impl>()) {
  SURVEY_CHECK(std::abs(lon0_deg) <= 180.0 && std::abs(lat0_deg) <= 90.0)
      << "frame origin " << lon0_deg << ", " << lat0_deg;
  impl_->enu.Reset(lat0_deg, lon0_deg, 0.0);
}

LocalFrame::~LocalFrame() = default;

Vec2 LocalFrame::EnuFromLonLat(double lon_deg, double lat_deg) const {
  double x = 0.0, y = 0.0, z = 0.0;
  impl_->enu.Forward(lat_deg, lon_deg, 0.0, x, y, z);
  return {x, y};
}

void LocalFrame::LonLatFromEnu(const Vec2& enu_m, double* lon_deg, double* lat_deg) const {
  double h = 0.0;
  impl_->enu.Reverse(enu_m.x(), enu_m.y(), 0.0, *lat_deg, *lon_deg, h);
}

double PolylineLength(const Polyline& line) {
  double length = 0.0;
  for (size_t i = 1; i < line.size(); ++i) length += (line[i] - line[i - 1]).norm();
  return length;
}

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b, double* t) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  double u = 0.0;
  if (len2 > 0.0) u = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  if (t) *t = u;
  return (a + u * d - p).norm();
}

SegmentIndex::SegmentIndex(std::vector<Polyline> polylines, double cell_m)
    : polylines_(std::move(polylines)), cell_m_(cell_m) {
  SURVEY_CHECK(cell_m > 0.0 && std::isfinite(cell_m)) << "cell size " << cell_m;
  for (size_t l = 0; l < polylines_.size(); ++l) {
    const Polyline& line = polylines_[l];
    for (size_t k = 0; k + 1 < line.size(); ++k) {
      const int id = static_cast<int>(segments_.size());
      segments_.emplace_back(static_cast<int>(l), static_cast<int>(k));
      // Register the cells of samples at most half a cell apart: the
      // segment's closest point to any query is then within a quarter cell
      // of a registered sample.
      const Vec2& a = line[k];
      const Vec2& b = line[k + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * cell_m_))));
      int64_t last = 0;
      bool has_last = false;
      for (int s = 0; s <= n; ++s) {
        const Vec2 q = a + (b - a) * (static_cast<double>(s) / n);
        const int64_t key = GridCellKey(CellOf(q.x()), CellOf(q.y()));
        if (has_last && key == last) continue;
        auto& bucket = cells_[key];
        if (bucket.empty() || bucket.back() != id) bucket.push_back(id);
        last = key;
        has_last = true;
      }
    }
  }
}

int64_t SegmentIndex::CellOf(double v) const {
  return static_cast<int64_t>(std::floor(v / cell_m_));
}

NearestSegment SegmentIndex::Nearest(
    const Vec2& p,
    double max_distance_m,
    const std::function<bool(int polyline, int segment)>& accept) const {
  SURVEY_CHECK(max_distance_m >= 0.0 && std::isfinite(max_distance_m));
  NearestSegment best;
  const double reach = max_distance_m + 0.5 * cell_m_;
  const int64_t x0 = CellOf(p.x() - reach), x1 = CellOf(p.x() + reach);
  const int64_t y0 = CellOf(p.y() - reach), y1 = CellOf(p.y() + reach);
  std::vector<int> candidates;
  for (int64_t ix = x0; ix <= x1; ++ix) {
    for (int64_t iy = y0; iy <= y1; ++iy) {
      auto it = cells_.find(GridCellKey(ix, iy));
      if (it == cells_.end()) continue;
      candidates.insert(candidates.end(), it->second.begin(), it->second.end());
    }
  }
  // Ascending ids are ascending (polyline, segment): the first strictly
  // closer candidate wins, which makes ties deterministic.
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  for (int id : candidates) {
    const auto [l, k] = segments_[id];
    if (accept && !accept(l, k)) continue;
    const Polyline& line = polylines_[l];
    double t = 0.0;
    const double d = PointSegmentDistance(p, line[k], line[k + 1], &t);
    if (d <= max_distance_m && d < best.distance_m) {
      best.found = true;
      best.polyline = l;
      best.segment = k;
      best.t = t;
      best.distance_m = d;
      best.point_m = line[k] + t * (line[k + 1] - line[k]);
    }
  }
  return best;
}

}  // namespace survey::eval
