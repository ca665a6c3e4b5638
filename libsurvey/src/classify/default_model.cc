#include "survey/classify/default_model.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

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

// Model::Load is the one validating parser and reads files only, so the
// embedded text goes through a private temporary file once per process.
Model ParseEmbedded(const char* yaml) {
  static std::atomic<int> counter{0};
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      StrCat("survey_default_model_", ::getpid(), "_", counter++, ".yml");
  {
    std::ofstream out(path);
    out << yaml;
    if (!out) throw OutputError(StrCat(path.string(), ": cannot write the default model"));
  }
  struct Remover {
    std::filesystem::path p;
    ~Remover() {
      std::error_code ec;
      std::filesystem::remove(p, ec);
    }
  } remover{path};
  return Model::Load(path.string());
}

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
