// Internal to store: contract checks of the records a caller writes. Each
// throws CheckError naming the record and the broken rule.
#pragma once

#include <cstddef>

#include "survey/store/records.h"

namespace survey::store::internal {

void CheckSurvey(const SurveyRecord& survey);
void CheckIntersection(const IntersectionRecord& intersection, size_t index);
// `n_tile_intersections`: how many intersections the same tile writes.
void CheckRoad(const RoadRecord& road, size_t index, size_t n_tile_intersections);

}  // namespace survey::store::internal
