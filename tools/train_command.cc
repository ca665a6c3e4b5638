// survey train: fits the maximum-likelihood pixel classifier to labelled images.
#include <cstdio>

#include "survey/classify/classes.h"
#include "survey/classify/default_model.h"
#include "survey/classify/weak_labels.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {

void AddFeatureOptions(CLI::App* sub, classify::FeatureOptions* f) {
  sub->add_option("--variance-window-m",
                  f->variance_window_m,
                  "Window of the local colour variance feature, metres")
      ->capture_default_str();
  sub->add_option("--gabor-wavelengths-m",
                  f->gabor_wavelengths_m,
                  "Gabor filter-bank wavelengths, metres (1-4 values)")
      ->capture_default_str()
      ->delimiter(',');
  sub->add_option(
         "--gabor-orientations", f->gabor_orientations, "Gabor orientations per wavelength [2, 8]")
      ->capture_default_str();
}

void AddVectorLabelOptions(CLI::App* sub, classify::VectorLabelOptions* v) {
  sub->add_option("--line-width-m",
                  v->line_width_m,
                  "Buffer width of line labels without a width_m property, metres")
      ->capture_default_str();
  sub->add_option("--background-beyond-m",
                  v->background_beyond_m,
                  "Unlabelled pixels farther than this from any label become background "
                  "(for road-only label sets); <= 0 off")
      ->capture_default_str();
}

CLI::App* AddTrainCommand(CLI::App& app, TrainOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "train",
      "Train the maximum-likelihood pixel classifier (road, greenery, water, background)\n"
      "from labelled images: each --image pairs with a --labels raster (label codes of\n"
      "`survey classify --help`, aligned pixel for pixel) or a --vector-labels file\n"
      "(GeoJSON or any OGR vector: a 'class' property road|greenery|water|background;\n"
      "lines without it are roads, buffered to 'width_m' or --line-width-m), or a\n"
      "--centrelines file (weak labels: road centrelines alone, e.g. an OpenStreetMap\n"
      "export; a prior model re-estimated on them, classify/weak_labels.h).\n"
      "Writes a human-readable YAML model.");
  sub->add_option("--image,-i", o->images, "Training image (repeat for 3-5 images)")->required();
  sub->add_option("--labels,-l", o->label_rasters, "Label raster for each --image");
  sub->add_option("--vector-labels", o->vector_labels, "Vector labels for each --image");
  sub->add_option("--centrelines",
                  o->centrelines,
                  "Weak labels: road centrelines (lines) for each --image, or one file for all; "
                  "road within --road-half-width-m (or a line's width_m / 2), not road beyond "
                  "--far-m, the other classes there labelled by --prior-model");
  sub->add_option("--prior-model",
                  o->prior_model,
                  std::string("With --centrelines: the model re-estimated (default: ") +
                      classify::kDefaultModelSummary + ")");
  sub->add_option("--radiometry-of",
                  o->radiometry_of,
                  "Instead of training: copy this model to -o with the --image files' radiometry "
                  "recorded as its training images' (classify/radiometry.h; for --normalise with "
                  "a model trained before it was recorded); its classes are unchanged");
  sub->add_option("--road-half-width-m",
                  o->weak.road_half_width_m,
                  "With --centrelines: road half-width around a line without width_m")
      ->capture_default_str();
  sub->add_option(
         "--far-m", o->weak.far_m, "With --centrelines: pixels farther from a road are not road")
      ->capture_default_str();
  sub->add_option(
         "--window", o->window, "Train on this pixel window of every image: COL,ROW,WIDTH,HEIGHT")
      ->delimiter(',')
      ->expected(4);
  sub->add_option("--output,-o", o->output, "Model file to write (YAML)")->required();
  sub->add_option(
      "--gsd", o->gsd_m, "Metres per pixel (overrides the georeferencing; needed without it)");
  AddFeatureOptions(sub, &o->train.features);
  AddVectorLabelOptions(sub, &o->vector);
  sub->add_option("--max-samples",
                  o->train.max_samples_per_class,
                  "Samples per class per image (regular subsampling above)")
      ->capture_default_str();
  sub->add_option("--min-samples",
                  o->train.min_samples_per_class,
                  "Refuse a class with fewer samples (0: 10 x feature count)")
      ->capture_default_str();
  sub->add_option("--erode-px", o->train.erode_px, "Erode label regions before sampling, px")
      ->capture_default_str();
  sub->add_flag("--road-uses-frequency",
                o->train.road_uses_frequency,
                "Model road on all features (default: intensity only, as the paper)");
  sub->add_option("--components",
                  o->train.components,
                  "Gaussians per class, 1-4: 1 is the paper's model; more fits each class as a "
                  "mixture by EM (several materials per class), the most likely component decides")
      ->capture_default_str();
  sub->add_flag("--uniform-priors",
                o->train.uniform_priors,
                "Equal class priors (default: training sample proportions)");
  sub->add_option("--reject-probability",
                  o->train.rejection_probability,
                  "Chi-square quantile above which a pixel is unclassified (1 = never)")
      ->capture_default_str();
  sub->add_flag("--quiet,-q", o->quiet, "No summary on stderr");
  return sub;
}

namespace {

void PrintTrained(const classify::Model& model, size_t images, const std::string& output) {
  std::fprintf(stderr,
               "train: %zu image(s), %d features (%s), band layout %s\n",
               images,
               model.dims(),
               model.road_uses_frequency ? "road on all" : "road on intensity",
               raster::BandLayoutName(model.layout));
  for (const auto& c : model.classes) {
    std::fprintf(stderr,
                 "train:   %-10s %9lld samples  prior %.3f\n",
                 classify::ClassName(c.code),
                 static_cast<long long>(c.sample_count),
                 c.prior);
  }
  std::fprintf(stderr, "train: wrote %s\n", output.c_str());
}

// survey train --radiometry-of: the model as it is, with the images'
// radiometry recorded (the image as training reads it: --window, the band
// layout the model takes).
int RunRecordRadiometry(const TrainOptions& o) {
  if (!o.label_rasters.empty() || !o.vector_labels.empty() || !o.centrelines.empty()) {
    throw OptionError("--radiometry-of takes --image files only, no labels");
  }
  classify::Model model = classify::Model::Load(o.radiometry_of);
  model.radiometry.images.clear();
  for (const auto& path : o.images) {
    raster::Image image = ReadInputImage(path, o.window, o.gsd_m);
    model.FitImage(&image, path);
    model.radiometry.images.push_back(classify::MeasureRadiometry(image, path));
  }
  model.Save(o.output);
  if (!o.quiet) {
    std::fprintf(stderr,
                 "train: recorded the radiometry of %zu images into a copy of %s; wrote %s\n",
                 o.images.size(),
                 o.radiometry_of.c_str(),
                 o.output.c_str());
  }
  return 0;
}

// survey train --centrelines: weak labels (classify/weak_labels.h).
int RunTrainFromCentrelines(const TrainOptions& o) {
  o.weak.Check();
  if (!o.label_rasters.empty() || !o.vector_labels.empty()) {
    throw OptionError("--centrelines replaces --labels and --vector-labels: give one kind");
  }
  if (o.centrelines.size() != 1 && o.centrelines.size() != o.images.size()) {
    throw OptionError(StrCat(o.images.size(),
                             " --image but ",
                             o.centrelines.size(),
                             " --centrelines: give one file per image or one for all"));
  }
  classify::Model prior;
  if (!o.prior_model.empty()) prior = classify::Model::Load(o.prior_model);
  std::vector<classify::WeakImage> images;
  for (size_t i = 0; i < o.images.size(); ++i) {
    classify::WeakImage w;
    w.image = ReadInputImage(o.images[i], o.window, o.gsd_m);
    w.gsd_m = w.image.gsd_m;
    if (i == 0 && o.prior_model.empty()) {
      prior = classify::DefaultModel(w.image.layout, w.gsd_m, o.images[i]);
    }
    const std::string mapping = prior.FitImage(&w.image, o.images[i]);
    if (!mapping.empty() && !o.quiet) std::fprintf(stderr, "train: %s\n", mapping.c_str());
    const std::string& lines = o.centrelines[o.centrelines.size() == 1 ? 0 : i];
    w.allowed = classify::WeakLabelsFromCentrelines(
        lines, w.image.georef, w.image.colour.size(), w.gsd_m, o.weak);
    w.source = StrCat(o.images[i], " + centrelines ", lines);
    images.push_back(std::move(w));
  }
  const classify::Model model = classify::TrainFromWeakLabels(prior, images, o.weak);
  model.Save(o.output);
  if (!o.quiet) PrintTrained(model, images.size(), o.output);
  return 0;
}

}  // namespace

int RunTrain(const TrainOptions& o) {
  o.train.Check();
  o.vector.Check();
  std::vector<PathOption> inputs;
  for (const auto& p : o.images) inputs.push_back({"--image", p});
  for (const auto& p : o.label_rasters) inputs.push_back({"--labels", p});
  for (const auto& p : o.vector_labels) inputs.push_back({"--vector-labels", p});
  for (const auto& p : o.centrelines) inputs.push_back({"--centrelines", p});
  inputs.push_back({"--prior-model", o.prior_model});
  inputs.push_back({"--radiometry-of", o.radiometry_of});
  CheckOutputsAreNotInputs({{"-o", o.output}}, inputs);
  if (!o.radiometry_of.empty()) return RunRecordRadiometry(o);
  if (!o.centrelines.empty()) return RunTrainFromCentrelines(o);
  if (!o.prior_model.empty()) throw OptionError("--prior-model needs --centrelines");
  const bool rasters = !o.label_rasters.empty();
  const bool vectors = !o.vector_labels.empty();
  if (rasters == vectors) {
    throw OptionError("give either --labels or --vector-labels, one per --image");
  }
  const auto& labels = rasters ? o.label_rasters : o.vector_labels;
  if (labels.size() != o.images.size()) {
    throw OptionError(StrCat(o.images.size(),
                             " --image but ",
                             labels.size(),
                             rasters ? " --labels" : " --vector-labels",
                             ": give one label file per image"));
  }
  std::vector<classify::TrainingImage> pairs;
  for (size_t i = 0; i < o.images.size(); ++i) {
    classify::TrainingImage ti;
    ReadWindow window;
    ti.image = ReadInputImage(o.images[i], o.window, o.gsd_m, &window);
    ti.gsd_m = ti.image.gsd_m;
    ti.labels = rasters ? ReadAlignedLabels(labels[i], o.images[i], window)
                        : RasterizeLabelsFor(labels[i], ti.image, o.vector);
    ti.source = StrCat(o.images[i], " + ", labels[i]);
    pairs.push_back(std::move(ti));
  }
  classify::TrainReport report;
  classify::Model model = classify::Train(pairs, o.train, &report);
  model.Save(o.output);
  if (!o.quiet) PrintTrained(model, pairs.size(), o.output);
  return 0;
}

}  // namespace survey::tools
