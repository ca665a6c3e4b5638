// Internal to store: the compact blobs of a ship file (schema/ship/README.md),
// all little-endian:
//   intersections.branches, format 1: u8 format (1), u8 branch count n, then
//     n x (u16 azimuth in 0.01 deg [0, 35999], u16 width in cm), by azimuth.
//   roads.spline, format 2: u8 format (2), u8 degree p, u16 knot count K,
//     u16 control point count C (K = C + p + 1), f64 origin longitude (deg),
//     f64 origin latitude (deg), f32 origin height (m), K x f32 knots (m),
//     C x (f32 east, f32 north) control points (m).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "survey/store/records.h"

namespace survey::store::internal {

constexpr uint8_t kShipBranchesFormat = 1;
constexpr uint8_t kShipSplineFormat = 2;

// Quantises the branches (azimuths wrapped to [0, 360) after rounding, then
// sorted with their widths). Throws CheckError for a width outside
// [0, 655.35] m or more than 255 branches.
void EncodeShipBranches(const IntersectionRecord& x, std::vector<uint8_t>* out);
// Sets azimuths, widths and the gaps recomputed from the azimuths. False if
// the blob is malformed.
bool DecodeShipBranches(const uint8_t* data, size_t size, IntersectionRecord* x);

// Clears `out` for a record without control points (stored as NULL).
// Throws CheckError for more than 65535 knots.
void EncodeShipSpline(const SplineRecord& spline, std::vector<uint8_t>* out);
bool DecodeShipSpline(const uint8_t* data, size_t size, SplineRecord* spline);

}  // namespace survey::store::internal
