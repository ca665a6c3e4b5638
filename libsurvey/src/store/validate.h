// Internal to store: contract checks of the records a caller writes. Each
// throws CheckError naming the record and the broken rule.
#pragma once

#include <cstddef>

#include "survey/store/records.h"

namespace survey::store::internal {

void CheckSurvey(const SurveyRecord& survey);
// The spline rules of records.h: degree [1, 255], K = C + degree + 1, at
// least one control point, a valid origin, finite values, non-decreasing
// knots. CheckRoad enforces them on write; the blob decoders refuse a blob
// that breaks them as malformed.
bool IsValidSpline(const SplineRecord& spline);
void CheckIntersection(const IntersectionRecord& intersection, size_t index);
// `n_tile_intersections`: how many intersections the same tile writes.
void CheckRoad(const RoadRecord& road, size_t index, size_t n_tile_intersections);

}  // namespace survey::store::internal
