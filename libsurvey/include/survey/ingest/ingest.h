// survey ingest: one imagery survey (a SurveySource: files, folders, VRTs)
// into the feature store as one survey.
//
// The source is cut into a TileGrid of tile_size_px cores with an overlap of
// overlap_m (converted with the source GSD); worker threads read each tile's
// window and run the extraction core on it; FeaturesOfTile keeps what the
// core owns, georegistered (tile_features.h); SeamStitcher joins road pieces
// across borders (stitch.h). The main thread writes tiles in tiling order,
// one store transaction each, so the store's content does not depend on the
// thread count. After the last tile the survey is matched to the earlier
// ones (lineage.h) and marked complete.
//
// Sharding (--shard K/N, count > 1): only the shard's tiles are processed;
// each tile's road pieces are written unstitched and no lineage matching is
// done: MergeShards (merge.h) stitches and matches when it combines the
// shard stores. Resume: the survey's completed tiles are skipped when
// writing. Unsharded, every tile is still extracted again, because the
// stitcher must see the pieces of the written tiles to finish the roads that
// cross into the rest (pieces are not stored separately); sharded, completed
// tiles are not extracted. Unreadable tiles are logged as failed in the
// ingest log and the others go on; the survey then stays "ingesting" (no
// lineage matching) so that --resume retries them.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "survey/classify/adapt.h"
#include "survey/features/extract.h"
#include "survey/geo/georegistration.h"
#include "survey/ingest/lineage.h"
#include "survey/ingest/stitch.h"
#include "survey/raster/survey_source.h"
#include "survey/raster/tiling.h"
#include "survey/store/store.h"

namespace survey::ingest {

struct IngestOptions {
  std::string db_path;
  std::string survey_name;
  std::string acquisition_date;  // YYYY-MM-DD
  std::string sensor;
  std::vector<std::string> inputs;  // raster files, folders, VRTs
  std::string model_path;           // "" = the bundled default model
  int tile_size_px = 1024;          // [64, 16384]
  // Overlap on each side of a core: wider than the widest road plus the
  // junction context (branch azimuths are measured up to 20 m out).
  double overlap_m = 60.0;  // [0, 1000]
  int threads = 0;          // 0 = all cores
  raster::Shard shard;
  bool resume = false;
  // Leave out the files of input folders that are named as rasters but
  // cannot be opened, recording them in the survey's parameters
  // ("skipped_unreadable") and in IngestSummary; else they fail the ingest.
  bool skip_unreadable = false;
  geo::TerrainOptions terrain;
  // Only this pixel window of the source (COL, ROW, WIDTH, HEIGHT); empty =
  // all. Tiles are anchored at its top-left corner.
  cv::Rect window;
  features::ExtractOptions extract;
  // Per-survey adaptation of the model (classify/adapt.h): estimated once,
  // before the first tile, on adapt_options.max_samples pixels spread over
  // up to adapt_tiles tiles evenly spaced in tiling order (the same tiles
  // for every shard and run), then fixed for all tiles, so tiling, shards
  // and --resume stay deterministic. The survey's parameters record it
  // ("adapt": options, samples, whether it applied and the SHA-256 of the
  // adapted class parameters); a fallback to the given model is reported in
  // IngestSummary::adaptation.
  bool adapt = false;
  classify::AdaptOptions adapt_options;
  int adapt_tiles = 16;  // [1, 1024]
  // Per-survey radiometric normalisation (classify/radiometry.h), before the
  // adaptation: the band histograms of the same adapt_tiles sampled tiles
  // give one transform, fixed for all tiles (deterministic as above); the
  // survey's parameters record it ("normalise": mode, per band gain and
  // offset) when enabled, IngestSummary::normalisation says what applied.
  classify::NormaliseOptions normalise;
  StitchOptions stitch;
  LineageOptions lineage;
  store::StoreOptions store;
  // Set (e.g. by a SIGINT handler; the store is lock-free) to stop the
  // ingest between tiles: the tile being written is committed, workers finish
  // the tile they extract and it is dropped, and Ingest returns with
  // `interrupted` set, the survey left "ingesting" for --resume. Not an
  // extraction parameter (--resume does not compare it).
  const std::atomic<bool>* stop = nullptr;

  bool sharded() const { return shard.count > 1; }
  void Check() const;  // throws OptionError naming the option
};

struct IngestProgress {
  int done = 0;   // tiles handled (written, skipped or failed)
  int total = 0;  // tiles this run handles
  double elapsed_s = 0.0;
};
using ProgressCallback = std::function<void(const IngestProgress&)>;

struct TileFailure {
  std::string tile_key;
  std::string message;
};

struct IngestSummary {
  store::SurveyId survey = store::kInvalidSurveyId;
  int tiles_total = 0;                                            // tiles in the grid
  int tiles_written = 0;                                          // by this run
  int tiles_skipped = 0;                                          // already done (resume)
  std::vector<raster::SurveySource::Skipped> skipped_unreadable;  // skip_unreadable
  std::vector<TileFailure> failures;
  int64_t intersections = 0;  // written by this run
  int64_t roads = 0;
  double megapixels = 0.0;  // core pixels of the tiles this run extracted
  double seconds = 0.0;
  // Where the wall time went (main thread), seconds: opening the source,
  // model and store; hashing the inputs and the model; waiting on the
  // workers' extraction; store writes (stitching included); lineage
  // matching and finishing.
  struct Phases {
    double setup_s = 0.0, hash_s = 0.0, extract_wait_s = 0.0, write_s = 0.0, lineage_s = 0.0;
  } phases;
  bool complete = false;     // survey marked complete
  bool interrupted = false;  // options.stop was set before the last tile
  bool lineage_matched = false;
  LineageResult lineage;
  bool adapted = false;  // options.adapt was set: `adaptation` holds its report
  classify::AdaptReport adaptation;
  classify::RadiometricTransform normalisation;  // identity unless options.normalise
};

// Throws OptionError for bad options (also: --resume with options other
// than the survey's), InputError for bad inputs (missing, mixed CRS, ...), an
// existing survey name without --resume, or --resume of an unknown or
// complete survey; the store's errors as Store documents.
// OpenCV's own thread pool is switched off (cv::setNumThreads(1)) for the
// duration of the call and restored after: its stripes changed results by a
// pixel with the thread count. A program ingesting large surveys should call
// KeepLargeBuffersInTheHeap() (survey/util/process.h) first, as `survey` does.
IngestSummary Ingest(const IngestOptions& options, const ProgressCallback& progress = {});

}  // namespace survey::ingest
