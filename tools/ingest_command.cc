// survey ingest: imagery of one survey into the feature store (ingest/ingest.h).
#include <signal.h>

#include <cstdio>

#include "survey/classify/default_model.h"
#include "survey/raster/window.h"
#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {
namespace {

bool g_progress_open = false;  // a progress line without its newline

// One progress line, rewritten in place: tiles done/total, rate and ETA.
void PrintProgress(const ingest::IngestProgress& p) {
  const double rate = p.elapsed_s > 0 ? p.done / p.elapsed_s : 0.0;
  const double eta_s = rate > 0 ? (p.total - p.done) / rate : 0.0;
  std::fprintf(stderr,
               "\ringest: %d/%d tiles (%3.0f%%), %.2f tiles/s, ETA %.0f s   ",
               p.done,
               p.total,
               p.total ? 100.0 * p.done / p.total : 100.0,
               rate,
               eta_s);
  g_progress_open = p.done != p.total;
  if (p.done == p.total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace

CLI::App* AddIngestCommand(CLI::App& app, IngestOptions* o) {
  ingest::IngestOptions& in = o->ingest;
  CLI::App* sub = app.add_subcommand(
      "ingest",
      "Extract the road network of one imagery survey (files, folders or VRTs) tile by tile\n"
      "and add it to a GeoPackage feature store as one survey: intersections owned by the\n"
      "tile whose core holds them, roads stitched across tile borders, positions in\n"
      "lon/lat/height and ECEF, branch azimuths from true north; then match the survey's\n"
      "intersections to the earlier surveys (lineage ids). One transaction per tile:\n"
      "--resume finishes an interrupted ingest.");
  sub->add_option("inputs", in.inputs, "Input rasters, folders or VRTs")->required();
  sub->add_option("--db", in.db_path, "Feature store (created if missing)")->required();
  sub->add_option("--survey", in.survey_name, "Survey name, new in the store")->required();
  sub->add_option("--date", in.acquisition_date, "Acquisition date YYYY-MM-DD")->required();
  sub->add_option("--sensor", in.sensor, "Sensor description (free text)");
  sub->add_option("--model,-m",
                  in.model_path,
                  std::string("Classifier model from `survey train` (default: ") +
                      classify::kDefaultModelSummary + ")");
  sub->add_option("--tile-size", in.tile_size_px, "Tile core size, pixels [64, 16384]")
      ->capture_default_str();
  sub->add_option("--overlap-m", in.overlap_m, "Tile overlap on each side, metres")
      ->capture_default_str();
  sub->add_option("--threads", in.threads, "Worker threads (0 = all cores)")->capture_default_str();
  sub->add_option("--shard",
                  o->shard,
                  "Process only shard K of N (every N-th tile) into its own store; "
                  "combine the shards with `survey merge`");
  sub->add_flag("--resume", in.resume, "Continue an interrupted ingest of --survey");
  sub->add_flag("--skip-unreadable",
                in.skip_unreadable,
                "Leave out files of input folders that are named as rasters but cannot be read "
                "(recorded in the survey's parameters as skipped_unreadable); without it they "
                "fail the ingest");
  sub->add_option("--height-m", in.terrain.height_m, "Flat terrain ellipsoidal height, metres")
      ->capture_default_str();
  sub->add_option("--dem", in.terrain.dem_path, "DEM raster of ellipsoidal heights");
  sub->add_option("--window", o->window, "Only this pixel window: COL,ROW,WIDTH,HEIGHT")
      ->delimiter(',')
      ->expected(4);
  AddExtractionOptions(sub, &in.extract);
  AddNormaliseOptions(sub, &in.normalise);
  AddAdaptOptions(sub, &in.adapt, &in.adapt_options);
  sub->add_option("--adapt-tiles",
                  in.adapt_tiles,
                  "Tiles (evenly spaced in tiling order) the survey's adaptation and "
                  "normalisation sample [1, 1024]")
      ->capture_default_str();
  sub->add_flag("--quiet,-q", o->quiet, "No progress or summary on stderr");
  return sub;
}

int RunIngest(const IngestOptions& o) {
  ingest::IngestOptions in = o.ingest;
  if (!o.shard.empty()) in.shard = raster::Shard::Parse(o.shard);
  in.window = raster::WindowFromValues(o.window);
  in.Check();
  std::vector<PathOption> inputs;
  for (const auto& p : in.inputs) inputs.push_back({"input", p});
  inputs.push_back({"--model", in.model_path});
  inputs.push_back({"--dem", in.terrain.dem_path});
  CheckOutputsAreNotInputs({{"--db", in.db_path}}, inputs);
  // SIGINT / SIGTERM stop the ingest between tiles (ingest.h).
  const StopSignals signals;
  in.stop = signals.flag();
  ingest::IngestSummary s;
  try {
    s = ingest::Ingest(in, o.quiet ? ingest::ProgressCallback() : PrintProgress);
  } catch (...) {
    // main's error line goes on a line of its own.
    if (g_progress_open) std::fputc('\n', stderr);
    throw;
  }
  if (in.normalise.enabled() && (!o.quiet || s.normalisation.missing_radiometry)) {
    if (g_progress_open) std::fputc('\n', stderr);
    g_progress_open = false;
    std::fprintf(stderr,
                 "%s: %s\n",
                 s.normalisation.missing_radiometry ? "survey: warning: ingest" : "ingest",
                 s.normalisation.Summary().c_str());
  }
  if (s.adapted && !s.adaptation.applied) {
    if (g_progress_open) std::fputc('\n', stderr);
    g_progress_open = false;
    std::fprintf(stderr,
                 "survey: warning: ingest: %s; the survey used the unadapted model\n",
                 s.adaptation.warning.c_str());
  } else if (s.adapted && !o.quiet) {
    if (g_progress_open) std::fputc('\n', stderr);
    g_progress_open = false;
    std::fprintf(stderr, "ingest: %s\n", s.adaptation.Summary().c_str());
  }
  if (s.interrupted) {
    if (g_progress_open) std::fputc('\n', stderr);
    const int sig = signals.signal();
    std::fprintf(stderr,
                 "survey: error: interrupted by %s after %d of %d tiles written by this run; "
                 "the store holds whole tiles only: run the same command with --resume to "
                 "finish survey '%s'\n",
                 sig == SIGTERM ? "SIGTERM" : "SIGINT",
                 s.tiles_written,
                 s.tiles_total,
                 in.survey_name.c_str());
    return 128 + sig;  // the shell's convention: 130 for SIGINT, 143 for SIGTERM
  }
  if (!s.skipped_unreadable.empty()) {
    if (g_progress_open) std::fputc('\n', stderr);
    g_progress_open = false;
    std::fprintf(stderr,
                 "survey: warning: skipped %zu unreadable file(s) (--skip-unreadable), recorded "
                 "in the survey's parameters as skipped_unreadable; the first: %s: %s\n",
                 s.skipped_unreadable.size(),
                 s.skipped_unreadable[0].path.c_str(),
                 s.skipped_unreadable[0].reason.c_str());
  }
  if (!s.failures.empty()) {
    throw InputError(StrCat(s.failures.size(),
                            " of ",
                            s.tiles_total,
                            " tiles could not be read",
                            " (first: ",
                            s.failures[0].tile_key,
                            ": ",
                            s.failures[0].message,
                            "); the others are stored, the failed ones logged in ingest_tiles;",
                            " run again with --resume to retry them"));
  }
  if (!o.quiet) {
    std::fprintf(stderr,
                 "ingest: survey '%s' (id %lld): %d tiles written, %d skipped, %lld "
                 "intersections, %lld roads, %.1f Mpx in %.1f s (%.2f Mpx/s)",
                 in.survey_name.c_str(),
                 static_cast<long long>(s.survey),
                 s.tiles_written,
                 s.tiles_skipped,
                 static_cast<long long>(s.intersections),
                 static_cast<long long>(s.roads),
                 s.megapixels,
                 s.seconds,
                 s.seconds > 0 ? s.megapixels / s.seconds : 0.0);
    if (s.lineage_matched) {
      std::fprintf(stderr,
                   "; lineage: %d of %d matched to %d earlier, offset (%.2f, %.2f) m from %d pairs",
                   s.lineage.matched,
                   s.lineage.survey_intersections,
                   s.lineage.reference_intersections,
                   s.lineage.offset_east_m,
                   s.lineage.offset_north_m,
                   s.lineage.pairs);
    }
    std::fputc('\n', stderr);
  }
  return 0;
}

}  // namespace survey::tools
