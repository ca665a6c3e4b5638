// The verbs of the `survey` tool. Each verb has an options struct, an
// Add<Verb>Command that binds its flags on a CLI11 subcommand, and a
// Run<Verb> that does the work and returns the process exit code (tests call
// Run<Verb> directly). Errors are thrown as survey::Error; main() prints them.
#pragma once

#include <CLI/CLI.hpp>
#include <signal.h>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "survey/classify/adapt.h"
#include "survey/classify/classifier.h"
#include "survey/classify/diagnostics.h"
#include "survey/classify/features.h"
#include "survey/classify/labels.h"
#include "survey/classify/radiometry.h"
#include "survey/classify/training.h"
#include "survey/classify/weak_labels.h"
#include "survey/eval/evaluate.h"
#include "survey/features/extract.h"
#include "survey/ingest/ingest.h"
#include "survey/ingest/merge.h"
#include "survey/sim/scene.h"
#include "survey/store/store.h"

namespace survey::tools {

// Pixel window COL,ROW,WIDTH,HEIGHT (as gdal_translate -srcwin); empty = all.
struct Window {
  std::vector<int> values;
  bool empty() const { return values.empty(); }
};

struct SynthOptions {
  std::string out_dir;
  // Optional recipe (samples/suburb/scene.toml), applied to the flags by the
  // CLI parser (AddSynthCommand); RunSynth reads only `scene`.
  std::string recipe;
  sim::SceneOptions scene;
  std::string world;  // "town": the flight world (sim/world.h); "" a plain scene
};
CLI::App* AddSynthCommand(CLI::App& app, SynthOptions* options);
int RunSynth(const SynthOptions& options);

struct TrainOptions {
  std::vector<std::string> images;         // one per training pair
  std::vector<std::string> label_rasters;  // aligned label rasters, or
  std::vector<std::string> vector_labels;  // vector label files, or
  std::vector<std::string> centrelines;    // road centrelines (weak labels)
  std::string prior_model;                 // weak labels: "" = the bundled default
  // Record the --image files' radiometry into a copy of this model, its
  // classes unchanged (models trained before it was recorded).
  std::string radiometry_of;
  classify::WeakLabelOptions weak;
  std::vector<int> window;  // training window (pixels), all images
  std::string output;
  double gsd_m = 0.0;  // override / for ungeoreferenced images
  classify::VectorLabelOptions vector;
  classify::TrainOptions train;
  bool quiet = false;
};
CLI::App* AddTrainCommand(CLI::App& app, TrainOptions* options);
int RunTrain(const TrainOptions& options);

struct ClassifyOptions {
  std::string image;
  std::string model;         // "" = the bundled default (classify/default_model.h)
  std::string output;        // label GeoTIFF
  std::string preview;       // colour preview PNG; default <output>.png
  std::string truth;         // label raster to evaluate against
  std::string truth_vector;  // or vector truth (rasterised like training)
  classify::VectorLabelOptions vector;
  std::string report;  // accuracy JSON file; "-" = stdout
  std::vector<int> window;
  double gsd_m = 0.0;
  classify::ClassifierOptions classifier;
  bool adapt = false;  // classify/adapt.h, per image
  classify::AdaptOptions adapt_options;
  classify::NormaliseOptions normalise;  // classify/radiometry.h, per image
  bool quiet = false;
};
CLI::App* AddClassifyCommand(CLI::App& app, ClassifyOptions* options);
int RunClassify(const ClassifyOptions& options);

struct ExtractOptions {
  std::string image;
  std::string model;  // "" = the bundled default (classify/default_model.h)
  std::string output;
  std::string debug_dir;
  std::vector<int> window;
  double gsd_m = 0.0;
  features::ExtractOptions extract;
  bool adapt = false;  // classify/adapt.h, per image
  classify::AdaptOptions adapt_options;
  classify::NormaliseOptions normalise;  // classify/radiometry.h, per image
  bool quiet = false;
};
CLI::App* AddExtractCommand(CLI::App& app, ExtractOptions* options);
int RunExtract(const ExtractOptions& options);

struct EvalOptions {
  std::string pred;             // predicted features (GeoJSON)
  std::string truth;            // truth centrelines
  std::string truth_junctions;  // optional truth junctions; "" = derive
  std::string report;           // JSON report file; "" or "-" = stdout
  eval::EvaluationOptions evaluation;
  bool quiet = false;
};
CLI::App* AddEvalCommand(CLI::App& app, EvalOptions* options);
int RunEval(const EvalOptions& options);

// Feature store verbs (README "Feature store and ingest").
struct IngestOptions {
  ingest::IngestOptions ingest;
  std::vector<int> window;  // COL,ROW,WIDTH,HEIGHT
  std::string shard;        // "K/N"; "" = all tiles
  bool quiet = false;
};
CLI::App* AddIngestCommand(CLI::App& app, IngestOptions* options);
int RunIngest(const IngestOptions& options);

struct InfoOptions {
  std::string db;
};
CLI::App* AddInfoCommand(CLI::App& app, InfoOptions* options);
int RunInfo(const InfoOptions& options);

struct QueryOptions {
  std::string db;
  std::vector<double> bbox;     // W S E N
  std::vector<double> ellipse;  // LON LAT SEE SNN SEN SIGMA
  std::string survey;           // "" = all
  std::string format = "geojson";
  std::string output;  // "" or "-" = stdout
};
CLI::App* AddQueryCommand(CLI::App& app, QueryOptions* options);
int RunQuery(const QueryOptions& options);

struct ExportGeoJsonOptions {
  std::string db;
  std::string layer = "intersections";
  std::string survey;  // "" = all
  std::string output;
};
CLI::App* AddExportGeoJsonCommand(CLI::App& app, ExportGeoJsonOptions* options);
int RunExportGeoJson(const ExportGeoJsonOptions& options);

struct MergeOptions {
  ingest::MergeOptions merge;
  bool quiet = false;
};
CLI::App* AddMergeCommand(CLI::App& app, MergeOptions* options);
int RunMerge(const MergeOptions& options);

// Shared helpers of the verbs.

// While alive, SIGINT and SIGTERM set flag() (for IngestOptions::stop and
// MergeOptions::stop) instead of killing the process; each handler is reset
// by the first signal, so a second one kills at once. One at a time.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  const std::atomic<bool>* flag() const;
  int signal() const;  // the first signal caught (SIGINT if none)

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// A progress callback (fraction done, 0..1) printing "PREFIX N%" on stderr
// once per tenth: flight::SimulateOptions::progress of flight-sim and fly.
std::function<void(double)> DecileProgress(const std::string& prefix);

// The survey id of `name` in `store` (kAllSurveys for ""); throws InputError
// naming the store when there is no such survey.
store::SurveyId SurveyIdOf(const store::Store& store, const std::string& name);

// Writes `text` to `path` atomically (util/atomic_file.h; "" or "-":
// stdout). Throws OutputError.
void WriteTextOutput(const std::string& path, const std::string& text);

// Where an input image was read from: the window and the whole raster's size.
struct ReadWindow {
  cv::Rect rect;
  cv::Size raster;
};

// The extraction core's thresholds as flags (survey extract and ingest):
// filter, spur pruning and working resolution, defaults shown in --help.
void AddExtractionOptions(CLI::App* sub, features::ExtractOptions* options);
// --teach and its options (per image: extract only; a survey would need one
// model for all tiles, as --adapt-tiles gives ingest).
void AddTeachOptions(CLI::App* sub, features::TeachOptions* options);

// --adapt and its tuning flags (classify/adapt.h), for classify, extract
// and ingest.
void AddAdaptOptions(CLI::App* sub, bool* adapt, classify::AdaptOptions* options);

// --normalise and its bounds (classify/radiometry.h), for classify, extract
// and ingest.
void AddNormaliseOptions(CLI::App* sub, classify::NormaliseOptions* options);

// Normalises `image` (of the model's layout) to the model's training
// radiometry when options.enabled(); prints what was applied (or why
// nothing was) on stderr unless quiet, prefixed by `verb`. Returns it.
classify::RadiometricTransform NormaliseIfAsked(const classify::Model& model,
                                                const classify::NormaliseOptions& options,
                                                raster::Image* image,
                                                const std::string& what,
                                                const char* verb,
                                                bool quiet);

// The model adapted to `image` (at the resolution it will be classified at)
// when `adapt`, else `model`; prints the adaptation's one-line summary, or
// its warning when it falls back to `model`, on stderr (`verb` prefixes it;
// the warning is printed even when quiet). Also returns the report.
classify::Model AdaptIfAsked(const classify::Model& model,
                             bool adapt,
                             const classify::AdaptOptions& options,
                             const raster::Image& image,
                             double gsd_m,
                             const char* verb,
                             bool quiet,
                             classify::AdaptReport* report = nullptr);

// The warning for an image of at least 512 x 512 working pixels in which
// the extraction found no intersection: the likely cause (the model does
// not suit the imagery, from the diagnostics) and the fixes. Empty if it
// does not apply.
std::string NothingFoundWarning(const classify::Diagnostics& d,
                                cv::Size working_size,
                                bool adapted);

// Reads an image (optionally a window) and its GSD (override > georef);
// throws InputError if no GSD is known.
raster::Image ReadInputImage(const std::string& path,
                             const std::vector<int>& window,
                             double gsd_override_m,
                             ReadWindow* read_window = nullptr);

// A label raster aligned pixel for pixel with the image at `image_path`,
// cropped to the image's read window. Throws InputError on a size mismatch.
cv::Mat ReadAlignedLabels(const std::string& labels_path,
                          const std::string& image_path,
                          const ReadWindow& window);

// Vector labels rasterised over a read image. Throws InputError when the file
// holds no features.
cv::Mat RasterizeLabelsFor(const std::string& vector_path,
                           const raster::Image& image,
                           const classify::VectorLabelOptions& options);

}  // namespace survey::tools
