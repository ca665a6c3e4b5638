// survey diff: the structural change between two surveys of one store or of
// two store files.
#include "diff_command.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "survey/store/store.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

namespace survey::tools {

void DiffCommandOptions::Check() const {
  const bool one = !db.empty(), two = !from_db.empty() || !to_db.empty();
  if (one == two) throw OptionError("give either --db STORE or both --from-db and --to-db");
  if (two && (from_db.empty() || to_db.empty()))
    throw OptionError("--from-db and --to-db go together");
  if (one && (from_survey.empty() || to_survey.empty()))
    throw OptionError("with --db, name both surveys: --from SURVEY --to SURVEY");
  if (output.empty() && summary.empty() && !json && map.empty() && !write_layer)
    throw OptionError("no output: give -o, --summary, --json, --map or --write-layer");
  if (map_options.from_image.empty() != map_options.to_image.empty() && map.empty())
    throw OptionError("--from-image and --to-image go together (the map, the raster fallback)");
  diff.Check();
  map_options.Check();
}

CLI::App* AddDiffCommand(CLI::App& app, DiffCommandOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "diff",
      "Structural change between two surveys (imagery years): the misregistration\n"
      "  (translation and rotation, robust, with its uncertainty) is estimated from the\n"
      "  intersections and removed, then intersections are matched by position and\n"
      "  branches and roads by centreline overlap; every feature gets one kind: unchanged,\n"
      "  added, removed, changed or not_observed (the newer survey had no usable pixels\n"
      "  there, or still shows road pixels where the feature was not extracted).\n"
      "  Outputs: -o changes GeoJSON, --summary/--json counts, misregistration and\n"
      "  covered area, --map a change map PNG, --write-layer the change layers\n"
      "  change_intersections and change_roads (styled for QGIS) in --db or --to-db.\n"
      "  Exit codes: 2 bad options or an ambiguous survey, 3 unknown survey, unreadable\n"
      "  store or surveys that do not overlap, 4 store too new (or too old to read without\n"
      "  --write-layer), 5 an output exists (without --overwrite) or cannot be written.");
  sub->add_option("--db", o->db, "The store holding both surveys");
  sub->add_option("--from-db", o->from_db, "Store of the older survey (with --to-db)");
  sub->add_option("--to-db", o->to_db, "Store of the newer survey");
  sub->add_option(
      "--from", o->from_survey, "Older survey's name (optional with --from-db if it holds one)");
  sub->add_option("--to", o->to_survey, "Newer survey's name");
  sub->add_option("--output,-o", o->output, "Changes GeoJSON (RFC 7946)");
  sub->add_option("--summary", o->summary, "Summary JSON file");
  sub->add_flag("--json", o->json, "Print the summary JSON on stdout");
  sub->add_option("--map", o->map, "Change map PNG");
  sub->add_option("--from-image",
                  o->map_options.from_image,
                  "Older survey's raster: the map's background, and the misregistration by\n"
                  "phase correlation where neither intersections nor centrelines give it");
  sub->add_option(
      "--to-image", o->map_options.to_image, "Newer survey's raster (with --from-image)");
  sub->add_flag("--side-by-side",
                o->map_options.side_by_side,
                "Map: the two images side by side instead of blended");
  sub->add_option("--map-size", o->map_options.max_size_px, "Map: longer side, pixels")
      ->capture_default_str();
  sub->add_flag("--write-layer",
                o->write_layer,
                "Write the changes into the store (--db, or --to-db) as the layers\n"
                "change_intersections and change_roads (replacing an earlier diff of the\n"
                "same surveys)");
  sub->add_flag("--overwrite", o->overwrite, "Replace existing output files");
  sub->add_flag("--quiet", o->quiet, "No progress on stderr");
  sub->add_flag("--no-rotation", o->no_rotation, "Estimate the translation only");
  sub->add_flag("--scale", o->diff.estimate_scale, "Estimate a scale too");
  sub->add_option("--intersection-radius-m",
                  o->diff.intersection_radius_m,
                  "Intersections match within this distance after alignment")
      ->capture_default_str();
  sub->add_option("--max-azimuth-diff-deg",
                  o->diff.max_azimuth_diff_deg,
                  "Branch azimuths agree within this")
      ->capture_default_str();
  sub->add_option(
         "--road-buffer-m", o->diff.road_buffer_m, "Centrelines overlap within this distance")
      ->capture_default_str();
  sub->add_option("--min-change-m",
                  o->diff.min_change_length_m,
                  "Unmatched stretches of road shorter than this are ignored")
      ->capture_default_str();
  sub->add_option(
         "--search-radius-m", o->diff.search_radius_m, "Misregistration: pair search radius")
      ->capture_default_str();
  return sub;
}

int RunDiff(const DiffCommandOptions& given) {
  DiffCommandOptions o = given;
  o.diff.estimate_rotation = !o.no_rotation;
  // The rasters also give the misregistration where the features cannot.
  o.diff.from_image = o.map_options.from_image;
  o.diff.to_image = o.map_options.to_image;
  o.Check();
  CheckOutputsAreNotInputs({{"-o", o.output}, {"--summary", o.summary}, {"--map", o.map}},
                           {{"--db", o.db},
                            {"--from-db", o.from_db},
                            {"--to-db", o.to_db},
                            {"--from-image", o.map_options.from_image},
                            {"--to-image", o.map_options.to_image}});
  auto note = [&](const std::string& s) {
    if (!o.quiet) std::fprintf(stderr, "diff: %s\n", s.c_str());
  };
  for (const std::string& out : {o.output, o.summary, o.map}) {
    if (!out.empty() && std::filesystem::exists(out) && !o.overwrite)
      throw OutputError(StrCat(out, ": exists; pass --overwrite to replace it"));
  }
  const std::string from_path = o.db.empty() ? o.from_db : o.db;
  const std::string to_path = o.db.empty() ? o.to_db : o.db;
  for (const std::string& p : {from_path, to_path}) {
    if (!std::filesystem::exists(p)) throw InputError(StrCat(p, ": no such store"));
  }
  const bool same_store = std::filesystem::equivalent(from_path, to_path);
  const store::OpenMode to_mode =
      o.write_layer ? store::OpenMode::kReadWrite : store::OpenMode::kReadOnly;
  store::Store to_store(to_path, to_mode);
  std::optional<store::Store> from_store_own;
  if (!same_store) from_store_own.emplace(from_path, store::OpenMode::kReadOnly);
  const store::Store& from_store = same_store ? to_store : *from_store_own;

  const diff::SurveyData from = diff::LoadSurvey(from_store, o.from_survey);
  const diff::SurveyData to = diff::LoadSurvey(to_store, o.to_survey);
  const auto survey_counts = [](const diff::SurveyData& d) {
    return StrCat(d.survey.name,
                  " (",
                  d.intersections.size(),
                  " intersections, ",
                  d.roads.size(),
                  " roads, ",
                  d.tiles_done,
                  " tiles)");
  };
  note(StrCat("from ", survey_counts(from), ", to ", survey_counts(to)));
  for (const diff::SurveyData* s : {&from, &to}) {
    if (s->survey.status != store::SurveyStatus::kComplete || s->tiles_failed > 0) {
      note(StrCat("survey ",
                  s->survey.name,
                  " is incomplete (",
                  s->tiles_failed,
                  " failed tiles): where it has no tiles it counts as not observed"));
    }
  }
  const diff::DiffResult result = diff::Diff(from, to, o.diff);
  const ingest::Misregistration& m = result.misregistration;
  note("misregistration " + m.Summary());
  if (!m.note.empty()) note("misregistration " + m.note);
  std::string counts;
  for (int k = 0; k < diff::kKinds; ++k) {
    counts += StrCat(k ? ", " : "",
                     diff::KindName(static_cast<diff::Kind>(k)),
                     " ",
                     result.intersections_by_kind[k],
                     "/",
                     result.roads_by_kind[k]);
  }
  note(StrCat("intersections/roads: ", counts));
  if (result.coverage_source != "tile_coverage") note(result.coverage_source);

  // The files as one group: all written to temporaries first, renamed only
  // after the layer (if asked) is committed; a failure leaves none.
  const std::string summary = diff::SummaryJson(result);
  AtomicFileGroup files;
  if (!o.output.empty()) files.WriteText(o.output, diff::ChangesGeoJson(result));
  if (!o.summary.empty()) files.WriteText(o.summary, summary);
  if (!o.map.empty()) {
    const cv::Mat map = diff::DrawChangeMap(result, from, to, o.map_options);
    std::vector<uchar> png;
    if (!cv::imencode(".png", map, png)) throw OutputError(StrCat(o.map, ": cannot encode"));
    files.WriteText(o.map, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  }
  if (o.write_layer) {
    to_store.WriteChanges(
        same_store ? "" : from_path, from.survey.name, to.survey.name, diff::ChangeRows(result));
    note(StrCat("wrote ",
                result.changes.size(),
                " changes to ",
                to_path,
                " (layers change_intersections, change_roads)"));
  }
  files.Commit();
  if (o.json) std::cout << summary;
  return 0;
}

}  // namespace survey::tools
