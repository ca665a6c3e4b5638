#include "survey/store/json.h"

#include "survey/util/json_writer.h"

namespace survey::store {
namespace {

void Position(JsonWriter& w, const LonLat& p) {
  w.BeginArray().Double(p.lon_deg, 12).Double(p.lat_deg, 12).EndArray();
}

const std::string& NameOf(const std::map<SurveyId, std::string>& names, SurveyId id) {
  static const std::string none;
  const auto it = names.find(id);
  return it == names.end() ? none : it->second;
}

void WriteIntersectionFeature(JsonWriter& w,
                              const std::map<SurveyId, std::string>& names,
                              const IntersectionRecord& r) {
  w.BeginObject().Key("type").String("Feature").Key("id").Int(r.id);
  w.Key("geometry").BeginObject().Key("type").String("Point").Key("coordinates");
  Position(w, r.position);
  w.EndObject();
  w.Key("properties").BeginObject();
  w.Key("id").Int(r.id).Key("survey").String(NameOf(names, r.survey_id));
  w.Key("survey_id").Int(r.survey_id).Key("lineage_id").Int(r.lineage_id);
  w.Key("persistence").Int(r.persistence).Key("height_m").Double(r.height_m);
  w.Key("ecef_m").DoubleArray({r.ecef_m[0], r.ecef_m[1], r.ecef_m[2]}, 12);
  w.Key("n_branches").Int(r.n_branches());
  w.Key("branch_azimuths_deg").DoubleArray(r.branch_azimuths_deg);
  w.Key("angle_gaps_deg").DoubleArray(r.angle_gaps_deg);
  w.Key("branch_widths_m").DoubleArray(r.branch_widths_m);
  w.EndObject().EndObject();
}

void WriteRoadFeature(JsonWriter& w,
                      const std::map<SurveyId, std::string>& names,
                      const RoadRecord& r) {
  w.BeginObject().Key("type").String("Feature").Key("id").Int(r.id);
  w.Key("geometry").BeginObject().Key("type").String("LineString").Key("coordinates");
  w.BeginArray();
  for (const auto& p : r.polyline) Position(w, p);
  w.EndArray().EndObject();
  w.Key("properties").BeginObject();
  w.Key("id").Int(r.id).Key("survey").String(NameOf(names, r.survey_id));
  w.Key("survey_id").Int(r.survey_id).Key("lineage_id").Int(r.lineage_id);
  w.Key("persistence").Int(r.persistence);
  w.Key("width_m").Double(r.width_m).Key("length_m").Double(r.length_m);
  w.Key("intersection_ids").BeginArray();
  for (const auto& end : r.ends) {
    if (end.stored_id == kInvalidIntersectionId) {
      w.Null();
    } else {
      w.Int(end.stored_id);
    }
  }
  w.EndArray();
  w.EndObject().EndObject();
}

void WriteSurvey(JsonWriter& w, const Store& store, const SurveyRecord& s, const SurveyCounts& c) {
  w.BeginObject().Key("id").Int(s.id).Key("name").String(s.name);
  w.Key("acquisition_date").String(s.acquisition_date).Key("sensor").String(s.sensor);
  w.Key("status").String(s.status == SurveyStatus::kComplete ? "complete" : "ingesting");
  w.Key("gsd_m").Double(s.gsd_m).Key("created_utc").String(s.created_utc);
  w.Key("completed_utc").String(s.completed_utc);
  w.Key("software_version").String(s.software_version).Key("model_hash").String(s.model_hash);
  w.Key("extraction_parameters").RawValue(s.extraction_parameters_json);
  w.Key("source_files").BeginArray();
  for (const auto& f : s.source_files) {
    w.BeginObject().Key("path").String(f.path).Key("sha256").String(f.sha256);
    w.Key("size_bytes").Int(f.size_bytes).EndObject();
  }
  w.EndArray();
  w.Key("intersections").Int(c.intersections).Key("roads").Int(c.roads);
  w.Key("tiles_done").Int(c.tiles_done).Key("tiles_failed").Int(c.tiles_failed);
  w.Key("intersections_continuing_a_lineage").Int(c.intersections_continuing);
  w.Key("alignment");
  if (const std::optional<AlignmentRecord> a = store.Alignment(s.id)) {
    w.BeginObject().Key("offset_east_m").Double(a->offset_east_m, 6);
    w.Key("offset_north_m").Double(a->offset_north_m, 6).Key("pairs").Int(a->pairs);
    w.Key("matched").Int(a->matched);
    w.Key("reference_intersections").Int(a->reference_intersections).EndObject();
  } else {
    w.Null();
  }
  w.EndObject();
}

}  // namespace

std::string InfoJson(const Store& store) {
  const StoreInfo info = store.Info();
  JsonWriter w(2);
  w.BeginObject().Key("path").String(store.path()).Key("schema_version").Int(info.schema_version);
  w.Key("intersections").Int(info.intersections).Key("roads").Int(info.roads);
  w.Key("extent");
  if (info.extent) {
    w.DoubleArray({info.extent->lon_min_deg,
                   info.extent->lat_min_deg,
                   info.extent->lon_max_deg,
                   info.extent->lat_max_deg},
                  12);
  } else {
    w.Null();
  }
  w.Key("surveys").BeginArray();
  for (size_t i = 0; i < info.surveys.size(); ++i) {
    WriteSurvey(w, store, info.surveys[i], info.counts[i]);
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

std::string IntersectionsJson(const std::vector<IntersectionRecord>& intersections) {
  JsonWriter w(2);
  w.BeginObject().Key("count").Int(static_cast<int64_t>(intersections.size()));
  w.Key("intersections").BeginArray();
  for (const auto& r : intersections) {
    w.BeginObject().Key("id").Int(r.id).Key("survey_id").Int(r.survey_id);
    w.Key("lineage_id").Int(r.lineage_id).Key("persistence").Int(r.persistence);
    w.Key("lon_deg").Double(r.position.lon_deg, 12).Key("lat_deg").Double(r.position.lat_deg, 12);
    w.Key("height_m").Double(r.height_m);
    w.Key("ecef_m").DoubleArray({r.ecef_m[0], r.ecef_m[1], r.ecef_m[2]}, 12);
    w.Key("branch_azimuths_deg").DoubleArray(r.branch_azimuths_deg);
    w.Key("angle_gaps_deg").DoubleArray(r.angle_gaps_deg);
    w.Key("branch_widths_m").DoubleArray(r.branch_widths_m);
    w.EndObject();
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

std::map<SurveyId, std::string> SurveyNames(const Store& store) {
  std::map<SurveyId, std::string> names;
  for (const auto& s : store.Surveys()) names[s.id] = s.name;
  return names;
}

std::string FeaturesGeoJson(const std::map<SurveyId, std::string>& names,
                            const std::vector<IntersectionRecord>& intersections,
                            const std::vector<RoadRecord>& roads) {
  JsonWriter w;
  w.BeginObject().Key("type").String("FeatureCollection").Key("features").BeginArray();
  for (const auto& r : intersections) WriteIntersectionFeature(w, names, r);
  for (const auto& r : roads) WriteRoadFeature(w, names, r);
  w.EndArray().EndObject();
  return w.str() + "\n";
}

}  // namespace survey::store
