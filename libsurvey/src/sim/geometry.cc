#include "geometry.h"

#include <algorithm>
#include <limits>

namespace survey::sim::internal {

Rng::Rng(uint64_t seed) : engine_(seed) {}

uint64_t Rng::Next() { return engine_(); }

double Rng::Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

double Rng::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

int Rng::Int(int lo, int hi) {
  if (hi <= lo) return lo;
  const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
  return lo + static_cast<int>(Next() % span);
}

bool Rng::Chance(double p) { return Uniform() < p; }

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = Uniform();
  while (u1 <= 1e-300) u1 = Uniform();
  const double u2 = Uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

uint64_t MixSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = Dot(ab, ab);
  double t = len2 > 0.0 ? Dot(p - a, ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return Norm(p - (a + t * ab));
}

bool SegmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = Cross(b - a, c - a);
  const double d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c);
  const double d4 = Cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
         d4 != 0;
}

double SegmentSegmentDistance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (SegmentsIntersect(a, b, c, d)) return 0.0;
  return std::min(std::min(PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d)),
                  std::min(PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)));
}

double PolylineLength(const Polyline& line) {
  double s = 0.0;
  for (size_t i = 1; i < line.size(); ++i) s += Norm(line[i] - line[i - 1]);
  return s;
}

namespace {

// Segment index and fraction at arc length s.
void Locate(const Polyline& line, double s, size_t* segment, double* t) {
  double acc = 0.0;
  for (size_t i = 1; i < line.size(); ++i) {
    const double len = Norm(line[i] - line[i - 1]);
    if (acc + len >= s || i + 1 == line.size()) {
      *segment = i - 1;
      *t = len > 0.0 ? std::clamp((s - acc) / len, 0.0, 1.0) : 0.0;
      return;
    }
    acc += len;
  }
  *segment = 0;
  *t = 0.0;
}

}  // namespace

Vec2 PointAt(const Polyline& line, double s) {
  if (line.size() < 2) return line.empty() ? Vec2() : line[0];
  size_t i;
  double t;
  Locate(line, std::max(0.0, s), &i, &t);
  return line[i] + t * (line[i + 1] - line[i]);
}

Vec2 TangentAt(const Polyline& line, double s) {
  if (line.size() < 2) return Vec2(1, 0);
  size_t i;
  double t;
  Locate(line, std::max(0.0, s), &i, &t);
  return Normalized(line[i + 1] - line[i]);
}

Polyline SubPolyline(const Polyline& line, double s0, double s1) {
  Polyline out;
  if (line.size() < 2 || s1 <= s0) return out;
  out.push_back(PointAt(line, s0));
  double acc = 0.0;
  for (size_t i = 1; i < line.size(); ++i) {
    acc += Norm(line[i] - line[i - 1]);
    if (acc > s0 && acc < s1) out.push_back(line[i]);
  }
  out.push_back(PointAt(line, s1));
  return out;
}

Polyline OffsetPolyline(const Polyline& line, double offset) {
  Polyline out;
  if (line.size() < 2) return line;
  out.reserve(line.size());
  for (size_t i = 0; i < line.size(); ++i) {
    Vec2 t;
    if (i == 0) {
      t = Normalized(line[1] - line[0]);
    } else if (i + 1 == line.size()) {
      t = Normalized(line[i] - line[i - 1]);
    } else {
      t = Normalized(Normalized(line[i] - line[i - 1]) + Normalized(line[i + 1] - line[i]));
    }
    out.push_back(line[i] + offset * LeftNormal(t));
  }
  return out;
}

Polyline Reversed(const Polyline& line) { return Polyline(line.rbegin(), line.rend()); }

int InsertVertexAt(Polyline* line, double s) {
  double acc = 0.0;
  for (size_t i = 1; i < line->size(); ++i) {
    const double len = Norm((*line)[i] - (*line)[i - 1]);
    if (std::abs(acc - s) < 1e-9) return static_cast<int>(i - 1);
    if (acc + len > s + 1e-9) {
      const double t = (s - acc) / len;
      const Vec2 p = (*line)[i - 1] + t * ((*line)[i] - (*line)[i - 1]);
      line->insert(line->begin() + static_cast<long>(i), p);
      return static_cast<int>(i);
    }
    acc += len;
  }
  return static_cast<int>(line->size()) - 1;
}

Polyline Densified(const Polyline& line, double max_segment) {
  Polyline out;
  if (line.empty()) return out;
  out.push_back(line[0]);
  for (size_t i = 1; i < line.size(); ++i) {
    const Vec2 a = line[i - 1], b = line[i];
    const int n = std::max(1, static_cast<int>(std::ceil(Norm(b - a) / max_segment)));
    for (int k = 1; k < n; ++k) out.push_back(a + (static_cast<double>(k) / n) * (b - a));
    out.push_back(b);
  }
  return out;
}

double DistancePointPolyline(const Vec2& p, const Polyline& line) {
  if (line.size() == 1) return Norm(p - line[0]);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < line.size(); ++i) {
    best = std::min(best, PointSegmentDistance(p, line[i - 1], line[i]));
  }
  return best;
}

double DistancePolylinePolyline(const Polyline& a, const Polyline& b) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < a.size(); ++i) {
    for (size_t j = 1; j < b.size(); ++j) {
      best = std::min(best, SegmentSegmentDistance(a[i - 1], a[i], b[j - 1], b[j]));
      if (best == 0.0) return 0.0;
    }
  }
  return best;
}

double MinRadiusOfCurvature(const Polyline& line) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i + 1 < line.size(); ++i) {
    const Vec2 a = line[i - 1], b = line[i], c = line[i + 1];
    const double cross = std::abs(Cross(b - a, c - a));
    if (cross < 1e-12) continue;
    const double r = Norm(b - a) * Norm(c - b) * Norm(c - a) / (2.0 * cross);
    best = std::min(best, r);
  }
  return best;
}

bool PointInPolygon(const Vec2& p, const Polygon& polygon) {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

double DistancePointPolygonBoundary(const Vec2& p, const Polygon& polygon) {
  double best = std::numeric_limits<double>::infinity();
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    best = std::min(best, PointSegmentDistance(p, polygon[j], polygon[i]));
  }
  return best;
}

double DistancePolygonPolygon(const Polygon& a, const Polygon& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  if (PointInPolygon(a[0], b) || PointInPolygon(b[0], a)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, pi = a.size() - 1; i < a.size(); pi = i++) {
    for (size_t j = 0, pj = b.size() - 1; j < b.size(); pj = j++) {
      best = std::min(best, SegmentSegmentDistance(a[pi], a[i], b[pj], b[j]));
      if (best == 0.0) return 0.0;
    }
  }
  return best;
}

double DistancePolygonPolyline(const Polygon& polygon, const Polyline& line) {
  if (polygon.empty() || line.empty()) return std::numeric_limits<double>::infinity();
  if (PointInPolygon(line[0], polygon)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, pi = polygon.size() - 1; i < polygon.size(); pi = i++) {
    if (line.size() == 1) {
      best = std::min(best, PointSegmentDistance(line[0], polygon[pi], polygon[i]));
    }
    for (size_t j = 1; j < line.size(); ++j) {
      best = std::min(best, SegmentSegmentDistance(polygon[pi], polygon[i], line[j - 1], line[j]));
      if (best == 0.0) return 0.0;
    }
  }
  return best;
}

double SignedArea(const Polygon& polygon) {
  double a = 0.0;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    a += Cross(polygon[j], polygon[i]);
  }
  return 0.5 * a;
}

Vec2 Centroid(const Polygon& polygon) {
  Vec2 c(0, 0);
  for (const Vec2& p : polygon) c += p;
  return polygon.empty() ? c : c * (1.0 / static_cast<double>(polygon.size()));
}

Polygon OrientedRectangle(const Vec2& centre,
                          const Vec2& axis,
                          double half_along,
                          double half_across) {
  const Vec2 u = Normalized(axis) * half_along;
  const Vec2 v = LeftNormal(Normalized(axis)) * half_across;
  return {centre - u - v, centre + u - v, centre + u + v, centre - u + v};
}

Polygon OffsetPolygon(const Polygon& polygon, double offset) {
  const size_t n = polygon.size();
  Polygon out;
  out.reserve(n);
  const double orientation = SignedArea(polygon) >= 0.0 ? 1.0 : -1.0;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 prev = polygon[(i + n - 1) % n], cur = polygon[i], next = polygon[(i + 1) % n];
    const Vec2 e0 = Normalized(cur - prev), e1 = Normalized(next - cur);
    // Outward normals of a counter-clockwise polygon point right of the edges.
    const Vec2 n0 = -LeftNormal(e0) * orientation, n1 = -LeftNormal(e1) * orientation;
    const Vec2 bis = Normalized(n0 + n1);
    const double c = std::max(0.2, Dot(bis, n0));
    out.push_back(cur + bis * (offset / c));
  }
  return out;
}

Polyline CubicBezier(
    const Vec2& p0, const Vec2& p1, const Vec2& p2, const Vec2& p3, double spacing) {
  const double approx = Norm(p1 - p0) + Norm(p2 - p1) + Norm(p3 - p2);
  const int n = std::max(2, static_cast<int>(std::ceil(approx / spacing)));
  Polyline out;
  out.reserve(n + 1);
  out.push_back(p0);
  for (int i = 1; i < n; ++i) {
    const double t = static_cast<double>(i) / n, u = 1.0 - t;
    out.push_back(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3);
  }
  out.push_back(p3);
  return out;
}

Box BoundsOf(const std::vector<Vec2>& points) {
  Box b;
  if (points.empty()) return b;
  b.x0 = b.x1 = points[0].x;
  b.y0 = b.y1 = points[0].y;
  for (const Vec2& p : points) {
    b.x0 = std::min(b.x0, p.x);
    b.x1 = std::max(b.x1, p.x);
    b.y0 = std::min(b.y0, p.y);
    b.y1 = std::max(b.y1, p.y);
  }
  return b;
}

std::vector<Polyline> ClipPolylineToBox(const Polyline& line, const Box& box) {
  std::vector<Polyline> pieces;
  Polyline current;
  auto flush = [&]() {
    if (current.size() >= 2) pieces.push_back(current);
    current.clear();
  };
  for (size_t i = 1; i < line.size(); ++i) {
    const Vec2 a = line[i - 1], b = line[i];
    // Liang-Barsky.
    double t0 = 0.0, t1 = 1.0;
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double p[4] = {-dx, dx, -dy, dy};
    const double q[4] = {a.x - box.x0, box.x1 - a.x, a.y - box.y0, box.y1 - a.y};
    bool visible = true;
    for (int k = 0; k < 4 && visible; ++k) {
      if (p[k] == 0.0) {
        if (q[k] < 0.0) visible = false;
      } else {
        const double r = q[k] / p[k];
        if (p[k] < 0.0) {
          t0 = std::max(t0, r);
        } else {
          t1 = std::min(t1, r);
        }
        if (t0 > t1) visible = false;
      }
    }
    if (!visible || t1 - t0 <= 0.0) {
      flush();
      continue;
    }
    const Vec2 pa = t0 > 0.0 ? a + t0 * (b - a) : a;
    const Vec2 pb = t1 < 1.0 ? a + t1 * (b - a) : b;
    if (current.empty() || t0 > 0.0) {
      flush();
      current.push_back(pa);
    }
    current.push_back(pb);
    if (t1 < 1.0) flush();
  }
  flush();
  return pieces;
}

}  // namespace survey::sim::internal
