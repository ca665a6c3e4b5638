// Internal to sim: planar geometry in metres (or pixels) and a portable
// seeded random generator. Coordinates are (x, y) with no implied frame; the
// callers say which frame they use.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "survey/util/angles.h"

namespace survey::sim::internal {

using Vec2 = cv::Point2d;
using Polyline = std::vector<Vec2>;
using Polygon = std::vector<Vec2>;  // simple polygon, implicitly closed

using survey::kPi;

inline double Dot(const Vec2& a, const Vec2& b) { return a.x * b.x + a.y * b.y; }
inline double Cross(const Vec2& a, const Vec2& b) { return a.x * b.y - a.y * b.x; }
inline double Norm(const Vec2& a) { return std::hypot(a.x, a.y); }
inline Vec2 Normalized(const Vec2& a) {
  const double n = Norm(a);
  return n > 0.0 ? Vec2(a.x / n, a.y / n) : Vec2(0.0, 0.0);
}
// Rotates by +90 degrees (counter-clockwise in a y-up frame).
inline Vec2 LeftNormal(const Vec2& a) { return Vec2(-a.y, a.x); }
inline Vec2 Rotate(const Vec2& a, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return Vec2(c * a.x - s * a.y, s * a.x + c * a.y);
}
inline Vec2 FromAngle(double angle_rad) { return Vec2(std::cos(angle_rad), std::sin(angle_rad)); }

// Portable generator: std::mt19937_64's sequence is fixed by the standard, but
// the standard distributions are not, so the conversions are done here.
class Rng {
 public:
  explicit Rng(uint64_t seed);
  uint64_t Next();
  double Uniform();                      // [0, 1)
  double Uniform(double lo, double hi);  // [lo, hi)
  int Int(int lo, int hi);               // [lo, hi], inclusive
  bool Chance(double p);
  double Normal();  // standard normal (Box-Muller)
  // A seed for a sub-stream (cv::RNG or another Rng).
  uint64_t Fork() { return Next(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// SplitMix64 step, used to derive independent seeds.
uint64_t MixSeed(uint64_t seed, uint64_t stream);

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b);
double SegmentSegmentDistance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);
bool SegmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

double PolylineLength(const Polyline& line);
// Point and unit tangent at arc length s (clamped to [0, length]).
Vec2 PointAt(const Polyline& line, double s);
Vec2 TangentAt(const Polyline& line, double s);
// The part between arc lengths s0 < s1 (interpolated ends, original vertices
// in between).
Polyline SubPolyline(const Polyline& line, double s0, double s1);
// Offsets every vertex by `offset` along the vertex normal (left positive).
Polyline OffsetPolyline(const Polyline& line, double offset);
Polyline Reversed(const Polyline& line);
// Inserts the point at arc length s as a vertex (if not one already) and
// returns its index.
int InsertVertexAt(Polyline* line, double s);
// Resamples so that no segment is longer than max_segment (vertices kept).
Polyline Densified(const Polyline& line, double max_segment);

double DistancePointPolyline(const Vec2& p, const Polyline& line);
double DistancePolylinePolyline(const Polyline& a, const Polyline& b);
// Smallest radius of curvature over interior vertices (circumradius of three
// consecutive vertices); infinity for straight or two-point lines.
double MinRadiusOfCurvature(const Polyline& line);

bool PointInPolygon(const Vec2& p, const Polygon& polygon);
double DistancePointPolygonBoundary(const Vec2& p, const Polygon& polygon);
// 0 if they overlap or one contains the other.
double DistancePolygonPolygon(const Polygon& a, const Polygon& b);
// 0 if the line crosses or lies inside the polygon.
double DistancePolygonPolyline(const Polygon& polygon, const Polyline& line);
double SignedArea(const Polygon& polygon);  // > 0 counter-clockwise (y up)
Vec2 Centroid(const Polygon& polygon);      // vertex mean

// Rectangle centred at `centre` with unit axis `axis` (half sizes along the
// axis and across it), counter-clockwise in a y-up frame.
Polygon OrientedRectangle(const Vec2& centre,
                          const Vec2& axis,
                          double half_along,
                          double half_across);
// The polygon shrunk (negative) or grown by moving each vertex along its
// bisector; good for convex polygons and gentle blobs.
Polygon OffsetPolygon(const Polygon& polygon, double offset);

// Cubic Bezier sampled at roughly `spacing`; the end points are exact.
Polyline CubicBezier(
    const Vec2& p0, const Vec2& p1, const Vec2& p2, const Vec2& p3, double spacing);

struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool Overlaps(const Box& o, double margin) const {
    return x0 - margin <= o.x1 && o.x0 - margin <= x1 && y0 - margin <= o.y1 && o.y0 - margin <= y1;
  }
  bool Contains(const Vec2& p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
};
Box BoundsOf(const std::vector<Vec2>& points);

// Clips a polyline to an axis-aligned rectangle; returns the inside pieces in
// order (each with >= 2 points). Original vertices are kept exactly.
std::vector<Polyline> ClipPolylineToBox(const Polyline& line, const Box& box);

}  // namespace survey::sim::internal
