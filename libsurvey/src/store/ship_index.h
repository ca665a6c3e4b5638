// Internal to store: the in-memory index of a ship file's intersections that
// OpenShipFile builds once the file is verified (ship_file.h,
// ShipOpenOptions). A ship file is immutable while open, so its intersection
// positions can be read once into an implicit k-d tree (the points sorted by
// recursive medians, alternately on longitude and latitude) and queried
// without SQLite's R-tree:
//  - kPositions keeps position, id and survey of each intersection
//    (kPositionBytes each) and reads the hits' rows by rowid with one
//    prepared statement per query;
//  - kDescriptors also keeps the rest of the row (ids, height, the branch
//    blob as stored: kDescriptorBytes plus the blob each), so a query reads
//    nothing from the file.
// Both give exactly what the R-tree path gives: the candidates are the
// points inside the region's bounding box, each tested with the region's own
// exact test, and every record is decoded from the file's values by the same
// code (rows.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "survey/store/query.h"
#include "survey/store/records.h"
#include "survey/store/ship_file.h"

#include "sqlite.h"

namespace survey::store::internal {

class EllipseRegion;

class ShipIntersectionIndex {
 public:
  // Memory per intersection of each layout (the vectors' payload), used to
  // decide whether a layout fits the budget before reading.
  static constexpr size_t kPositionBytes = 32;
  static constexpr size_t kDescriptorBytes = 56;

  // Reads every intersection of the open ship file `db` (one scan) into the
  // layout `kind` (kPositions or kDescriptors). Returns nullopt, having
  // freed what it read, when the layout would take more than
  // `max_memory_bytes`. Throws InputError naming the feature for a malformed
  // row (a query would throw the same on reaching it).
  static std::unique_ptr<ShipIntersectionIndex> Build(Database& db,
                                                      ShipIndex kind,
                                                      int64_t max_memory_bytes);

  ShipIndex kind() const { return kind_; }
  size_t size() const { return points_.size(); }
  // The bytes the index holds (vectors' capacities and the statement's
  // nothing): what ShipOpenOptions::max_index_memory_bytes bounds.
  size_t memory_bytes() const;

  // As Store::QueryEllipse and Store::QueryBox on the file: by id.
  std::vector<IntersectionRecord> QueryEllipse(const EllipseRegion& region, SurveyId survey);
  std::vector<IntersectionRecord> QueryBox(const LonLatBox& box, SurveyId survey);

 private:
  struct Point {
    double lon_deg;
    double lat_deg;
    int64_t id;
    int64_t survey_id;
  };
  // The rest of a row (kDescriptors), in the points' order.
  struct Descriptor {
    int64_t lineage_id;
    int64_t height_mm;
    int32_t persistence;
    uint32_t branches_offset;  // into branches_; the blob's size is 2 + 4 x its count byte
  };
  static_assert(sizeof(Point) == kPositionBytes, "kPositionBytes");
  static_assert(sizeof(Point) + sizeof(Descriptor) == kDescriptorBytes, "kDescriptorBytes");

  ShipIntersectionIndex(Database& db, ShipIndex kind);
  void BuildTree();
  // Calls visit(k) for every point k inside the box (edges included).
  template <typename Visit>
  void ForEachInBox(const LonLatBox& box, const Visit& visit) const;
  template <typename Keep>
  std::vector<IntersectionRecord> Query(const LonLatBox& box, SurveyId survey, const Keep& keep);
  void Decode(size_t k, IntersectionRecord* record);  // kDescriptors
  // kPositions: the rows of points `hits`, decoded into `out` (as many), by id.
  void ReadRows(const std::vector<size_t>& hits, std::vector<IntersectionRecord>* out);

  Database& db_;
  ShipIndex kind_;
  std::vector<Point> points_;            // in k-d order
  std::vector<Descriptor> descriptors_;  // kDescriptors: same order
  std::vector<uint8_t> branches_;        // kDescriptors: the branch blobs
  std::unique_ptr<Statement> by_ids_;    // kPositions: the rows of a JSON array of fids
};

}  // namespace survey::store::internal
