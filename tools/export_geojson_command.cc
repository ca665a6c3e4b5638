// survey export-geojson: a layer of the feature store as GeoJSON; also the
// store-record GeoJSON writers `survey query` uses.
#include <cstdio>
#include <iostream>
#include <map>

#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {
namespace {

std::map<store::SurveyId, std::string> SurveyNames(const store::Store& store) {
  std::map<store::SurveyId, std::string> names;
  for (const auto& s : store.Surveys()) names[s.id] = s.name;
  return names;
}

void Position(JsonWriter& w, const store::LonLat& p) {
  w.BeginArray().Double(p.lon_deg, 12).Double(p.lat_deg, 12).EndArray();
}

void WriteIntersection(JsonWriter& w,
                       const std::map<store::SurveyId, std::string>& names,
                       const store::IntersectionRecord& r) {
  w.BeginObject().Key("type").String("Feature").Key("id").Int(r.id);
  w.Key("geometry").BeginObject().Key("type").String("Point").Key("coordinates");
  Position(w, r.position);
  w.EndObject();
  w.Key("properties").BeginObject();
  w.Key("id").Int(r.id).Key("survey").String(names.count(r.survey_id) ? names.at(r.survey_id) : "");
  w.Key("survey_id").Int(r.survey_id).Key("lineage_id").Int(r.lineage_id);
  w.Key("persistence").Int(r.persistence).Key("height_m").Double(r.height_m);
  w.Key("ecef_m").DoubleArray({r.ecef_m[0], r.ecef_m[1], r.ecef_m[2]}, 12);
  w.Key("n_branches").Int(r.n_branches());
  w.Key("branch_azimuths_deg").DoubleArray(r.branch_azimuths_deg);
  w.Key("angle_gaps_deg").DoubleArray(r.angle_gaps_deg);
  w.Key("branch_widths_m").DoubleArray(r.branch_widths_m);
  w.EndObject().EndObject();
}

void WriteRoad(JsonWriter& w,
               const std::map<store::SurveyId, std::string>& names,
               const store::RoadRecord& r) {
  w.BeginObject().Key("type").String("Feature").Key("id").Int(r.id);
  w.Key("geometry").BeginObject().Key("type").String("LineString").Key("coordinates");
  w.BeginArray();
  for (const auto& p : r.polyline) Position(w, p);
  w.EndArray().EndObject();
  w.Key("properties").BeginObject();
  w.Key("id").Int(r.id).Key("survey").String(names.count(r.survey_id) ? names.at(r.survey_id) : "");
  w.Key("survey_id").Int(r.survey_id).Key("lineage_id").Int(r.lineage_id);
  w.Key("persistence").Int(r.persistence);
  w.Key("width_m").Double(r.width_m).Key("length_m").Double(r.length_m);
  w.Key("intersection_ids").BeginArray();
  for (const auto& end : r.ends) {
    if (end.stored_id == store::kInvalidIntersectionId) {
      w.Null();
    } else {
      w.Int(end.stored_id);
    }
  }
  w.EndArray();
  w.EndObject().EndObject();
}

}  // namespace

store::SurveyId SurveyIdOf(const store::Store& store, const std::string& name) {
  if (name.empty()) return store::kAllSurveys;
  const auto s = store.FindSurvey(name);
  if (!s) throw InputError(StrCat(store.path(), ": no survey '", name, "'"));
  return s->id;
}

std::string FeaturesGeoJson(const store::Store& store,
                            const std::vector<store::IntersectionRecord>& intersections,
                            const std::vector<store::RoadRecord>& roads) {
  const auto names = SurveyNames(store);
  JsonWriter w;
  w.BeginObject().Key("type").String("FeatureCollection").Key("features").BeginArray();
  for (const auto& r : intersections) WriteIntersection(w, names, r);
  for (const auto& r : roads) WriteRoad(w, names, r);
  w.EndArray().EndObject();
  return w.str() + "\n";
}

void WriteTextOutput(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text;
    std::cout.flush();
    if (!std::cout) throw OutputError("cannot write to stdout");
    return;
  }
  WriteTextAtomically(path, text);
}

CLI::App* AddExportGeoJsonCommand(CLI::App& app, ExportGeoJsonOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "export-geojson",
      "Write a layer of the feature store (intersections or roads, all surveys or one) as\n"
      "RFC 7946 GeoJSON (WGS84 lon/lat) with its attributes.");
  sub->add_option("--db", o->db, "Feature store")->required();
  sub->add_option("--layer", o->layer, "intersections or roads")
      ->check(CLI::IsMember({"intersections", "roads"}))
      ->capture_default_str();
  sub->add_option("--survey", o->survey, "Only this survey (default: all)");
  sub->add_option("--output,-o", o->output, "GeoJSON file ('-' = stdout)")->required();
  return sub;
}

int RunExportGeoJson(const ExportGeoJsonOptions& o) {
  CheckOutputsAreNotInputs({{"-o", o.output}}, {{"--db", o.db}});
  const store::Store store(o.db, store::OpenMode::kReadOnly);
  const store::SurveyId survey = SurveyIdOf(store, o.survey);
  std::vector<store::SurveyId> ids;
  if (survey == store::kAllSurveys) {
    for (const auto& s : store.Surveys()) ids.push_back(s.id);
  } else {
    ids.push_back(survey);
  }
  if (o.layer == "roads") {
    std::vector<store::RoadRecord> all;
    for (auto id : ids) {
      auto part = store.Roads(id);
      all.insert(all.end(), part.begin(), part.end());
    }
    WriteTextOutput(o.output, FeaturesGeoJson(store, {}, all));
  } else {
    std::vector<store::IntersectionRecord> all;
    for (auto id : ids) {
      auto part = store.Intersections(id);
      all.insert(all.end(), part.begin(), part.end());
    }
    WriteTextOutput(o.output, FeaturesGeoJson(store, all, {}));
  }
  return 0;
}

}  // namespace survey::tools
