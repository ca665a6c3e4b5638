// survey info: JSON summary of a feature store.
#include "survey/util/json_writer.h"

#include "commands.h"

namespace survey::tools {

CLI::App* AddInfoCommand(CLI::App& app, InfoOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "info",
      "Print a JSON summary of a feature store: schema version, feature counts and extent,\n"
      "and per survey its record (with every extraction parameter it was ingested with),\n"
      "counts, tiles, alignment to the earlier surveys and how many of its intersections\n"
      "continue a lineage.");
  sub->add_option("--db", o->db, "Feature store")->required();
  return sub;
}

int RunInfo(const InfoOptions& o) {
  const store::Store store(o.db, store::OpenMode::kReadOnly);
  const store::StoreInfo info = store.Info();
  JsonWriter w(2);
  w.BeginObject().Key("path").String(o.db).Key("schema_version").Int(info.schema_version);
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
    const store::SurveyRecord& s = info.surveys[i];
    const store::SurveyCounts& c = info.counts[i];
    w.BeginObject().Key("id").Int(s.id).Key("name").String(s.name);
    w.Key("acquisition_date").String(s.acquisition_date).Key("sensor").String(s.sensor);
    w.Key("status").String(s.status == store::SurveyStatus::kComplete ? "complete" : "ingesting");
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
    if (const std::optional<store::AlignmentRecord> a = store.Alignment(s.id)) {
      w.BeginObject().Key("offset_east_m").Double(a->offset_east_m, 6);
      w.Key("offset_north_m").Double(a->offset_north_m, 6).Key("pairs").Int(a->pairs);
      w.Key("matched").Int(a->matched);
      w.Key("reference_intersections").Int(a->reference_intersections).EndObject();
    } else {
      w.Null();
    }
    w.EndObject();
  }
  w.EndArray().EndObject();
  std::printf("%s\n", w.str().c_str());
  return 0;
}

}  // namespace survey::tools
