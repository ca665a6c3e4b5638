// Road consensus across surveys, for stable ship files (survey ship
// --stable K): the roads of a base survey seen in at least K surveys.
//
// Each survey of the store ingested before the base survey is diffed with it
// (Diff: the misregistration between the two removed, then the roads matched
// by centreline within road_buffer_m and direction, the overlap being the
// matched share of the base road's length). A base road is seen in that
// survey when its overlap is at least min_overlap; it is stable when it is
// seen in at least K surveys, the base survey counting as one. Intersection
// lineage (ingest/lineage.h) decides the intersections; this decides roads
// even where no intersection repeats (NAIP's section-line roads).
#pragma once

#include <string>
#include <vector>

#include "survey/diff/diff.h"
#include "survey/store/store.h"

namespace survey::diff {

struct StableRoadsOptions {
  DiffOptions diff;
  double min_overlap = 0.5;  // (0, 1]
  void Check() const;        // throws OptionError
};

struct StableRoads {
  std::vector<store::RoadId> road_ids;  // of the base survey, ascending
  int base_roads = 0;
  // Per survey compared: "NAME: M of N base roads seen (misregistration
  // METHOD)"; a survey that does not overlap the base survey says so.
  std::vector<std::string> notes;
};

// K >= 1; surveys with an id below the base survey's are compared.
StableRoads FindStableRoads(const store::Store& store,
                            const store::SurveyRecord& base,
                            int k,
                            const StableRoadsOptions& options);

}  // namespace survey::diff
