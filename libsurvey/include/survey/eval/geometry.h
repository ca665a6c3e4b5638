// Planar geometry for evaluation: a local metric frame about the data, and a
// grid index for nearest-segment queries on polylines.
//
// Frame: every evaluation runs in one local east-north tangent plane (ENU,
// GeographicLib::LocalCartesian on WGS84, height 0) about the centre of the
// inputs. x is east and y north, in metres; azimuths are clockwise from +y,
// i.e. from true north at the frame's origin. Over a scene of a few km the
// plane's scale error is below 1e-6 and the rotation of local north against +y
// below 0.05 deg, well under the tolerances evaluated here.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <unordered_map>
#include <vector>

#include "survey/util/angles.h"

namespace survey::eval {

// A point of the local frame: x east, y north, metres.
using Vec2 = Eigen::Vector2d;
// A polyline in the local frame, metres. Consecutive points may coincide.
using Polyline = std::vector<Vec2>;

// Local east-north tangent plane at a WGS84 point (height 0).
class LocalFrame {
 public:
  // lon0_deg in [-180, 180], lat0_deg in [-90, 90]; throws CheckError
  // otherwise.
  LocalFrame(double lon0_deg, double lat0_deg);
  ~LocalFrame();
  LocalFrame(const LocalFrame&) = delete;
  LocalFrame& operator=(const LocalFrame&) = delete;

  // (east, north) in metres of a WGS84 point at height 0.
  Vec2 EnuFromLonLat(double lon_deg, double lat_deg) const;
  // Inverse of EnuFromLonLat (the point is taken at frame height 0).
  void LonLatFromEnu(const Vec2& enu_m, double* lon_deg, double* lat_deg) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Length of a polyline, metres.
double PolylineLength(const Polyline& line);

// Distance from p to segment [a, b]; *t receives the parameter in [0, 1] of
// the closest point a + t (b - a) (0 for a degenerate segment).
double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b, double* t = nullptr);

// Azimuth of direction d, degrees clockwise from +y (north) in [0, 360)
// (util/angles.h).
inline double AzimuthDeg(const Vec2& d) { return survey::AzimuthDeg(d.x(), d.y()); }

// Absolute difference of two azimuths on the circle, degrees in [0, 180].
using survey::AngleDifferenceDeg;

// Result of SegmentIndex::Nearest.
struct NearestSegment {
  bool found = false;
  int polyline = -1;  // index into the indexed polylines
  int segment = -1;   // segment k joins points k and k + 1
  double t = 0.0;     // parameter of the closest point on the segment, [0, 1]
  double distance_m = std::numeric_limits<double>::infinity();
  Vec2 point_m = Vec2::Zero();  // the closest point
};

// Key of the grid cell (ix, iy) for a hash map: ix in the high 32 bits, iy in
// the low. Computed on unsigned values: shifting a negative int64 left is
// undefined in C++17 (UBSan reported it for cells west or south of 0).
inline int64_t GridCellKey(int64_t ix, int64_t iy) {
  return static_cast<int64_t>((static_cast<uint64_t>(ix) << 32) ^
                              (static_cast<uint64_t>(iy) & 0xffffffffULL));
}

// Uniform-grid index over the segments of a set of polylines (a copy is
// kept). Built in O(total length / cell_m); a query visits the cells within
// its radius, so keep cell_m near the typical query radius. Not thread-safe
// to build, safe to query concurrently.
class SegmentIndex {
 public:
  // cell_m > 0 (throws CheckError otherwise).
  SegmentIndex(std::vector<Polyline> polylines, double cell_m);

  // The closest point of any accepted segment within max_distance_m (finite,
  // >= 0) of p; found = false if there is none. Ties go to the lowest
  // (polyline, segment). `accept`, if given, filters candidates.
  NearestSegment Nearest(const Vec2& p,
                         double max_distance_m,
                         const std::function<bool(int polyline, int segment)>& accept = {}) const;

  const std::vector<Polyline>& polylines() const { return polylines_; }

 private:
  int64_t CellOf(double v) const;

  std::vector<Polyline> polylines_;
  double cell_m_ = 1.0;
  // Global segment id -> (polyline, segment).
  std::vector<std::pair<int, int>> segments_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

}  // namespace survey::eval
