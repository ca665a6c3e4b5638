// survey query: features of the store in a box or an uncertainty ellipse
// (the onboard matcher's region query, store/query.h).
#include "survey/store/json.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {

CLI::App* AddQueryCommand(CLI::App& app, QueryOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "query",
      "Intersections of the feature store inside a lon/lat box (with --format geojson also\n"
      "the roads touching it) or inside an uncertainty ellipse: centre LON LAT, horizontal\n"
      "covariance SEE SNN SEN (east, north, cross; m^2) and a SIGMA multiplier. R-tree\n"
      "candidates are re-checked exactly in double precision.");
  sub->add_option("--db", o->db, "Feature store")->required();
  auto* bbox = sub->add_option("--bbox", o->bbox, "Box W S E N, degrees")->expected(4);
  auto* ellipse =
      sub->add_option("--ellipse", o->ellipse, "Ellipse LON LAT SEE SNN SEN SIGMA")->expected(6);
  bbox->excludes(ellipse);
  sub->add_option("--survey", o->survey, "Only this survey (default: all)");
  sub->add_option("--format", o->format, "geojson or json")
      ->check(CLI::IsMember({"geojson", "json"}))
      ->capture_default_str();
  sub->add_option("--output,-o", o->output, "Output file (default: stdout)");
  return sub;
}

int RunQuery(const QueryOptions& o) {
  if (o.bbox.empty() == o.ellipse.empty()) throw OptionError("query needs --bbox or --ellipse");
  CheckOutputsAreNotInputs({{"-o", o.output}}, {{"--db", o.db}});
  const store::Store store(o.db, store::OpenMode::kReadOnly);
  const store::SurveyId survey = SurveyIdOf(store, o.survey);
  std::vector<store::IntersectionRecord> found;
  std::vector<store::RoadRecord> roads;
  if (!o.bbox.empty()) {
    const store::LonLatBox box{o.bbox[0], o.bbox[1], o.bbox[2], o.bbox[3]};
    box.Check();
    found = store.QueryBox(box, survey);
    if (o.format == "geojson") roads = store.QueryRoadsBox(box, survey);
  } else {
    store::UncertaintyEllipse e;
    e.centre = {o.ellipse[0], o.ellipse[1]};
    e.covariance_en_m2 << o.ellipse[2], o.ellipse[4], o.ellipse[4], o.ellipse[3];
    e.sigma = o.ellipse[5];
    e.Check();
    found = store.QueryEllipse(e, survey);
  }
  if (o.format == "geojson") {
    WriteTextOutput(o.output, store::FeaturesGeoJson(store::SurveyNames(store), found, roads));
    return 0;
  }
  WriteTextOutput(o.output, store::IntersectionsJson(found));
  return 0;
}

}  // namespace survey::tools
