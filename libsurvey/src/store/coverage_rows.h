// Internal to store: writing a tile's coverage inside WriteTile's transaction.
#pragma once

#include "survey/store/coverage.h"

#include "sqlite.h"

namespace survey::store::internal {

// Throws CheckError for a malformed coverage.
void WriteTileCoverage(Database& db, SurveyId survey, TileId tile, const TileCoverage& coverage);

}  // namespace survey::store::internal
