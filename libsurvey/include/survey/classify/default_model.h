// The bundled default classifier models, so `survey classify`, `survey
// extract` and `survey ingest` work on a user's own imagery without training
// first. One model per band layout (and, for gray, per GSD range), compiled
// into the library at build time from libsurvey/models/*.yaml
// (libsurvey/CMakeLists.txt); libsurvey/models/labels/README.md says how each
// was trained, and tools/train_default_model.sh retrains them all.
//
//   layout  file                          GSD (m)     trained on
//   rgb     default_rgb.yaml              any         hand-drawn labels over
//                                                     0.3-0.45 m RGB (Joplin,
//                                                     Puerto Rico, Las Vegas)
//   gray    default_gray.yaml             < 2.5       the same labels over pan
//                                                     synthesised from those
//                                                     images' luma
//   gray    default_gray_coarse.yaml      >= 2.5      pan synthesised from the
//                                                     NAIP images (5 and 10 m)
//                                                     and their hand labels,
//                                                     and hand labels over the
//                                                     south of the Chicago SPOT
//                                                     tile (10 m)
//   rgbn    default_rgbn.yaml             any         hand-drawn labels over
//                                                     three NAIP years (5 m)
//
// Their features are in metres (features.h): the RGB and fine gray models
// suit 0.3-1 m imagery, the coarse gray one 2.5-12 m and the RGB+NIR one up
// to 6 m (their shortest Gabor wavelengths, 30 and 15 m, need >= 2.5 px);
// coarser imagery is refused by the feature extraction (IncompatibleError).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "survey/classify/model.h"
#include "survey/raster/raster.h"

namespace survey::classify {

// One line for help texts: what the default models are and how they were made.
extern const char* const kDefaultModelSummary;

// A bundled model and the imagery it is picked for.
struct BundledModel {
  raster::BandLayout layout;
  const char* file;  // under libsurvey/models/
  double min_gsd_m;  // picked for min_gsd_m <= GSD < max_gsd_m
  double max_gsd_m;
  std::string_view yaml;  // the text compiled in
};

// Every bundled model, rgb, gray (fine, coarse), rgbn.
const std::vector<BundledModel>& BundledModels();

// Whether a default model is bundled for a band layout (all three are).
bool HasDefaultModel(raster::BandLayout layout);

// The bundled model for `layout` and imagery of `gsd_m` metres per pixel (0:
// unknown, the finest model of the layout), parsed and validated once
// (thread-safe). Throws IncompatibleError when none is bundled for the
// layout, naming `what` (the image) and saying to pass a model from `survey
// train`.
const Model& DefaultModel(raster::BandLayout layout,
                          double gsd_m,
                          const std::string& what = "the image");
// The same for GSD unknown.
const Model& DefaultModel(raster::BandLayout layout, const std::string& what = "the image");

// The YAML text of the bundled model DefaultModel(layout, gsd_m) parses; the
// ingest records its SHA-256 as the survey's model hash.
std::string_view DefaultModelYaml(raster::BandLayout layout, double gsd_m);
// The bundled RGB model's text.
std::string_view DefaultModelYaml();

// Model::Load(path) when `path` is non-empty, else DefaultModel(layout,
// gsd_m, what).
Model LoadModelOrDefault(const std::string& path,
                         raster::BandLayout layout,
                         double gsd_m,
                         const std::string& what = "the image");
Model LoadModelOrDefault(const std::string& path,
                         raster::BandLayout layout,
                         const std::string& what = "the image");

}  // namespace survey::classify
