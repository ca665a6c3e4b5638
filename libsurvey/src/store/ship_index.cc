#include "ship_index.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>

#include "survey/util/error.h"

#include "ellipse.h"
#include "rows.h"

namespace survey::store::internal {
namespace {

// Points per leaf of the k-d tree: a leaf's points are tested one by one
// (a few ns each), so small leaves buy little.
constexpr size_t kLeafSize = 8;

}  // namespace

ShipIntersectionIndex::ShipIntersectionIndex(Database& db, ShipIndex kind) : db_(db), kind_(kind) {}

std::unique_ptr<ShipIntersectionIndex> ShipIntersectionIndex::Build(Database& db,
                                                                    ShipIndex kind,
                                                                    int64_t max_memory_bytes) {
  SURVEY_CHECK(kind == ShipIndex::kPositions || kind == ShipIndex::kDescriptors)
      << "ship index kind";
  int64_t count = 0;
  {
    Statement s(db, "SELECT COUNT(*) FROM intersections");
    Cursor c(s);
    if (c.Step()) count = c.Int(0);
  }
  const bool descriptors = kind == ShipIndex::kDescriptors;
  const int64_t fixed =
      count * static_cast<int64_t>(descriptors ? kDescriptorBytes : kPositionBytes);
  if (fixed > max_memory_bytes) return nullptr;
  std::unique_ptr<ShipIntersectionIndex> index(new ShipIntersectionIndex(db, kind));
  index->points_.reserve(static_cast<size_t>(count));
  if (descriptors) index->descriptors_.reserve(static_cast<size_t>(count));
  // Rowid order: the file's pages in order, one pass.
  Statement s(db, StrCat("SELECT ", kShipIntersectionColumns, " FROM intersections AS i"));
  Cursor c(s);
  IntersectionRecord scratch;
  int64_t rows = 0;
  while (c.Step()) {
    ++rows;
    const LonLat p = ReadIntersectionPosition(c, db);
    // No box holds a non-finite position (and the R-tree none at all); in
    // the tree it would break the medians' ordering.
    if (!std::isfinite(p.lon_deg) || !std::isfinite(p.lat_deg)) continue;
    const ShipIntersectionValues v = ShipIntersectionValuesOf(c);
    index->points_.push_back({p.lon_deg, p.lat_deg, v.id, v.survey_id});
    if (!descriptors) continue;
    // Decoded once here, so a malformed row fails the open, not a query,
    // and the blob's size follows from its count byte.
    DecodeShipIntersection(v, db, p, &scratch);
    const size_t offset = index->branches_.size();
    if (fixed + static_cast<int64_t>(offset + v.branches_size) > max_memory_bytes ||
        offset + v.branches_size > std::numeric_limits<uint32_t>::max()) {
      return nullptr;
    }
    index->descriptors_.push_back(
        {v.lineage_id, v.height_mm, v.persistence, static_cast<uint32_t>(offset)});
    index->branches_.insert(index->branches_.end(), v.branches, v.branches + v.branches_size);
  }
  SURVEY_CHECK(rows == count && index->points_.size() <= std::numeric_limits<uint32_t>::max())
      << db.path() << ": intersections counted " << count << ", read " << rows;
  index->branches_.shrink_to_fit();
  index->BuildTree();
  if (!descriptors) {
    index->by_ids_ = std::make_unique<Statement>(
        db,
        StrCat("SELECT ",
               kShipIntersectionColumns,
               " FROM intersections AS i WHERE i.fid IN (SELECT value FROM json_each(?1))"));
  }
  return index;
}

size_t ShipIntersectionIndex::memory_bytes() const {
  return points_.capacity() * sizeof(Point) + descriptors_.capacity() * sizeof(Descriptor) +
         branches_.capacity();
}

// Node [lo, hi) splits at its median mid = (lo + hi) / 2 on longitude at
// even depths, latitude at odd ones: the points of [lo, mid) are <=
// points_[mid] on that axis, those of [mid + 1, hi) >= it, and each side is a
// node of its own. Built on an order of the points, then applied to the
// points and their descriptors.
void ShipIntersectionIndex::BuildTree() {
  std::vector<uint32_t> order(points_.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<uint32_t>(k);
  struct Range {
    size_t lo, hi;
    int depth;
  };
  std::vector<Range> todo = {{0, order.size(), 0}};
  while (!todo.empty()) {
    const Range r = todo.back();
    todo.pop_back();
    if (r.hi - r.lo <= kLeafSize) continue;
    const size_t mid = r.lo + (r.hi - r.lo) / 2;
    const bool lon = r.depth % 2 == 0;
    std::nth_element(order.begin() + static_cast<std::ptrdiff_t>(r.lo),
                     order.begin() + static_cast<std::ptrdiff_t>(mid),
                     order.begin() + static_cast<std::ptrdiff_t>(r.hi),
                     [&](uint32_t a, uint32_t b) {
                       return lon ? points_[a].lon_deg < points_[b].lon_deg
                                  : points_[a].lat_deg < points_[b].lat_deg;
                     });
    // The median stays at mid: the children are the ranges either side.
    todo.push_back({r.lo, mid, r.depth + 1});
    todo.push_back({mid + 1, r.hi, r.depth + 1});
  }
  std::vector<Point> points(points_.size());
  for (size_t k = 0; k < order.size(); ++k) points[k] = points_[order[k]];
  points_ = std::move(points);
  if (!descriptors_.empty()) {
    std::vector<Descriptor> descriptors(descriptors_.size());
    for (size_t k = 0; k < order.size(); ++k) descriptors[k] = descriptors_[order[k]];
    descriptors_ = std::move(descriptors);
  }
}

template <typename Visit>
void ShipIntersectionIndex::ForEachInBox(const LonLatBox& box, const Visit& visit) const {
  struct Node {
    size_t lo, hi;
    int depth;
  };
  Node stack[128];
  int top = 0;
  stack[top++] = {0, points_.size(), 0};
  const auto test = [&](size_t k) {
    const Point& p = points_[k];
    if (p.lon_deg >= box.lon_min_deg && p.lon_deg <= box.lon_max_deg &&
        p.lat_deg >= box.lat_min_deg && p.lat_deg <= box.lat_max_deg) {
      visit(k);
    }
  };
  while (top > 0) {
    const Node n = stack[--top];
    if (n.hi - n.lo <= kLeafSize) {
      for (size_t k = n.lo; k < n.hi; ++k) test(k);
      continue;
    }
    const size_t mid = n.lo + (n.hi - n.lo) / 2;
    test(mid);
    const bool lon = n.depth % 2 == 0;
    const double split = lon ? points_[mid].lon_deg : points_[mid].lat_deg;
    const double min = lon ? box.lon_min_deg : box.lat_min_deg;
    const double max = lon ? box.lon_max_deg : box.lat_max_deg;
    // Depth is at most log2(size / kLeafSize) + 1 (< 64), two pushes a level.
    if (max >= split) stack[top++] = {mid + 1, n.hi, n.depth + 1};
    if (min <= split) stack[top++] = {n.lo, mid, n.depth + 1};
  }
}

void ShipIntersectionIndex::Decode(size_t k, IntersectionRecord* record) {
  const Point& p = points_[k];
  const LonLat position{p.lon_deg, p.lat_deg};
  const Descriptor& d = descriptors_[k];
  ShipIntersectionValues v;
  v.id = p.id;
  v.survey_id = p.survey_id;
  v.lineage_id = d.lineage_id;
  v.persistence = d.persistence;
  v.height_mm = d.height_mm;
  v.branches = branches_.data() + d.branches_offset;
  v.n_branches = v.branches[1];
  v.branches_size = 2 + 4 * static_cast<size_t>(v.n_branches);
  DecodeShipIntersection(v, db_, position, record);
}

template <typename Keep>
std::vector<IntersectionRecord> ShipIntersectionIndex::Query(const LonLatBox& box,
                                                             SurveyId survey,
                                                             const Keep& keep) {
  std::vector<size_t> hits;
  ForEachInBox(box, [&](size_t k) {
    const Point& p = points_[k];
    if ((survey == kAllSurveys || p.survey_id == survey) && keep(LonLat{p.lon_deg, p.lat_deg})) {
      hits.push_back(k);
    }
  });
  std::sort(
      hits.begin(), hits.end(), [&](size_t a, size_t b) { return points_[a].id < points_[b].id; });
  std::vector<IntersectionRecord> out(hits.size());
  if (kind_ == ShipIndex::kPositions) {
    if (!hits.empty()) ReadRows(hits, &out);
    return out;
  }
  for (size_t k = 0; k < hits.size(); ++k) Decode(hits[k], &out[k]);
  return out;
}

// The hits' rows in one statement, the ids bound as one JSON array: one
// statement step per row instead of a bind, step and reset per row (29 us
// against 43 us a query of ~20 hits, BENCHMARKS.md).
void ShipIntersectionIndex::ReadRows(const std::vector<size_t>& hits,
                                     std::vector<IntersectionRecord>* out) {
  std::string ids = "[";
  for (size_t k = 0; k < hits.size(); ++k) {
    if (k > 0) ids += ',';
    ids += std::to_string(points_[hits[k]].id);
  }
  ids += ']';
  Cursor c(*by_ids_);
  c.Bind(1, ids);
  size_t n = 0;
  while (c.Step()) {
    SURVEY_CHECK(n < out->size()) << db_.path() << ": more rows than ids";
    ReadShipIntersectionRow(c, db_, ReadIntersectionPosition(c, db_), &(*out)[n++]);
  }
  SURVEY_CHECK(n == out->size()) << db_.path() << ": " << out->size() - n
                                 << " intersections of the index not found";
  std::sort(out->begin(), out->end(), [](const IntersectionRecord& a, const IntersectionRecord& b) {
    return a.id < b.id;
  });
}

std::vector<IntersectionRecord> ShipIntersectionIndex::QueryEllipse(const EllipseRegion& region,
                                                                    SurveyId survey) {
  return Query(region.bounding_box(), survey, [&](const LonLat& p) { return region.Contains(p); });
}

std::vector<IntersectionRecord> ShipIntersectionIndex::QueryBox(const LonLatBox& box,
                                                                SurveyId survey) {
  return Query(box, survey, [&](const LonLat& p) { return box.Contains(p); });
}

}  // namespace survey::store::internal
