// The named steps of Ingest (ingest.h) around the tile loop: where a run
// starts in the store (a new survey or a --resume), the record of a new
// survey, the tiles to extract and the ids a resumed tile gets back. Ingest
// runs them in this order; each is testable on its own.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "survey/ingest/ingest.h"
#include "survey/raster/survey_source.h"
#include "survey/raster/tiling.h"
#include "survey/store/store.h"

namespace survey::ingest {

// Where a run starts: the survey and, for --resume, the keys of its tiles
// already written and their stored intersection ids (id order).
struct StartPoint {
  store::SurveyId survey = store::kInvalidSurveyId;
  std::set<std::string> completed;
  std::map<std::string, std::vector<store::IntersectionId>> completed_ids;
};

// --resume of o.survey_name: InputError when there is no such survey or it is
// complete, OptionError naming the option when --date or a recorded
// parameter (`parameters`, the JSON Ingest records) differs from the first
// run's.
StartPoint ResumePoint(const store::Store& store,
                       const IngestOptions& o,
                       const std::string& parameters);

// A new survey: InputError naming the existing one when o.survey_name is
// taken (checked before the inputs are hashed; CreateSurvey checks again).
void RefuseExistingSurvey(const store::Store& store, const IngestOptions& o);

// The record of a new survey: name, date and sensor from `o`, every source
// file with its SHA-256 and size, GSD, CRS, `parameters`, the model's
// SHA-256 (of o.model_path, or of the bundled model's YAML chosen for the
// source's layout and GSD) and the software version.
store::SurveyRecord NewSurveyRecord(const IngestOptions& o,
                                    const raster::SurveySource& source,
                                    const std::string& parameters);

// The tiles to extract, in tiling order: the shard's (all unsharded), less
// the `completed` ones when sharded, which are counted in *skipped.
std::vector<int> TilesToExtract(const IngestOptions& o,
                                const raster::TileGrid& grid,
                                const std::set<std::string>& completed,
                                int* skipped);

// The stored ids of a resumed tile (`stored`, id order) given back to the
// extracted `intersections` in the order WriteTile assigned them
// (store::IntersectionWriteOrder). CheckError naming `key` when the counts
// differ (the tile no longer extracts as it did).
std::vector<store::IntersectionId> ResumedTileIds(
    const std::vector<store::IntersectionId>& stored,
    const std::vector<store::IntersectionRecord>& intersections,
    const std::string& key);

}  // namespace survey::ingest
