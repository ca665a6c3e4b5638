// survey extract: road network (intersections, centrelines) of an image.
#include <cstdio>
#include <optional>

#include "survey/classify/default_model.h"
#include "survey/features/extract.h"
#include "survey/features/stage_images.h"
#include "survey/raster/reduce.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {

CLI::App* AddExtractCommand(CLI::App& app, ExtractOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "extract",
      "Extract the road network of an image: classification, road filtering (area,\n"
      "bounding-ellipse aspect ratio and road ratio, glare), thinning, road graph, spur\n"
      "pruning and descriptors. Writes GeoJSON (RFC 7946, WGS84 lon/lat when georeferenced):\n"
      "Point features for intersections (n_branches, branch_azimuths_deg clockwise from\n"
      "grid north, angle_gaps_deg, branch_widths_m) and LineString features for\n"
      "centrelines (width_m, length_m, intersection_ids).");
  sub->add_option("image", o->image, "Input raster")->required();
  sub->add_option("--model,-m",
                  o->model,
                  std::string("Classifier model from `survey train` (default: ") +
                      classify::kDefaultModelSummary + ")");
  sub->add_option("--output,-o", o->output, "GeoJSON to write")->required();
  sub->add_option(
      "--debug-dir",
      o->debug_dir,
      "Write the stage images: a-d as the paper's Fig. 8 (segmentation, components, skeleton, "
      "network), e its Fig. 5 (joining search regions), f its Fig. 6 (spline nodes)");
  sub->add_option("--window", o->window, "Only this pixel window: COL,ROW,WIDTH,HEIGHT")
      ->delimiter(',')
      ->expected(4);
  sub->add_option("--gsd", o->gsd_m, "Metres per pixel (overrides the georeferencing)");
  AddExtractionOptions(sub, &o->extract);
  AddTeachOptions(sub, &o->extract.teach);
  AddNormaliseOptions(sub, &o->normalise);
  AddAdaptOptions(sub, &o->adapt, &o->adapt_options);
  sub->add_flag("--quiet,-q", o->quiet, "No summary on stderr");
  return sub;
}

int RunExtract(const ExtractOptions& o) {
  o.extract.Check();
  CheckOutputsAreNotInputs({{"-o", o.output}, {"--debug-dir", o.debug_dir}},
                           {{"image", o.image}, {"--model", o.model}});
  // The outputs' temporaries first, so an unwritable output fails before
  // the extraction; the GeoJSON and the stage images are committed together
  // at the end, none of them on a failure.
  AtomicFile geojson(o.output);
  std::optional<StagedDirectory> stages;
  if (!o.debug_dir.empty()) stages.emplace(o.debug_dir);
  classify::Model model;
  if (!o.model.empty()) model = classify::Model::Load(o.model);
  raster::Image image = ReadInputImage(o.image, o.window, o.gsd_m);
  // Without --model, the bundled model of the image's band layout and GSD.
  if (o.model.empty()) model = classify::DefaultModel(image.layout, image.gsd_m, o.image);
  const std::string mapping = model.FitImage(&image, o.image);
  if (!mapping.empty() && !o.quiet) std::fprintf(stderr, "extract: %s\n", mapping.c_str());
  // Normalised at full resolution, before adaptation (which then samples
  // the normalised image).
  const classify::RadiometricTransform normalisation =
      NormaliseIfAsked(model, o.normalise, &image, o.image, "extract", o.quiet);
  // Adaptation and diagnostics see the image at the working resolution the
  // extractor classifies at.
  const int scale = features::WorkingScale(o.extract, image.gsd_m);
  const raster::Image work = scale > 1 ? raster::ReduceImage(image, scale) : image;
  classify::AdaptReport adaptation;
  if (o.adapt) {
    o.adapt_options.Check();
    model = AdaptIfAsked(
        model, true, o.adapt_options, work, image.gsd_m * scale, "extract", o.quiet, &adaptation);
  }
  features::NetworkExtractor extractor(model, o.extract);
  features::ExtractResult result;
  extractor.Extract(image, image.gsd_m, &result);
  if (o.extract.teach.enabled && !result.teach.applied) {
    std::fprintf(stderr,
                 "survey: warning: extract: %s; classified with the untaught model\n",
                 result.teach.warning.c_str());
  } else if (o.extract.teach.enabled && !o.quiet) {
    std::fprintf(stderr, "extract: %s\n", result.teach.Summary().c_str());
  }
  const bool none = result.network.intersections.empty();
  std::optional<classify::Diagnostics> diagnostics;
  if (!o.quiet || none) {
    diagnostics = classify::Diagnose(
        model, work, image.gsd_m * scale, result.labels, o.adapt ? &adaptation : nullptr);
    if (o.normalise.enabled()) diagnostics->normalisation = &normalisation;
  }
  geojson.Write(features::NetworkToGeoJson(result.network, image.georef));
  if (stages) features::WriteStageImages(stages->path(), image, result);
  geojson.Sync();
  if (stages) stages->Commit();
  geojson.Commit();
  if (!o.quiet) {
    const auto& t = result.times;
    std::fprintf(stderr,
                 "extract: %zu intersections, %zu roads in %.0f ms (classify %.0f, filter %.0f, "
                 "thin %.0f, graph %.0f, describe %.0f); wrote %s\n",
                 result.network.intersections.size(),
                 result.network.roads.size(),
                 t.total_ms(),
                 t.classify_ms,
                 t.filter_ms,
                 t.thin_ms,
                 t.graph_ms,
                 t.describe_ms,
                 o.output.c_str());
    std::fprintf(stderr, "extract: %s\n", diagnostics->Summary().c_str());
  }
  if (none) {
    const std::string warning =
        NothingFoundWarning(*diagnostics, result.labels.size(), o.adapt && adaptation.applied);
    if (!warning.empty()) std::fprintf(stderr, "survey: warning: extract: %s\n", warning.c_str());
  }
  return 0;
}

}  // namespace survey::tools
