// Internal to store: the roads.spline blob (schema/README.md, "spline blob"):
//   u8 format (1), u8 degree, u32 knot count K, u32 control point count C,
//   f64 origin longitude (deg), f64 origin latitude (deg), f64 origin height
//   (m), K x f64 knots (m), C x (f64 east, f64 north) control points (m);
// all little-endian, K == C + degree + 1.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "survey/store/records.h"

namespace survey::store::internal {

constexpr uint8_t kSplineFormat = 1;

// Clears `out` for a record without control points (stored as NULL).
void WriteSplineBlob(const SplineRecord& spline, std::vector<uint8_t>* out);
// False if the blob is malformed or of an unknown format.
bool ReadSplineBlob(const uint8_t* data, size_t size, SplineRecord* spline);

}  // namespace survey::store::internal
