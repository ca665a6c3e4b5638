// Store contents as JSON text: the store summary (`survey info`), intersection
// records as a JSON list (`survey query --format json`) and intersection and
// road records as RFC 7946 GeoJSON in WGS84 lon/lat (`survey export-geojson`,
// `survey query`). Coordinates are written with 12 significant digits; every
// text ends in a newline.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "survey/store/records.h"
#include "survey/store/store.h"

namespace survey::store {

// Store::Info() and each survey's alignment (Store::Alignment) as one JSON
// object, indented by 2: path (store.path()), schema_version, counts,
// extent (W S E N or null) and per survey its record, counts and alignment.
std::string InfoJson(const Store& store);

// {"count": N, "intersections": [...]}: each record's ids, lineage,
// persistence, position, height, ECEF and branch descriptors, indented by 2.
std::string IntersectionsJson(const std::vector<IntersectionRecord>& intersections);

// Survey names by id, for the "survey" property of GeoJSON features.
std::map<SurveyId, std::string> SurveyNames(const Store& store);

// One FeatureCollection: the intersections first (Points), then the roads
// (LineStrings), properties as the layers' columns; `names` gives each
// record's "survey" ("" for an id it does not hold). Compact.
std::string FeaturesGeoJson(const std::map<SurveyId, std::string>& names,
                            const std::vector<IntersectionRecord>& intersections,
                            const std::vector<RoadRecord>& roads);

}  // namespace survey::store
