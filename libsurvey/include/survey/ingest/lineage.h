// Versioning: the intersections of a new survey are matched to those of the
// earlier surveys in the store, so one physical intersection keeps one
// lineage id across years.
//
// References: for every lineage seen before the survey, its latest member
// (highest survey id), near the survey's extent. Work is in metres, in the
// east/north tangent plane at the extent's centre.
//  1. Misregistration: the survey's global offset t (reference = new + t) is
//     estimated robustly by EstimateMisregistration (misregistration.h, the
//     estimator survey diff shares, translation only here): pairs are nearest references of equal
//     branch count within search_radius_m of p + t (t = 0 first); t becomes their component-wise
//     median, then the mean of the pairs within inlier_m of it, iterated `iterations` times. Fewer
//     than min_pairs pairs: t = 0.
//  2. Matching: pairs (new + t, reference) within match_radius_m with equal
//     branch count and branch azimuths agreeing within max_azimuth_diff_deg
//     (best cyclic alignment of the sorted lists) are taken closest first,
//     one to one. With allow_branch_subset, an intersection of 3 or more
//     branches also matches one with more, when all its branches agree with
//     some of the other's (a branch not extracted in one year, or a road
//     built since, does not break the lineage; the changed branch count stays
//     visible in the two records); equal counts are taken before those.
//     Last, with partial_radius_m > 0, intersections of 3 or more branches
//     that close (within partial_radius_m) whose branches agree but for one
//     of the smaller's (all but one in common).
//     A matched intersection gets the reference's lineage id and
//     persistence + 1; the others keep their own lineage (persistence 1).
// Roads keep their own lineages (not matched yet).
#pragma once

#include <string>
#include <vector>

#include "survey/store/store.h"

namespace survey::ingest {

struct LineageOptions {
  double search_radius_m = 20.0;
  double inlier_m = 3.0;
  int iterations = 5;
  int min_pairs = 5;
  // Above how far one junction moves between two extractions (a road mask
  // shifted onto the verge, a junction pulled by a driveway: about 10 m on
  // Joplin 2009/2011) and below the spacing of distinct junctions with the
  // same branch structure (staggered T's, 15 m and more apart, have opposite
  // stems). The tuning figures are in BENCHMARKS.md.
  double match_radius_m = 10.0;
  // Branch azimuths of one road junction extracted from two imagery years
  // differ more than the synthetic truth suggests (~1 deg there): on real
  // imagery up to the mid 20s of degrees for curved or tree-covered branches,
  // while different roads differ by 35 deg and more (BENCHMARKS.md).
  double max_azimuth_diff_deg = 30.0;
  bool allow_branch_subset = true;
  // Last, intersections of 3 or more branches within this distance that
  // have all but one of the smaller one's branches in common (one branch
  // missed in each year, or one false branch: a T seen with its stem and a
  // different third branch each year). Close, because sharing all but one
  // branch is weak evidence farther out. 0 = off.
  double partial_radius_m = 4.0;
  void Check() const;  // throws OptionError
};

struct LineageResult {
  double offset_east_m = 0.0;  // t: reference = new + t
  double offset_north_m = 0.0;
  int pairs = 0;                    // inlier pairs behind t
  int matched = 0;                  // intersections that joined a lineage
  int reference_intersections = 0;  // lineage heads considered
  int survey_intersections = 0;
};

// The matcher itself, without a store: the intersections of a new survey
// (`fresh`) against the lineage heads of the earlier surveys (`references`,
// one record per lineage, e.g. LineageHeads; their order does not matter).
// Steps 1 and 2 above in the tangent plane at the centre of `fresh`'s
// extent. `updates` are the matched fresh records' new lineage ids and
// persistences, sorted by feature id.
struct LineageMatch {
  LineageResult result;
  std::vector<store::LineageUpdate> updates;
};
LineageMatch MatchIntersections(const std::vector<store::IntersectionRecord>& fresh,
                                const std::vector<store::IntersectionRecord>& references,
                                const LineageOptions& options = {});

// Where the references of `fresh` are looked for: its lon/lat extent grown by
// twice (search_radius_m + match_radius_m), clamped to the globe. `fresh`
// must not be empty.
store::LonLatBox LineageSearchBox(const std::vector<store::IntersectionRecord>& fresh,
                                  const LineageOptions& options);

// The lineage heads before `survey` among `candidates`: per lineage its
// member of the highest survey id below `survey`, ordered by lineage id.
std::vector<store::IntersectionRecord> LineageHeads(
    std::vector<store::IntersectionRecord> candidates, store::SurveyId survey);

// The store adapter: matches `survey` (already written) to the earlier
// surveys (MatchIntersections on its intersections and the LineageHeads in
// its LineageSearchBox), updates its intersections' lineages and records the
// result in the survey_alignments table, all in one transaction
// (Store::RecordAlignment; read it back with Store::Alignment). No earlier
// survey: nothing changes and a zero result is returned (and recorded).
// Throws as Store does.
LineageResult MatchLineages(store::Store& store,
                            store::SurveyId survey,
                            const LineageOptions& options = {});

}  // namespace survey::ingest
