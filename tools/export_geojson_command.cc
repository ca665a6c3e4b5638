// survey export-geojson: a layer of the feature store as GeoJSON (the
// records' GeoJSON is store/json.h); also SurveyIdOf and WriteTextOutput.
#include <cstdio>
#include <iostream>

#include "survey/store/json.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {

store::SurveyId SurveyIdOf(const store::Store& store, const std::string& name) {
  if (name.empty()) return store::kAllSurveys;
  const auto s = store.FindSurvey(name);
  if (!s) throw InputError(StrCat(store.path(), ": no survey '", name, "'"));
  return s->id;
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
    WriteTextOutput(o.output, store::FeaturesGeoJson(store::SurveyNames(store), {}, all));
  } else {
    std::vector<store::IntersectionRecord> all;
    for (auto id : ids) {
      auto part = store.Intersections(id);
      all.insert(all.end(), part.begin(), part.end());
    }
    WriteTextOutput(o.output, store::FeaturesGeoJson(store::SurveyNames(store), all, {}));
  }
  return 0;
}

}  // namespace survey::tools
