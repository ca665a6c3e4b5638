#include "survey/ingest/ingest.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#if defined(__GLIBC__)
#endif

#include "survey/classify/default_model.h"
#include "survey/ingest/ingest_steps.h"
#include "survey/ingest/sha256.h"
#include "survey/ingest/tile_coverage.h"
#include "survey/ingest/tile_features.h"
#include "survey/raster/reduce.h"
#include "survey/raster/survey_source.h"
#include "survey/raster/window.h"
#include "survey/util/date.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

namespace survey::ingest {
namespace {

struct Outcome {
  bool ready = false;
  TileFeatures features;
  std::optional<store::TileCoverage> coverage;  // usable pixels and road evidence
  std::optional<std::string> failure;           // an unreadable tile
  std::exception_ptr error;                     // anything else stops the ingest
};

// Extracts tiles on worker threads, handing them out in `order` and keeping
// at most `lookahead` finished tiles ahead of the consumer, so memory stays
// bounded while the writer waits on a slow tile.
class TilePipeline {
 public:
  TilePipeline(const raster::SurveySource& source,
               const raster::TileGrid& grid,
               const cv::Point& origin,
               const geo::Georegistration& shared_geo,
               const classify::Model& model,
               const classify::RadiometricTransform& normalisation,
               const IngestOptions& options,
               std::vector<int> order,
               int threads)
      : order_(std::move(order)), outcomes_(order_.size()), lookahead_(2 * threads + 2) {
    for (int t = 0; t < threads; ++t) {
      // `origin` by value: the caller passes a temporary (window.tl()).
      workers_.emplace_back([&, origin, this] {
        try {
          auto reader = source.OpenReader();
          geo::Georegistration geo(shared_geo.georef(), options.terrain);
          features::NetworkExtractor extractor(model, options.extract);
          // One result per worker: its frame-sized planes are reused from
          // tile to tile instead of page-faulted in afresh.
          features::ExtractResult result;
          while (true) {
            const int k = Next();
            if (k < 0) return;
            Outcome out;
            try {
              const raster::Tile tile = grid.At(order_[k]);
              raster::Image image = reader->Read(tile.window + origin);
              model.FitImage(&image, "the tile");
              normalisation.Apply(&image);
              out.features.index = tile.index;
              const bool any_valid = cv::countNonZero(image.valid) > 0;
              if (any_valid) {
                extractor.Extract(image, source.info().gsd_m, &result);
                out.features = FeaturesOfTile(result.network, tile, grid, geo);
              }
              out.coverage = CoverageOfTile(tile.core,
                                            tile.window.tl(),
                                            image.valid,
                                            any_valid ? result.labels : cv::Mat(),
                                            result.scale,
                                            source.info().gsd_m,
                                            geo);
            } catch (const InputError& e) {
              out.features = TileFeatures();
              out.features.index = order_[k];
              out.failure = e.what();
            } catch (...) {
              out.error = std::current_exception();
            }
            Put(k, std::move(out));
          }
        } catch (...) {
          Outcome out;
          out.error = std::current_exception();
          Fail(std::move(out));
        }
      });
    }
  }
  ~TilePipeline() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    for (auto& w : workers_) w.join();
  }

  // The outcome of order[k], in order k = 0, 1, ...
  Outcome Take(int k) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return outcomes_[k].ready || fatal_.ready; });
    if (!outcomes_[k].ready) return std::move(fatal_);
    Outcome out = std::move(outcomes_[k]);
    outcomes_[k] = Outcome();
    taken_ = k + 1;
    changed_.notify_all();
    return out;
  }

 private:
  int Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return stop_ || next_ < taken_ + lookahead_; });
    if (stop_ || next_ >= static_cast<int>(order_.size())) return -1;
    return next_++;
  }
  void Put(int k, Outcome out) {
    std::lock_guard<std::mutex> lock(mutex_);
    out.ready = true;
    outcomes_[k] = std::move(out);
    changed_.notify_all();
  }
  void Fail(Outcome out) {
    std::lock_guard<std::mutex> lock(mutex_);
    out.ready = true;
    if (!fatal_.ready) fatal_ = std::move(out);
    changed_.notify_all();
  }

  std::vector<int> order_;
  std::vector<Outcome> outcomes_;
  Outcome fatal_;
  int lookahead_;
  int next_ = 0, taken_ = 0;
  bool stop_ = false;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::thread> workers_;
};

// The tiles a survey's adaptation and normalisation sample: up to
// adapt_tiles, evenly spaced in tiling order.
std::vector<int> SampledTiles(const raster::TileGrid& grid, int adapt_tiles) {
  const int m = std::max(1, std::min(grid.size(), adapt_tiles));
  std::vector<int> tiles;
  for (int i = 0; i < m; ++i) {
    tiles.push_back(static_cast<int>((2 * static_cast<int64_t>(i) + 1) * grid.size() / (2 * m)));
  }
  return tiles;
}

// The survey's radiometric normalisation (IngestOptions::normalise): the
// band histograms of the sampled tiles' valid pixels (every second row and
// column), one transform for all tiles. Unreadable tiles are left out.
classify::RadiometricTransform NormaliseSurvey(const raster::SurveySource& source,
                                               const raster::TileGrid& grid,
                                               const cv::Point& origin,
                                               const classify::Model& model,
                                               const IngestOptions& o) {
  auto reader = source.OpenReader();
  classify::BandHistograms histograms(model.layout);
  for (int t : SampledTiles(grid, o.adapt_tiles)) {
    raster::Image image;
    try {
      image = reader->Read(grid.At(t).window + origin);
    } catch (const InputError&) {
      continue;
    }
    model.FitImage(&image, "the tile");
    histograms.Add(image, 2);
  }
  return classify::NormalisationFor(model.radiometry,
                                    model.layout,
                                    classify::MeasureRadiometry(histograms, "the survey's sample"),
                                    o.normalise);
}

// The model adapted to the survey (IngestOptions::adapt): a sample spread
// over the sampled tiles, normalised as every tile is, read at the
// working resolution the extractor classifies at. Unreadable tiles are left
// out of the sample (the pipeline reports them).
classify::Model AdaptToSurvey(const raster::SurveySource& source,
                              const raster::TileGrid& grid,
                              const cv::Point& origin,
                              const classify::Model& model,
                              const classify::RadiometricTransform& normalisation,
                              const IngestOptions& o,
                              classify::AdaptReport* report) {
  const std::vector<int> tiles = SampledTiles(grid, o.adapt_tiles);
  const int m = static_cast<int>(tiles.size());
  const double gsd_m = source.info().gsd_m;
  const int scale = features::WorkingScale(o.extract, gsd_m);
  const int64_t per_tile = std::max<int64_t>(1000, o.adapt_options.max_samples / m);
  auto reader = source.OpenReader();
  classify::AdaptSample sample;
  for (int t : tiles) {
    raster::Image image;
    try {
      image = reader->Read(grid.At(t).window + origin);
    } catch (const InputError&) {
      continue;
    }
    if (cv::countNonZero(image.valid) == 0) continue;
    model.FitImage(&image, "the tile");  // the band mapping the tiles get
    normalisation.Apply(&image);
    const raster::Image work = scale > 1 ? raster::ReduceImage(image, scale) : image;
    classify::SampleFeatures(model, work, gsd_m * scale, per_tile, &sample);
  }
  return classify::Adapt(model, sample, o.adapt_options, report);
}

// SHA-256 of a model's class parameters (codes, priors, means, covariances
// to 17 significant digits).
std::string ClassParametersHash(const classify::Model& model) {
  std::string text;
  char buf[32];
  for (const auto& c : model.classes) {
    text += StrCat(static_cast<int>(c.code), ":");
    auto put = [&](double v) {
      std::snprintf(buf, sizeof(buf), "%.17g,", v);
      text += buf;
    };
    put(c.prior);
    for (Eigen::Index i = 0; i < c.mean.size(); ++i) put(c.mean[i]);
    for (Eigen::Index i = 0; i < c.covariance.size(); ++i) put(c.covariance.data()[i]);
    text += ";";
  }
  return Sha256Hex(text.data(), text.size());
}

std::string ParametersJson(const IngestOptions& o,
                           int overlap_px,
                           const cv::Rect& window,
                           const raster::SurveySource& source,
                           const classify::Model& model,
                           const classify::AdaptReport& adaptation,
                           const classify::RadiometricTransform& normalisation) {
  JsonWriter w;
  w.BeginObject();
  w.Key("tile_size_px").Int(o.tile_size_px).Key("overlap_m").Double(o.overlap_m);
  w.Key("overlap_px").Int(overlap_px);
  w.Key("window").BeginArray().Int(window.x).Int(window.y).Int(window.width).Int(window.height);
  w.EndArray();
  w.Key("shard").String(StrCat(o.shard.index, "/", o.shard.count));
  w.Key("terrain_height_m").Double(o.terrain.height_m).Key("dem").String(o.terrain.dem_path);
  w.Key("model").String(o.model_path.empty() ? "default" : o.model_path);
  w.Key("extract");
  features::WriteOptionsJson(o.extract, &w);
  // Only when asked, so earlier surveys' parameters stay as they were.
  if (o.normalise.enabled()) {
    w.Key("normalise");
    normalisation.WriteJson(&w);
  }
  if (o.adapt) {
    const classify::AdaptOptions& a = o.adapt_options;
    w.Key("adapt").BeginObject();
    w.Key("relevance").Double(a.relevance).Key("max_shift").Double(a.max_shift);
    w.Key("max_variance_ratio").Double(a.max_variance_ratio);
    w.Key("max_prior_ratio").Double(a.max_prior_ratio);
    w.Key("max_iterations").Int(a.max_iterations).Key("tolerance").Double(a.tolerance);
    w.Key("adapt_covariances").Bool(a.adapt_covariances);
    w.Key("adapt_priors").Bool(a.adapt_priors);
    w.Key("max_samples").Int(a.max_samples).Key("tiles").Int(o.adapt_tiles);
    w.Key("samples").Int(adaptation.samples).Key("applied").Bool(adaptation.applied);
    w.Key("adapted_model_sha256").String(ClassParametersHash(model));
    w.EndObject();
  }
  w.Key("stitch_max_gap_m").Double(o.stitch.max_gap_m);
  w.Key("stitch_max_turn_deg").Double(o.stitch.max_turn_deg);
  // Only when there are some, so earlier surveys' parameters stay as they were.
  if (!source.skipped().empty()) {
    w.Key("skipped_unreadable").BeginArray();
    for (const auto& s : source.skipped()) w.String(s.path);
    w.EndArray();
  }
  w.EndObject();
  return w.str();
}

// The members of a JSON object as JsonWriter writes it (no whitespace):
// key -> the value's text, nested objects and arrays whole.
std::map<std::string, std::string> JsonMembers(const std::string& json) {
  std::map<std::string, std::string> members;
  size_t i = json.find('{');
  if (i == std::string::npos) return members;
  ++i;
  // The end of the JSON string starting at `at` (its closing quote + 1).
  const auto string_end = [&json](size_t at) {
    for (++at; at < json.size() && json[at] != '"'; ++at) {
      if (json[at] == '\\') ++at;
    }
    return at + 1;
  };
  while (i < json.size() && json[i] == '"') {
    const size_t key_end = string_end(i);
    const std::string key = json.substr(i + 1, key_end - i - 2);
    size_t at = key_end + 1;  // after the ':'
    const size_t value_start = at;
    for (int depth = 0; at < json.size(); ++at) {
      const char c = json[at];
      if (c == '"') {
        at = string_end(at) - 1;
      } else if (c == '{' || c == '[') {
        ++depth;
      } else if (c == '}' || c == ']') {
        if (depth == 0) break;
        --depth;
      } else if (c == ',' && depth == 0) {
        break;
      }
    }
    members[key] = json.substr(value_start, at - value_start);
    i = at + 1;
  }
  return members;
}

// The option that sets a member of ParametersJson (or of its "extract"
// object, whose keys are the extraction options' names).
std::string OptionOfParameter(const std::string& key) {
  static const std::map<std::string, std::string> kOptions = {
      {"tile_size_px", "--tile-size"},
      {"overlap_m", "--overlap-m"},
      {"overlap_px", "--overlap-m"},
      {"window", "--window"},
      {"shard", "--shard"},
      {"terrain_height_m", "--height-m"},
      {"dem", "--dem"},
      {"model", "--model"},
      {"skipped_unreadable", "--skip-unreadable"}};
  const auto it = kOptions.find(key);
  if (it != kOptions.end()) return it->second;
  std::string option = "--" + key;
  for (char& c : option) c = c == '_' ? '-' : c;
  return option;
}

// Throws OptionError naming the first option whose value differs between
// the survey's first run (`stored`, its parameters JSON) and this one.
void RequireSameParameters(const std::string& survey,
                           const std::string& stored,
                           const std::string& current) {
  if (stored == current) return;
  // The first differing member, descending into nested objects ("extract",
  // its "filter"), whose keys are the extraction options' names.
  const auto first_difference = [](std::map<std::string, std::string>& a,
                                   std::map<std::string, std::string>& b) {
    for (const auto& [k, v] : b) {
      if (a[k] != v) return k;
    }
    for (const auto& [k, v] : a) {
      if (b[k] != v) return k;
    }
    return std::string();
  };
  auto before = JsonMembers(stored), now = JsonMembers(current);
  std::string key = first_difference(before, now);
  while (!key.empty() && now[key].size() > 1 && now[key][0] == '{' && !before[key].empty()) {
    auto inner_before = JsonMembers(before[key]), inner_now = JsonMembers(now[key]);
    const std::string inner = first_difference(inner_before, inner_now);
    if (inner.empty()) break;
    before = std::move(inner_before), now = std::move(inner_now), key = inner;
  }
  const std::string option = key.empty() ? "the options" : OptionOfParameter(key);
  throw OptionError(
      StrCat("--resume of survey '",
             survey,
             "' with ",
             option,
             key.empty() ? "" : StrCat(" ", now[key].empty() ? "unset" : now[key]),
             " but its first run had ",
             key.empty() ? "other ones" : (before[key].empty() ? "unset" : before[key]),
             ": resume with the first run's options"));
}

}  // namespace

void IngestOptions::Check() const {
  if (db_path.empty()) throw OptionError("--db is required");
  if (survey_name.empty()) throw OptionError("--survey must not be empty");
  if (!IsCalendarDate(acquisition_date))
    throw OptionError(
        StrCat("--date must be a calendar date YYYY-MM-DD, not '", acquisition_date, "'"));
  if (inputs.empty()) throw OptionError("ingest needs at least one input raster");
  if (tile_size_px < 64 || tile_size_px > 16384)
    throw OptionError(StrCat("--tile-size must be in [64, 16384] pixels, not ", tile_size_px));
  if (!(overlap_m >= 0 && overlap_m <= 1000))
    throw OptionError(StrCat("--overlap-m must be in [0, 1000], not ", overlap_m));
  if (threads < 0 || threads > 256)
    throw OptionError(StrCat("--threads must be in [0, 256] (0 = all cores), not ", threads));
  if (window.width < 0 || window.height < 0 || window.x < 0 || window.y < 0)
    throw OptionError("--window takes COL,ROW,WIDTH,HEIGHT with non-negative values");
  terrain.Check();
  extract.Check();
  if (adapt) adapt_options.Check();
  if (adapt_tiles < 1 || adapt_tiles > 1024)
    throw OptionError(StrCat("--adapt-tiles must be in [1, 1024], not ", adapt_tiles));
  normalise.Check();
  stitch.Check();
  lineage.Check();
  store.Check();
}

StartPoint ResumePoint(const store::Store& st,
                       const IngestOptions& o,
                       const std::string& parameters) {
  const auto existing = st.FindSurvey(o.survey_name);
  if (!existing) {
    throw InputError(StrCat(o.db_path, ": no survey '", o.survey_name, "' to resume"));
  }
  if (existing->status == store::SurveyStatus::kComplete) {
    throw InputError(
        StrCat(o.db_path, ": survey '", o.survey_name, "' is already complete; nothing to resume"));
  }
  if (existing->acquisition_date != o.acquisition_date) {
    throw OptionError(StrCat("--resume of survey '",
                             o.survey_name,
                             "' with --date ",
                             o.acquisition_date,
                             " but its first run had ",
                             existing->acquisition_date,
                             ": resume with the first run's options"));
  }
  RequireSameParameters(o.survey_name, existing->extraction_parameters_json, parameters);
  StartPoint start;
  start.survey = existing->id;
  start.completed = st.CompletedTiles(start.survey);
  std::map<store::TileId, std::string> key_of;
  for (const auto& e : st.TileLog(start.survey)) key_of[e.id] = e.tile_key;
  for (const auto& r : st.Intersections(start.survey)) {
    start.completed_ids[key_of[r.tile_id]].push_back(r.id);
  }
  return start;
}

void RefuseExistingSurvey(const store::Store& st, const IngestOptions& o) {
  if (const auto existing = st.FindSurvey(o.survey_name)) {
    throw InputError(
        StrCat(o.db_path,
               ": a survey named '",
               o.survey_name,
               "' already exists (id ",
               existing->id,
               ", ",
               existing->acquisition_date,
               ", ",
               existing->status == store::SurveyStatus::kComplete ? "complete" : "ingesting",
               "); choose another name, or --resume an interrupted ingest"));
  }
}

store::SurveyRecord NewSurveyRecord(const IngestOptions& o,
                                    const raster::SurveySource& source,
                                    const std::string& parameters) {
  const double gsd_m = source.info().gsd_m;
  store::SurveyRecord record;
  record.name = o.survey_name;
  record.acquisition_date = o.acquisition_date;
  record.sensor = o.sensor;
  for (const std::string& file : source.files()) {
    store::SourceFile f;
    f.path = file;
    f.sha256 = Sha256OfFile(file, &f.size_bytes);
    record.source_files.push_back(f);
  }
  record.gsd_m = gsd_m;
  record.crs_wkt = source.georef().crs_wkt;
  record.extraction_parameters_json = parameters;
  if (o.model_path.empty()) {
    const std::string_view yaml = classify::DefaultModelYaml(source.info().layout, gsd_m);
    record.model_hash = Sha256Hex(yaml.data(), yaml.size());
  } else {
    record.model_hash = Sha256OfFile(o.model_path);
  }
  record.software_version = SURVEY_VERSION;
  return record;
}

std::vector<int> TilesToExtract(const IngestOptions& o,
                                const raster::TileGrid& grid,
                                const std::set<std::string>& completed,
                                int* skipped) {
  std::vector<int> order;
  for (int t : o.shard.Tiles(grid)) {
    if (o.sharded() && completed.count(TileKey(grid.At(t), grid))) {
      ++*skipped;
      continue;
    }
    order.push_back(t);
  }
  return order;
}

std::vector<store::IntersectionId> ResumedTileIds(
    const std::vector<store::IntersectionId>& stored,
    const std::vector<store::IntersectionRecord>& intersections,
    const std::string& key) {
  SURVEY_CHECK(stored.size() == intersections.size())
      << key << ": resumed tile disagrees with the stored one (" << stored.size() << " vs "
      << intersections.size() << " intersections)";
  const std::vector<size_t> write_order = store::IntersectionWriteOrder(intersections);
  std::vector<store::IntersectionId> ids(stored.size());
  for (size_t i = 0; i < stored.size(); ++i) ids[write_order[i]] = stored[i];
  return ids;
}

IngestSummary Ingest(const IngestOptions& o, const ProgressCallback& progress) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  auto lap = start;
  // Seconds since the previous call.
  auto Lap = [&lap] {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - lap).count();
    lap = now;
    return s;
  };
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  raster::SurveySource source(o.inputs, o.skip_unreadable, threads);
  const double gsd_m = source.info().gsd_m;
  raster::CheckPlausibleGsd(gsd_m, source.files().front());
  const cv::Rect window = raster::ClipWindow(
      o.window, cv::Size(source.width(), source.height()), source.files().front());
  classify::Model model = classify::LoadModelOrDefault(
      o.model_path, source.info().layout, gsd_m, source.files().front());
  // The tiles are mapped to the model's band layout if they need it
  // (classify::Model::FitImage).
  model.CheckCanFit(source.info().layout, source.files().front());
  const int overlap_px = static_cast<int>(std::ceil(o.overlap_m / gsd_m));
  const raster::TileGrid grid(window.width,
                              window.height,
                              o.tile_size_px,
                              overlap_px,
                              features::TileAlignment(o.extract, gsd_m));
  // Pixels are relative to the window from here on.
  const geo::Georegistration geo(source.georef().OfWindow(window.x, window.y), o.terrain);
  IngestSummary summary;
  if (o.normalise.enabled()) {
    summary.normalisation = NormaliseSurvey(source, grid, window.tl(), model, o);
  }
  if (o.adapt) {
    model = AdaptToSurvey(
        source, grid, window.tl(), model, summary.normalisation, o, &summary.adaptation);
    summary.adapted = true;
  }
  const std::string parameters = ParametersJson(
      o, overlap_px, window, source, model, summary.adaptation, summary.normalisation);

  store::Store st(o.db_path, store::OpenMode::kCreate, o.store);
  summary.tiles_total = grid.size();
  summary.skipped_unreadable = source.skipped();
  StartPoint start_point;
  if (o.resume) {
    start_point = ResumePoint(st, o, parameters);
  } else {
    RefuseExistingSurvey(st, o);
    summary.phases.setup_s += Lap();
    const store::SurveyRecord record = NewSurveyRecord(o, source, parameters);
    summary.phases.hash_s += Lap();
    start_point.survey = st.CreateSurvey(record);  // InputError if the name exists
  }
  summary.survey = start_point.survey;
  const std::set<std::string>& completed = start_point.completed;

  // Unsharded, all tiles (see the header); a shard, its own not done yet.
  const std::vector<int> order = TilesToExtract(o, grid, completed, &summary.tiles_skipped);
  // Parallelism is over tiles. OpenCV's own parallel_for_ splits an image
  // into stripes by the threads it finds free, and some stages' results
  // differ by a pixel with the split (measured: 1 vs 2 workers moved two
  // intersections by 0.5 m), so it is switched off for the ingest.
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  struct RestoreOpenCvThreads {
    int n;
    ~RestoreOpenCvThreads() { cv::setNumThreads(n); }
  } restore{opencv_threads};
  std::optional<SeamStitcher> stitcher;
  if (!o.sharded()) stitcher.emplace(grid.rows(), grid.cols(), o.stitch);
  // From here the survey exists: a write that fails (a full disk, an I/O
  // error) leaves the tiles committed so far, which --resume keeps.
  try {
    {
      TilePipeline pipeline(source,
                            grid,
                            window.tl(),
                            geo,
                            model,
                            summary.normalisation,
                            o,
                            order,
                            std::min<int>(threads, std::max<size_t>(1, order.size())));
      for (int k = 0; k < static_cast<int>(order.size()); ++k) {
        if (o.stop && o.stop->load()) {
          summary.interrupted = true;
          break;
        }
        summary.phases.setup_s += k == 0 ? Lap() : 0.0;
        summary.phases.write_s += k > 0 ? Lap() : 0.0;
        Outcome out = pipeline.Take(k);
        summary.phases.extract_wait_s += Lap();
        if (out.error) std::rethrow_exception(out.error);
        const raster::Tile tile = grid.At(order[k]);
        const std::string key = TileKey(tile, grid);
        const bool done_before = completed.count(key) > 0;
        std::vector<store::RoadRecord> roads =
            stitcher ? stitcher->Add(out.features) : std::move(out.features.pieces);
        std::vector<store::IntersectionId> ids;
        if (done_before) {
          ids = ResumedTileIds(start_point.completed_ids[key], out.features.intersections, key);
          ++summary.tiles_skipped;
        } else if (out.failure) {
          st.RecordFailedTile(summary.survey, key, *out.failure);
          summary.failures.push_back({key, *out.failure});
        } else {
          const store::WriteTileResult written =
              st.WriteTile(summary.survey,
                           key,
                           out.features.intersections,
                           roads,
                           out.coverage ? &*out.coverage : nullptr);
          ids = written.intersection_ids;
          ++summary.tiles_written;
          summary.intersections += static_cast<int64_t>(written.intersection_ids.size());
          summary.roads += static_cast<int64_t>(written.road_ids.size());
        }
        if (!done_before && !out.failure) summary.megapixels += tile.core.area() * 1e-6;
        if (stitcher) stitcher->SetStoredIds(tile.index, ids);
        if (progress) {
          const auto elapsed = std::chrono::steady_clock::now() - start;
          progress({k + 1,
                    static_cast<int>(order.size()),
                    std::chrono::duration<double>(elapsed).count()});
        }
      }
    }
    summary.phases.write_s += Lap();
    if (summary.failures.empty() && !summary.interrupted) {
      if (!o.sharded()) {
        summary.lineage = MatchLineages(st, summary.survey, o.lineage);
        summary.lineage_matched = true;
      }
      st.FinishSurvey(summary.survey);
      summary.complete = true;
    }
  } catch (const OutputError& e) {
    throw OutputError(StrCat(e.what(),
                             "; the store keeps the ",
                             summary.tiles_written,
                             " tiles written by this run: fix the cause (free space) and run",
                             " the same command with --resume"));
  }
  summary.phases.lineage_s += Lap();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace survey::ingest
