// survey diff: the structural change between two surveys (imagery years) of
// the feature store, from the same store or from two store files.
//
// Frame: one east/north tangent plane (eval::LocalFrame) at the centre of the
// older ("from") survey's features; metres, azimuths clockwise from north.
//  1. Misregistration: EstimateMisregistration (ingest/misregistration.h, the
//     estimator lineage matching uses) of the newer ("to") survey's
//     intersections onto the older's, with rotation (and optionally scale):
//     A(to) ~ from. Everything of the newer survey is compared through A.
//     With fewer than min_intersection_pairs inlier pairs, A comes from the
//     roads' centrelines (EstimateMisregistrationFromCentrelines) instead;
//     the summary's misregistration.method says which; with neither, and
//     the rasters given (from_image, to_image), from the rasters' phase
//     correlation (raster_registration.h).
//  2. Intersections: pairs within intersection_radius_m after A, closest
//     first and one to one; equal branch counts whose azimuths (rotated by A)
//     agree within max_azimuth_diff_deg under the best cyclic alignment are
//     unchanged, taken first; then pairs that share all but one branch of the
//     smaller (at least two) are changed ("branch_added", "branch_lost" or
//     "branch_angles").
//  3. Roads: each centreline is sampled every sample_step_m; a sample is
//     matched when a centreline of the other survey passes within
//     road_buffer_m in a direction within road_direction_deg. The overlap
//     fraction is the matched share of the length (the shared length of the
//     two centrelines, not their ends). Unmatched runs shorter than
//     min_change_length_m are ignored (junction ends, tile seams).
//  4. Kinds. What a survey "saw" at a point is its tile_coverage cell there
//     (cells of about 8 m): covered when min_usable_pct of the cell's pixels
//     were valid and classified; road pixels when road_evidence_pct of those
//     were road. Along a branch: samples 12, 18, 24 and 30 m out; road when
//     three of the four show road pixels.
//     An older intersection without a counterpart is not_observed when the
//     newer survey did not see its position, or sees road pixels along every
//     branch (debris and shadow over a street break the extraction, not the
//     street), or when the older survey itself shows no road pixels along one
//     of its branches (two of four samples: an extraction artefact). Else the
//     newer survey's road arms there are counted (RoadArms: every 10 deg,
//     road pixels at 15 and 22 m; runs of road directions): with at least
//     three arms a junction is still there, not extracted: not_observed when
//     none of its branches is clearly gone (three samples seen, at most one
//     with road pixels), changed ("branch_lost") when one is and the arms
//     are fewer than its branches. Otherwise not_observed when a branch
//     sample runs off the newer survey's pixels, else removed. A newer one
//     without a counterpart: the same tests with the surveys swapped
//     ("branch_added"), else added.
//     A changed pair (branch counts or angles) whose unpaired branches all
//     still show road pixels in the other survey is unchanged (not extracted
//     there), and one with an unpaired branch the other survey did not see
//     is not_observed.
//     Roads: overlap >= unchanged_overlap unchanged; unmatched stretches
//     (>= min_change_length_m) are split into not seen, road pixels present
//     and gone; an older road with less than min_change_length_m gone is
//     unchanged (or not_observed when its overlap is at most
//     vanished_overlap), with overlap <= vanished_overlap removed, else
//     changed ("shortened"; changed_parts holds the gone stretches); a newer
//     road likewise added or changed ("extended"); "re-routed" when a
//     shortened road and an extended one overlap each other. Unchanged roads
//     are reported once, from the older survey.
// Coverage: surveys ingested before schema version 5 (or a version-4 store
// opened read-only) have no tile_coverage; then nothing counts as seen by
// that survey: a feature without a counterpart is not_observed (never
// removed or added), the covered area is 0, and DiffResult::coverage_source
// says so.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "survey/ingest/misregistration.h"
#include "survey/store/store.h"

namespace survey::diff {

struct DiffOptions {
  bool estimate_rotation = true;
  bool estimate_scale = false;
  double search_radius_m = 20.0;  // misregistration pair search
  double inlier_m = 3.0;
  // Fewer intersection inlier pairs than this: the misregistration from the
  // road centrelines instead (EstimateMisregistrationFromCentrelines).
  int min_intersection_pairs = 8;
  double intersection_radius_m = 8.0;
  double max_azimuth_diff_deg = 30.0;
  double road_buffer_m = 5.0;
  double road_direction_deg = 30.0;
  double sample_step_m = 2.0;
  double min_change_length_m = 15.0;
  double unchanged_overlap = 0.8;
  double vanished_overlap = 0.2;
  double min_usable_pct = 50.0;
  double road_evidence_pct = 15.0;
  // The two surveys' rasters, optional: with both, when neither the
  // intersections nor the centrelines give the misregistration, phase
  // correlation of the rasters does (raster_registration.h, method
  // "rasters").
  std::string from_image, to_image;
  void Check() const;  // throws OptionError naming the option
};

// One survey's features as read from its store.
struct SurveyData {
  std::string store_path;
  store::SurveyRecord survey;
  std::vector<store::IntersectionRecord> intersections;
  std::vector<store::RoadRecord> roads;
  std::vector<store::TileCoverage> coverage;
  int tiles_done = 0, tiles_failed = 0;
};

// Reads survey `name` of an open store. "" picks the store's only survey.
// Throws InputError for an unknown name (listing the store's surveys) or an
// empty store, OptionError when the store holds several and no name is given.
SurveyData LoadSurvey(const store::Store& store, const std::string& name);

enum class Kind { kUnchanged, kAdded, kRemoved, kChanged, kNotObserved };
const char* KindName(Kind kind);  // "unchanged", "added", ...
constexpr int kKinds = 5;

struct Change {
  bool road = false;
  Kind kind = Kind::kUnchanged;
  std::string change;                // detail, see above; "" if none
  std::string reason;                // why not_observed (or why not removed/added)
  int64_t from_id = 0, to_id = 0;    // 0 = none
  std::vector<int64_t> matched_ids;  // roads: the other survey's roads overlapping
  // Geometry as stored in the feature's own survey (older survey for
  // from_id != 0, else newer), lon/lat.
  std::vector<store::LonLat> geometry;
  double distance_m = -1.0;  // intersections: after alignment
  int from_branches = -1, to_branches = -1;
  double azimuth_diff_deg = -1.0;  // intersections: worst branch after the rotation
  double length_m = 0.0;           // roads
  double overlap = -1.0;           // roads: matched share of the length
  double unmatched_m = 0.0;        // roads: length of the unmatched stretches kept
  // Changed roads: the stretches gone (shortened) or new (extended), lon/lat
  // in the feature's own survey.
  std::vector<std::vector<store::LonLat>> changed_parts;
};

struct DiffResult {
  std::string from_label, to_label;  // "store:survey"
  store::LonLat frame_origin;
  ingest::Misregistration misregistration;  // to -> from, in the frame
  std::vector<Change> changes;
  std::array<int, kKinds> intersections_by_kind{};
  std::array<int, kKinds> roads_by_kind{};
  std::array<double, kKinds> road_length_m_by_kind{};
  int from_intersections = 0, to_intersections = 0, from_roads = 0, to_roads = 0;
  // Each road's matched share of its length (step 3's overlap), by index in
  // SurveyData::roads of the older and the newer survey.
  std::vector<double> from_road_overlap, to_road_overlap;
  double covered_km2 = 0.0;     // the newer survey's usable area over the older's extent
  std::string coverage_source;  // "tile_coverage" or "unknown: ..."
};

// Throws InputError when the surveys do not overlap (disjoint extents).
DiffResult Diff(const SurveyData& from, const SurveyData& to, const DiffOptions& options);

// RFC 7946 GeoJSON: one feature per change, properties kind, feature
// ("intersection" or "road"), change, reason, from_id, to_id, matched_ids,
// distance_m, from_branches, to_branches, azimuth_diff_deg, length_m,
// overlap, unmatched_m.
std::string ChangesGeoJson(const DiffResult& result);
// The summary (counts by kind, misregistration with its uncertainty, covered
// area, road lengths by kind), JSON.
std::string SummaryJson(const DiffResult& result);
// The rows of the store's change layers.
std::vector<store::ChangeRow> ChangeRows(const DiffResult& result);

}  // namespace survey::diff
