// Reading: whole surveys and region queries (R-tree candidates, then an exact
// test in double precision: the R-tree holds float32 boxes rounded outward).
#include <algorithm>

#include "survey/store/store.h"
#include "survey/util/error.h"

#include "ellipse.h"
#include "rows.h"
#include "store_impl.h"

namespace survey::store {

using internal::Cursor;

namespace {

// Liang-Barsky: does the segment a-b meet the box (edges included)?
bool SegmentTouchesBox(const LonLat& a, const LonLat& b, const LonLatBox& box) {
  const double dx = b.lon_deg - a.lon_deg, dy = b.lat_deg - a.lat_deg;
  double t0 = 0.0, t1 = 1.0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.lon_deg - box.lon_min_deg,
                       box.lon_max_deg - a.lon_deg,
                       a.lat_deg - box.lat_min_deg,
                       box.lat_max_deg - a.lat_deg};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

bool PolylineTouchesBox(const std::vector<LonLat>& line, const LonLatBox& box) {
  if (line.size() == 1) return box.Contains(line[0]);
  for (size_t k = 1; k < line.size(); ++k) {
    if (SegmentTouchesBox(line[k - 1], line[k], box)) return true;
  }
  return false;
}

namespace {

void BindBox(Cursor& c, const LonLatBox& box, SurveyId survey) {
  c.Bind(1, box.lon_min_deg).Bind(2, box.lat_min_deg).Bind(3, box.lon_max_deg);
  c.Bind(4, box.lat_max_deg).Bind(5, survey);
}

template <typename Record>
void SortById(std::vector<Record>* records) {
  std::sort(records->begin(), records->end(), [](const Record& a, const Record& b) {
    return a.id < b.id;
  });
}

// Runs an R-tree box statement (box_intersections, or region_intersections
// with `filter` bound) and keeps the rows whose position passes `keep`; the
// rest of a row is decoded only for those.
template <typename Keep>
std::vector<IntersectionRecord> IntersectionsIn(Store::Impl& impl,
                                                const LonLatBox& box,
                                                const internal::BoxFilter* filter,
                                                SurveyId survey,
                                                const Keep& keep) {
  Cursor c(filter != nullptr ? impl.statements->region_intersections
                             : impl.statements->box_intersections);
  BindBox(c, box, survey);
  if (filter != nullptr) c.BindPointer(6, filter, internal::kBoxFilterPointerType);
  std::vector<IntersectionRecord> out;
  while (c.Step()) {
    const LonLat p = ReadIntersectionPositionOf(impl, c);
    if (!keep(p)) continue;
    out.emplace_back();
    ReadIntersectionOf(impl, c, p, &out.back());
  }
  SortById(&out);
  return out;
}

}  // namespace

LonLat ReadIntersectionPositionOf(const Store::Impl& impl, const Cursor& row) {
  return internal::ReadIntersectionPosition(row, impl.db);
}

void ReadIntersectionOf(const Store::Impl& impl,
                        const Cursor& row,
                        const LonLat& position,
                        IntersectionRecord* record) {
  if (impl.ship_file) {
    internal::ReadShipIntersectionRow(row, impl.db, position, record);
  } else {
    internal::ReadIntersectionRow(row, impl.db, position, record);
  }
}

void ReadRoadOf(const Store::Impl& impl, const Cursor& row, RoadRecord* record) {
  if (impl.ship_file) {
    internal::ReadShipRoadRow(row, impl.db, record);
  } else {
    internal::ReadRoadRow(row, impl.db, record);
  }
}

std::vector<IntersectionRecord> Store::IntersectionsById(
    const std::vector<IntersectionId>& ids) const {
  internal::Statement s(
      impl_->db,
      StrCat("SELECT ",
             impl_->ship_file ? internal::kShipIntersectionColumns : internal::kIntersectionColumns,
             " FROM intersections AS i WHERE i.fid = ?1"));
  std::vector<IntersectionRecord> out;
  for (const IntersectionId id : ids) {
    Cursor c(s);
    c.Bind(1, id);
    if (!c.Step()) continue;
    out.emplace_back();
    ReadIntersectionOf(*impl_, c, ReadIntersectionPositionOf(*impl_, c), &out.back());
  }
  SortById(&out);
  return out;
}

std::vector<IntersectionRecord> Store::Intersections(SurveyId survey) const {
  Cursor c(impl_->statements->survey_intersections);
  c.Bind(1, survey);
  std::vector<IntersectionRecord> out;
  while (c.Step()) {
    out.emplace_back();
    ReadIntersectionOf(*impl_, c, ReadIntersectionPositionOf(*impl_, c), &out.back());
  }
  return out;
}

std::vector<RoadRecord> Store::Roads(SurveyId survey) const {
  Cursor c(impl_->statements->survey_roads);
  c.Bind(1, survey);
  std::vector<RoadRecord> out;
  while (c.Step()) {
    out.emplace_back();
    ReadRoadOf(*impl_, c, &out.back());
  }
  return out;
}

std::vector<IntersectionRecord> Store::QueryBox(const LonLatBox& box, SurveyId survey) const {
  box.Check();
  if (impl_->ship_index) return impl_->ship_index->QueryBox(box, survey);
  return IntersectionsIn(
      *impl_, box, nullptr, survey, [&](const LonLat& p) { return box.Contains(p); });
}

std::vector<IntersectionRecord> Store::QueryEllipse(const UncertaintyEllipse& ellipse,
                                                    SurveyId survey) const {
  const internal::EllipseRegion region(ellipse);
  if (impl_->ship_index) return impl_->ship_index->QueryEllipse(region, survey);
  return IntersectionsIn(*impl_, region.bounding_box(), &region, survey, [&](const LonLat& p) {
    return region.Contains(p);
  });
}

std::vector<RoadRecord> Store::QueryRoadsBox(const LonLatBox& box, SurveyId survey) const {
  box.Check();
  Cursor c(impl_->statements->box_roads);
  BindBox(c, box, survey);
  std::vector<RoadRecord> out;
  RoadRecord road;
  while (c.Step()) {
    ReadRoadOf(*impl_, c, &road);
    if (PolylineTouchesBox(road.polyline, box)) out.push_back(road);
  }
  SortById(&out);
  return out;
}

}  // namespace survey::store
