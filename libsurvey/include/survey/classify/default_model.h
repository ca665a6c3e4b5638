// The bundled default classifier model, so `survey classify` and `survey
// extract` work on a user's own imagery without training first.
//
// It is libsurvey/models/default_rgb.yaml, compiled into the library at build
// time (libsurvey/CMakeLists.txt), trained with `survey train` on hand-drawn
// labels over real 0.3-0.45 m RGB imagery (Joplin 2009 and 2011, Puerto Rico
// 2017, Las Vegas west half); libsurvey/models/labels/README.md says how, and
// tools/train_default_model.sh retrains it. Its features are in metres (see
// features.h), so it applies at 0.3-1 m GSD. Only the RGB layout is bundled:
// gray and RGB+NIR imagery needs a model from `survey train`.
#pragma once

#include <string>
#include <string_view>

#include "survey/classify/model.h"
#include "survey/raster/raster.h"

namespace survey::classify {

// One line for help texts: what the default model is and how it was made.
extern const char* const kDefaultModelSummary;

// Whether a default model is bundled for a band layout (only kRgb).
bool HasDefaultModel(raster::BandLayout layout);

// The bundled model for `layout`, parsed and validated once (thread-safe).
// Throws IncompatibleError when no model is bundled for the layout, naming
// `what` (the image) and saying to pass a model from `survey train`.
const Model& DefaultModel(raster::BandLayout layout, const std::string& what = "the image");

// The bundled RGB model's YAML text, as compiled in (what DefaultModel
// parses); the ingest records its SHA-256 as the survey's model hash.
std::string_view DefaultModelYaml();

// Model::Load(path) when `path` is non-empty, else DefaultModel(layout, what).
Model LoadModelOrDefault(const std::string& path,
                         raster::BandLayout layout,
                         const std::string& what = "the image");

}  // namespace survey::classify
