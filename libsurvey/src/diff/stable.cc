#include "survey/diff/stable.h"

#include <algorithm>

#include "survey/util/error.h"

namespace survey::diff {

void StableRoadsOptions::Check() const {
  diff.Check();
  if (!(min_overlap > 0 && min_overlap <= 1))
    throw OptionError(StrCat("stable roads: min_overlap ", min_overlap, ": want (0, 1]"));
}

StableRoads FindStableRoads(const store::Store& store,
                            const store::SurveyRecord& base,
                            int k,
                            const StableRoadsOptions& o) {
  o.Check();
  if (k < 1) throw OptionError(StrCat("stable roads: K = ", k, ": want K >= 1"));
  const SurveyData newer = LoadSurvey(store, base.name);
  StableRoads result;
  result.base_roads = static_cast<int>(newer.roads.size());
  std::vector<int> seen(newer.roads.size(), 1);  // the base survey itself
  for (const store::SurveyRecord& s : store.Surveys()) {
    if (s.id >= base.id) continue;
    const SurveyData older = LoadSurvey(store, s.name);
    DiffResult d;
    try {
      d = Diff(older, newer, o.diff);
    } catch (const InputError& e) {
      // Disjoint surveys (or no features at all): nothing seen there.
      result.notes.push_back(StrCat(s.name, ": ", e.what()));
      continue;
    }
    int matched = 0;
    for (size_t j = 0; j < newer.roads.size(); ++j) {
      if (d.to_road_overlap[j] < o.min_overlap) continue;
      ++seen[j];
      ++matched;
    }
    const ingest::Misregistration& m = d.misregistration;
    result.notes.push_back(StrCat(s.name,
                                  ": ",
                                  matched,
                                  " of ",
                                  newer.roads.size(),
                                  " base roads seen (misregistration ",
                                  m.method.empty() ? "none" : m.method,
                                  ", ",
                                  m.pairs,
                                  " inliers)"));
  }
  for (size_t j = 0; j < newer.roads.size(); ++j) {
    if (seen[j] >= k) result.road_ids.push_back(newer.roads[j].id);
  }
  std::sort(result.road_ids.begin(), result.road_ids.end());
  return result;
}

}  // namespace survey::diff
