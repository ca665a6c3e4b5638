#include "survey/classify/default_model.h"

#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "survey/util/error.h"

namespace survey::classify {
namespace internal {
// The texts of libsurvey/models/default_*.yaml (generated source, see
// libsurvey/CMakeLists.txt).
extern const char kDefaultRgbModelYaml[];
extern const char kDefaultGrayModelYaml[];
extern const char kDefaultGrayCoarseModelYaml[];
extern const char kDefaultRgbNirModelYaml[];
}  // namespace internal

const char* const kDefaultModelSummary =
    "the bundled model of the image's band layout and GSD, libsurvey/models/: "
    "default_rgb.yaml (trained with `survey train` on hand-drawn labels over real 0.3-0.45 m "
    "imagery: Joplin 2009/2011, Puerto Rico 2017, Las Vegas west half), default_gray.yaml "
    "(gray under 2.5 m: pan synthesised from the same images), default_gray_coarse.yaml "
    "(gray from 2.5 m: NAIP pan and Chicago SPOT), default_rgbn.yaml (R, G, B, NIR: three "
    "NAIP years at 5 m)";

namespace {

constexpr double kCoarseGrayFromM = 2.5;
constexpr double kAny = std::numeric_limits<double>::infinity();

}  // namespace

const std::vector<BundledModel>& BundledModels() {
  static const std::vector<BundledModel> models = {
      {raster::BandLayout::kRgb, "default_rgb.yaml", 0.0, kAny, internal::kDefaultRgbModelYaml},
      {raster::BandLayout::kGray,
       "default_gray.yaml",
       0.0,
       kCoarseGrayFromM,
       internal::kDefaultGrayModelYaml},
      {raster::BandLayout::kGray,
       "default_gray_coarse.yaml",
       kCoarseGrayFromM,
       kAny,
       internal::kDefaultGrayCoarseModelYaml},
      {raster::BandLayout::kRgbNir,
       "default_rgbn.yaml",
       0.0,
       kAny,
       internal::kDefaultRgbNirModelYaml},
  };
  return models;
}

namespace {

const BundledModel* Pick(raster::BandLayout layout, double gsd_m) {
  const double gsd = std::isfinite(gsd_m) && gsd_m > 0.0 ? gsd_m : 0.0;
  for (const BundledModel& m : BundledModels()) {
    if (m.layout == layout && gsd >= m.min_gsd_m && gsd < m.max_gsd_m) return &m;
  }
  return nullptr;
}

}  // namespace

bool HasDefaultModel(raster::BandLayout layout) { return Pick(layout, 0.0) != nullptr; }

const Model& DefaultModel(raster::BandLayout layout, double gsd_m, const std::string& what) {
  const BundledModel* m = Pick(layout, gsd_m);
  if (m == nullptr) {
    throw IncompatibleError(StrCat(what,
                                   " has band layout '",
                                   raster::BandLayoutName(layout),
                                   "' (",
                                   raster::ColourBandCount(layout),
                                   " colour bands) and no default model is bundled for it: "
                                   "pass --model with a model from `survey train`"));
  }
  // Model::Parse is the one validating parser; each model is parsed once.
  static std::mutex mutex;
  static std::map<const BundledModel*, Model> parsed;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = parsed.find(m);
  if (it == parsed.end()) {
    it = parsed
             .emplace(
                 m,
                 Model::Parse(std::string(m->yaml), StrCat("the bundled default model ", m->file)))
             .first;
  }
  return it->second;
}

const Model& DefaultModel(raster::BandLayout layout, const std::string& what) {
  return DefaultModel(layout, 0.0, what);
}

std::string_view DefaultModelYaml(raster::BandLayout layout, double gsd_m) {
  const BundledModel* m = Pick(layout, gsd_m);
  return m ? m->yaml : std::string_view();
}

std::string_view DefaultModelYaml() { return internal::kDefaultRgbModelYaml; }

Model LoadModelOrDefault(const std::string& path,
                         raster::BandLayout layout,
                         double gsd_m,
                         const std::string& what) {
  if (!path.empty()) return Model::Load(path);
  return DefaultModel(layout, gsd_m, what);
}

Model LoadModelOrDefault(const std::string& path,
                         raster::BandLayout layout,
                         const std::string& what) {
  return LoadModelOrDefault(path, layout, 0.0, what);
}

}  // namespace survey::classify
