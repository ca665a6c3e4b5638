#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "survey/raster/window.h"
#include "survey/util/error.h"

#include "commands.h"

namespace survey::tools {
namespace {

std::atomic<bool> g_stop{false};
volatile sig_atomic_t g_signal = 0;

void OnStopSignal(int sig) {
  g_signal = sig;
  g_stop.store(true);
}

}  // namespace

StopSignals::StopSignals() {
  g_stop.store(false);
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

const std::atomic<bool>* StopSignals::flag() const { return &g_stop; }

int StopSignals::signal() const { return g_signal ? static_cast<int>(g_signal) : SIGINT; }

std::function<void(double)> DecileProgress(const std::string& prefix) {
  return [prefix, last_decile = -1](double done) mutable {
    const int decile = static_cast<int>(done * 10.0 + 1e-9);
    if (decile != last_decile) {
      last_decile = decile;
      std::fprintf(stderr, "%s %d%%\n", prefix.c_str(), 10 * decile);
    }
  };
}

raster::Image ReadInputImage(const std::string& path,
                             const std::vector<int>& window,
                             double gsd_override_m,
                             ReadWindow* read_window) {
  // 0 is the default: unset. NaN compares false to everything, so test
  // for the valid values.
  if (!(gsd_override_m >= 0.0 && std::isfinite(gsd_override_m)))
    throw OptionError(
        StrCat("--gsd must be a positive number of metres per pixel, not ", gsd_override_m));
  raster::RasterReader reader(path);
  const auto& info = reader.info();
  const cv::Rect rect =
      raster::ClipWindow(raster::WindowFromValues(window), cv::Size(info.width, info.height), path);
  raster::CheckFitsInMemory(path, rect.size());
  raster::Image image = reader.Read(rect);
  // The ground scale at the window's centre (geodesic, GeoRef::GsdMetres):
  // in a geographic or Web Mercator CRS it changes with latitude, so a window
  // of a large raster has its own.
  if (image.gsd_m > 0.0 && rect != cv::Rect(0, 0, info.width, info.height)) {
    image.gsd_m = image.georef.GsdMetres(image.width(), image.height());
  }
  if (gsd_override_m > 0.0) image.gsd_m = gsd_override_m;
  if (!(image.gsd_m > 0.0)) {
    throw InputError(StrCat(path, ": not georeferenced, so its pixel size is unknown: pass --gsd"));
  }
  raster::CheckPlausibleGsd(image.gsd_m, path);
  if (read_window) *read_window = {rect, cv::Size(info.width, info.height)};
  return image;
}

cv::Mat ReadAlignedLabels(const std::string& labels_path,
                          const std::string& image_path,
                          const ReadWindow& window) {
  // The size check comes before the read: a 100000 x 100000 truth raster
  // is refused, not allocated.
  const cv::Mat full = raster::ReadLabelRaster(
      labels_path,
      nullptr,
      window.raster,
      StrCat(window.raster.width, "x", window.raster.height, " image ", image_path));
  return full(window.rect).clone();
}

cv::Mat RasterizeLabelsFor(const std::string& vector_path,
                           const raster::Image& image,
                           const classify::VectorLabelOptions& options) {
  int count = 0;
  cv::Mat labels = classify::RasterizeVectorLabels(
      vector_path, image.georef, image.colour.size(), image.gsd_m, options, &count);
  if (count == 0) throw InputError(StrCat(vector_path, ": empty label set (no features)"));
  return labels;
}

void AddAdaptOptions(CLI::App* sub, bool* adapt, classify::AdaptOptions* o) {
  sub->add_flag("--adapt",
                *adapt,
                "Adapt the model to this imagery first: MAP re-estimation of the class means, "
                "covariances and priors by EM on a pixel sample, with the model as the prior "
                "(classify/adapt.h); falls back to the model with a warning when it does not "
                "converge or collapses a class");
  sub->add_option("--adapt-relevance",
                  o->relevance,
                  "Prior weight of each class entry as a fraction of the sample: larger keeps "
                  "the adapted model nearer the given one (0, 1]")
      ->capture_default_str();
  sub->add_option("--adapt-max-shift",
                  o->max_shift,
                  "Largest class-mean shift, Mahalanobis units of the model's covariance "
                  "(0, 100]")
      ->capture_default_str();
  sub->add_option("--adapt-samples", o->max_samples, "Pixels sampled for adaptation [1000, 1e7]")
      ->capture_default_str();
}

void AddNormaliseOptions(CLI::App* sub, classify::NormaliseOptions* o) {
  sub->add_option_function<std::string>(
         "--normalise",
         [o](const std::string& name) { o->mode = classify::NormaliseModeFromName(name); },
         "Radiometric normalisation to the model's training images (classify/radiometry.h): "
         "per band median and IQR brought into the range the training images span "
         "(envelope: identity inside it) or to their mean (match); off by default")
      ->type_name("MODE");
  sub->add_option("--normalise-max-gain",
                  o->max_gain,
                  "Largest per-band gain either way of the normalisation [1, 8]")
      ->capture_default_str();
  sub->add_option("--normalise-max-shift",
                  o->max_shift,
                  "Largest per-band median shift of the normalisation, 8-bit levels [0, 255]")
      ->capture_default_str();
}

classify::RadiometricTransform NormaliseIfAsked(const classify::Model& model,
                                                const classify::NormaliseOptions& options,
                                                raster::Image* image,
                                                const std::string& what,
                                                const char* verb,
                                                bool quiet) {
  if (!options.enabled()) return {};
  options.Check();
  const classify::RadiometricTransform t = classify::NormaliseToModel(model, image, options, what);
  if (t.missing_radiometry) {
    std::fprintf(stderr, "survey: warning: %s: %s; not normalised\n", verb, t.note.c_str());
  } else if (!quiet) {
    std::fprintf(stderr, "%s: %s\n", verb, t.Summary().c_str());
  }
  return t;
}

classify::Model AdaptIfAsked(const classify::Model& model,
                             bool adapt,
                             const classify::AdaptOptions& options,
                             const raster::Image& image,
                             double gsd_m,
                             const char* verb,
                             bool quiet,
                             classify::AdaptReport* report) {
  if (!adapt) return model;
  classify::AdaptReport local;
  classify::AdaptReport& r = report ? *report : local;
  classify::Model adapted = classify::AdaptToImage(model, image, gsd_m, options, &r);
  if (!r.applied) {
    std::fprintf(stderr,
                 "survey: warning: %s: %s; classifying with the unadapted model\n",
                 verb,
                 r.warning.c_str());
  } else if (!quiet) {
    std::fprintf(stderr, "%s: %s\n", verb, r.Summary().c_str());
  }
  return adapted;
}

std::string NothingFoundWarning(const classify::Diagnostics& d,
                                cv::Size working_size,
                                bool adapted) {
  if (working_size.width < 512 || working_size.height < 512) return "";
  const double road = d.Fraction(classify::kRoad);
  const double worst = d.domain.WorstRatio();
  std::string cause;
  char buf[200];
  if (road < 0.02) {
    std::snprintf(buf, sizeof(buf), "only %.1f%% of the pixels are road", 100.0 * road);
    cause = buf;
  } else if (road > 0.5) {
    std::snprintf(buf, sizeof(buf), "%.0f%% of the pixels are road", 100.0 * road);
    cause = buf;
  } else {
    std::snprintf(buf, sizeof(buf), "road is %.1f%% of the pixels", 100.0 * road);
    cause = buf;
  }
  if (worst > 2.0) {
    std::snprintf(
        buf, sizeof(buf), ", and the classes lie up to x%.1f outside the model's domain", worst);
    cause += buf;
  }
  return StrCat("no intersections found in ",
                working_size.width,
                "x",
                working_size.height,
                " px: ",
                cause,
                ": the model likely does not suit this imagery; ",
                adapted ? "" : "try --adapt, or ",
                "train a model for it with `survey train` (road centrelines as --vector-labels "
                "lines with a few polygons of the other classes are enough)");
}

void AddTeachOptions(CLI::App* sub, features::TeachOptions* o) {
  sub->add_flag("--teach",
                o->enabled,
                "Structure as a teacher (features/teach.h): re-estimate the model on this image "
                "from its road-shaped components (confident road) and the pixels far from them "
                "(not road), then classify again; falls back to the model with a warning when "
                "too little road is road-shaped or the re-estimation is refused");
  // Before --teach-rounds: CLI11 runs the callbacks in this order, so an
  // explicit --teach-rounds still wins over the preset.
  sub->add_flag_callback(
      "--teach-retrain",
      [o] {
        o->enabled = true;
        o->retrain = true;
        o->rounds = features::TeachOptions::kRetrainRounds;
      },
      "Self-training by structure (implies --teach; features/teach.h): each round's confident "
      "road comes from the most road-shaped class but greenery and water, the model is "
      "retrained from it (weak labels), and the model whose road class is most road-shaped is "
      "kept (4 rounds unless --teach-rounds); for a model whose road class took another "
      "material (lawns, soil); falls back with a warning when no round improves on the model");
  sub->add_option("--teach-rounds", o->rounds, "Classify-filter-re-estimate rounds [1, 5]")
      ->capture_default_str();
  sub->add_option("--teach-far-m",
                  o->far_m,
                  "Pixels farther than this from confident road teach the other classes")
      ->capture_default_str();
}

void AddExtractionOptions(CLI::App* sub, features::ExtractOptions* o) {
  sub->add_option("--min-area-m2", o->filter.min_area_m2, "A_thresh: smallest road component")
      ->capture_default_str();
  sub->add_option("--min-aspect-ratio",
                  o->filter.min_aspect_ratio,
                  "t_AR (eq. 1): elongated components are roads")
      ->capture_default_str();
  sub->add_option("--max-road-ratio",
                  o->filter.max_road_ratio,
                  "t_RR (eq. 2): components filling less of their ellipse are roads")
      ->capture_default_str();
  sub->add_option("--max-road-width-m",
                  o->filter.max_road_width_m,
                  "Regions wider than this are cut as parking lots or plazas")
      ->capture_default_str();
  sub->add_option("--spur-length-m",
                  o->spur_length_m,
                  "Prune end branches reaching less than this beyond the road they leave")
      ->capture_default_str();
  sub->add_option("--min-road-width-m",
                  o->min_road_width_m,
                  "End branches narrower than this reaching less than --narrow-spur-length-m are "
                  "driveways or footpaths, pruned")
      ->capture_default_str();
  sub->add_option("--narrow-spur-length-m",
                  o->narrow_spur_length_m,
                  "Reach under which a narrow end branch is pruned")
      ->capture_default_str();
  sub->add_option("--lane-width-m",
                  o->lane_width_m,
                  "End branches with a median width under this are pruned at any length (0 = off)")
      ->capture_default_str();
  sub->add_option("--join-fit-length-m",
                  o->join.fit_length_m,
                  "Joining: a tip's direction is fitted over this much of its branch")
      ->capture_default_str();
  sub->add_option("--join-search-length-m",
                  o->join.search_length_m,
                  "Joining: length of a tip's search region (the paper's Fig. 5)")
      ->capture_default_str();
  sub->add_option("--join-search-half-width-m",
                  o->join.search_half_width_m,
                  "Joining: half-width of a tip's search region")
      ->capture_default_str();
  sub->add_option("--tee-length-m",
                  o->join.tee_length_m,
                  "T revision: a tip's ray meeting another road within this ends on it (0 = off)")
      ->capture_default_str();
  sub->add_option("--tee-half-width-m",
                  o->join.tee_half_width_m,
                  "T revision: how far either side of the ray the other road may be")
      ->capture_default_str();
  sub->add_option("--junction-merge-widths",
                  o->junction_merge_widths,
                  "Junctions joined by a branch shorter than this many road widths merge into one")
      ->capture_default_str();
  sub->add_option("--crossing-merge-widths",
                  o->crossing_merge_widths,
                  "Two junctions up to this many road widths apart merge when they are one "
                  "crossing split in two by thinning (their other branches continue each other)")
      ->capture_default_str();
  sub->add_option("--work-gsd-m",
                  o->work_gsd_m,
                  "Working resolution: finer imagery is block-reduced by floor(this / GSD) "
                  "before extraction (faster, less precise); 0 = the input's resolution")
      ->capture_default_str();
}

}  // namespace survey::tools
