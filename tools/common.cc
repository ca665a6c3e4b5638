#include <algorithm>
#include <cmath>
#include <cstdint>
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
  cv::Mat full = raster::ReadLabelRaster(labels_path);
  if (full.size() != window.raster) {
    throw InputError(StrCat(labels_path,
                            ": ",
                            full.cols,
                            "x",
                            full.rows,
                            " labels do not match the ",
                            window.raster.width,
                            "x",
                            window.raster.height,
                            " image ",
                            image_path));
  }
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
