#include "survey/classify/default_model.h"

#include "survey/util/error.h"

namespace survey::classify {
namespace internal {
// The text of libsurvey/models/default_rgb.yaml (generated source, see
// libsurvey/CMakeLists.txt).
extern const char kDefaultRgbModelYaml[];
}  // namespace internal

const char* const kDefaultModelSummary =
    "the bundled RGB model (libsurvey/models/default_rgb.yaml), trained with `survey train` on "
    "hand-drawn labels over real 0.3-0.45 m imagery (Joplin 2009/2011, Puerto Rico 2017, "
    "Las Vegas west half); for gray or RGB+NIR imagery train your own";

namespace {

// Model::Parse is the one validating parser.
Model ParseEmbedded(const char* yaml) { return Model::Parse(yaml, "the bundled default model"); }

}  // namespace

bool HasDefaultModel(raster::BandLayout layout) { return layout == raster::BandLayout::kRgb; }

const Model& DefaultModel(raster::BandLayout layout, const std::string& what) {
  if (!HasDefaultModel(layout)) {
    throw IncompatibleError(StrCat(what,
                                   " has band layout '",
                                   raster::BandLayoutName(layout),
                                   "' (",
                                   raster::ColourBandCount(layout),
                                   " colour bands) but the bundled default model is for 'rgb' "
                                   "imagery: pass --model with a model from `survey train`"));
  }
  static const Model model = ParseEmbedded(internal::kDefaultRgbModelYaml);
  return model;
}

std::string_view DefaultModelYaml() { return internal::kDefaultRgbModelYaml; }

Model LoadModelOrDefault(const std::string& path,
                         raster::BandLayout layout,
                         const std::string& what) {
  if (!path.empty()) return Model::Load(path);
  return DefaultModel(layout, what);
}

}  // namespace survey::classify
