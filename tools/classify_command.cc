// survey classify: per-pixel road/greenery/water/background classification.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "survey/classify/classes.h"
#include "survey/classify/classifier.h"
#include "survey/classify/default_model.h"
#include "survey/classify/evaluation.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {

void AddVectorLabelOptions(CLI::App* sub, classify::VectorLabelOptions* v);

CLI::App* AddClassifyCommand(CLI::App& app, ClassifyOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "classify",
      "Classify every pixel of an image with a trained model (maximum likelihood).\n"
      "Writes a label GeoTIFF with the input's georeferencing and a colour table, a colour\n"
      "preview PNG and an overlay PNG. Label codes:\n"
      "  0 nodata (alpha 0 / nodata: never classified)   1 road   2 greenery   3 water\n"
      "  4 background   255 unclassified (rejected by the likelihood threshold)\n"
      "  truth rasters may also hold 5 parking (counts as road), 6 road-like roof and\n"
      "  7 glare (both ignored in evaluation).\n"
      "With --truth or --truth-vector, prints per-class precision, recall and IoU as JSON.");
  sub->add_option("image", o->image, "Input raster (1, 3 or 4 bands, 8 or 16 bit)")->required();
  sub->add_option("--model,-m",
                  o->model,
                  std::string("Model file from `survey train` (default: ") +
                      classify::kDefaultModelSummary + ")");
  sub->add_option("--output,-o", o->output, "Label GeoTIFF to write")->required();
  sub->add_option("--preview",
                  o->preview,
                  "Colour preview PNG (default: <output without .tif>.png, and _overlay.png)");
  sub->add_option("--truth", o->truth, "Truth label raster to evaluate against");
  sub->add_option("--truth-vector",
                  o->truth_vector,
                  "Truth vector labels to evaluate against (rasterised as in training)");
  AddVectorLabelOptions(sub, &o->vector);
  sub->add_option("--report",
                  o->report,
                  "Write the report JSON here ('-' = stdout, the default with truth): accuracy "
                  "with truth, and always the diagnostics: class fractions, per class the median "
                  "squared Mahalanobis distance of its pixels over the chi-square median "
                  "(domain_ratio: about 1 in the model's domain), the adaptation's report");
  sub->add_option("--window", o->window, "Classify only this pixel window: COL,ROW,WIDTH,HEIGHT")
      ->delimiter(',')
      ->expected(4);
  sub->add_option("--gsd", o->gsd_m, "Metres per pixel (overrides the georeferencing)");
  sub->add_option("--majority-passes",
                  o->classifier.majority_passes,
                  "3x3 majority-filter passes over the labels (0 = off) [0, 3]")
      ->capture_default_str();
  sub->add_flag("--coarse-to-fine",
                o->classifier.coarse_to_fine,
                "Classify even pixels first, re-classify only class borders (faster on smooth "
                "label maps)");
  AddNormaliseOptions(sub, &o->normalise);
  AddAdaptOptions(sub, &o->adapt, &o->adapt_options);
  sub->add_flag("--quiet,-q", o->quiet, "No summary on stderr");
  return sub;
}

int RunClassify(const ClassifyOptions& o) {
  o.classifier.Check();
  if (!o.truth_vector.empty()) o.vector.Check();
  std::string preview = o.preview;
  if (preview.empty()) {
    std::filesystem::path p(o.output);
    preview = (p.parent_path() / p.stem()).string() + ".png";
  }
  std::filesystem::path pp(preview);
  const std::string overlay = (pp.parent_path() / pp.stem()).string() + "_overlay.png";
  const bool evaluate = !o.truth.empty() || !o.truth_vector.empty();
  const bool report_to_file = !o.report.empty() && o.report != "-";
  CheckOutputsAreNotInputs({{"-o", o.output},
                            {"--preview", preview},
                            {"--preview (overlay)", overlay},
                            {"--report", report_to_file ? o.report : ""}},
                           {{"image", o.image},
                            {"--model", o.model},
                            {"--truth", o.truth},
                            {"--truth-vector", o.truth_vector}});
  // Every output is written to its temporary first and all are committed
  // together at the end: a failure (a bad truth file, an unwritable report)
  // leaves none of them.
  AtomicFileGroup outputs;
  AtomicFile& labels_file = outputs.Add(o.output);
  AtomicFile& preview_file = outputs.Add(preview);
  AtomicFile& overlay_file = outputs.Add(overlay);
  AtomicFile* report_file = report_to_file ? &outputs.Add(o.report) : nullptr;

  // A given model is loaded first, so a bad model file fails before a large
  // image is read; the default depends on the image's band layout.
  classify::Model model;
  if (!o.model.empty()) model = classify::Model::Load(o.model);
  ReadWindow window;
  raster::Image image = ReadInputImage(o.image, o.window, o.gsd_m, &window);
  // Without --model, the bundled model of the image's band layout and GSD.
  if (o.model.empty()) model = classify::DefaultModel(image.layout, image.gsd_m, o.image);
  const std::string mapping = model.FitImage(&image, o.image);
  if (!mapping.empty() && !o.quiet) std::fprintf(stderr, "classify: %s\n", mapping.c_str());
  if (o.adapt) o.adapt_options.Check();
  const classify::RadiometricTransform normalisation =
      NormaliseIfAsked(model, o.normalise, &image, o.image, "classify", o.quiet);
  classify::AdaptReport adaptation;
  model = AdaptIfAsked(
      model, o.adapt, o.adapt_options, image, image.gsd_m, "classify", o.quiet, &adaptation);
  const auto t0 = std::chrono::steady_clock::now();
  classify::ImageClassifier classifier(model, o.classifier);
  cv::Mat labels;
  classifier.Classify(image, image.gsd_m, &labels);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  raster::WriteOptions wo;
  wo.nodata = 0;
  wo.band_descriptions = {"survey label code"};
  wo.colour_table.resize(256);
  for (int i = 0; i < 256; ++i) wo.colour_table[i] = classify::ClassColourRgba(i);
  raster::WriteGeoTiff(labels_file, labels, image.georef, wo);
  raster::WritePng(preview_file, classify::ColourizeLabels(labels));
  raster::WritePng(overlay_file, classify::OverlayLabels(image.colour, labels));

  std::optional<classify::ClassificationReport> report;
  std::string json;
  // Diagnostics (class fractions, out-of-domain figures, the adaptation)
  // go into the report, which --report alone also asks for.
  const bool diagnose = evaluate || !o.report.empty() || o.adapt;
  std::optional<classify::Diagnostics> diagnostics;
  if (diagnose) {
    diagnostics =
        classify::Diagnose(model, image, image.gsd_m, labels, o.adapt ? &adaptation : nullptr);
    if (o.normalise.enabled()) diagnostics->normalisation = &normalisation;
  }
  if (evaluate) {
    const cv::Mat truth = !o.truth.empty() ? ReadAlignedLabels(o.truth, o.image, window)
                                           : RasterizeLabelsFor(o.truth_vector, image, o.vector);
    report = classify::EvaluateClassification(labels, truth);
    // The accuracy object with the diagnostics as one more member.
    json = report->ToJson(2);
    const size_t end = json.find_last_of('}');
    SURVEY_CHECK(end != std::string::npos);
    json = json.substr(0, end) + ",\n\"diagnostics\": " + diagnostics->Json() + "\n}\n";
  } else if (!o.report.empty()) {
    json = diagnostics->Json() + "\n";
  }
  if (report_file) report_file->Write(json);
  outputs.Commit();

  if (!o.quiet) {
    std::fprintf(stderr,
                 "classify: %dx%d px at %.3f m in %.0f ms; wrote %s, %s, %s\n",
                 labels.cols,
                 labels.rows,
                 image.gsd_m,
                 seconds * 1e3,
                 o.output.c_str(),
                 preview.c_str(),
                 overlay.c_str());
  }
  if (diagnostics && !o.quiet) {
    std::fprintf(stderr, "classify: %s\n", diagnostics->Summary().c_str());
  }
  if (!report && o.report == "-") {
    std::fwrite(json.data(), 1, json.size(), stdout);
    std::fflush(stdout);
    if (std::ferror(stdout)) throw OutputError("cannot write the report to stdout");
  }
  if (report) {
    if (!report_to_file) {
      std::fwrite(json.data(), 1, json.size(), stdout);
      std::fflush(stdout);
      if (std::ferror(stdout)) throw OutputError("cannot write the report to stdout");
    }
    if (!o.quiet) {
      std::fprintf(stderr, "classify: overall accuracy %.3f;", report->overall_accuracy);
      for (classify::ClassCode c : classify::kClasses) {
        const auto& s = report->score(c);
        if (s.tp + s.fn == 0) continue;
        std::fprintf(stderr,
                     " %s IoU %.3f (P %.3f R %.3f);",
                     classify::ClassName(c),
                     s.iou,
                     s.precision,
                     s.recall);
      }
      std::fprintf(stderr, "\n");
    }
  }
  return 0;
}

}  // namespace survey::tools
