// survey merge: shard stores of one survey into one store (ingest/merge.h).
#include <signal.h>

#include <cstdio>

#include "survey/util/same_file.h"

#include "commands.h"

namespace survey::tools {

CLI::App* AddMergeCommand(CLI::App& app, MergeOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "merge",
      "Combine the shard stores of one survey (survey ingest --shard K/N) into one store\n"
      "whose content equals a single-machine ingest: roads are stitched across the shards'\n"
      "tiles, then the survey is matched to the output's earlier surveys (lineage ids).\n"
      "All or nothing: OUTPUT.partial is renamed over the output once complete, so an\n"
      "interrupted merge leaves the output as it was.");
  sub->add_option("shards", o->merge.shards, "Shard stores")->required();
  sub->add_option("--output,-o", o->merge.output, "Store to create or add the survey to")
      ->required();
  sub->add_flag("--quiet,-q", o->quiet, "No progress or summary on stderr");
  return sub;
}

int RunMerge(const MergeOptions& o) {
  // SIGINT / SIGTERM stop the merge between tiles, leaving the output as it
  // was (merge.h); a second signal kills at once, which is as safe.
  const StopSignals signals;
  std::vector<PathOption> shards;
  for (const auto& p : o.merge.shards) shards.push_back({"shard", p});
  CheckOutputsAreNotInputs({{"-o", o.merge.output}}, shards);
  ingest::MergeOptions merge = o.merge;
  merge.stop = signals.flag();
  bool progress_open = false;  // a progress line without its newline
  if (!o.quiet) {
    merge.progress = [&progress_open](int done, int total) {
      std::fprintf(stderr, "\rmerge: %d/%d tiles", done, total);
      progress_open = done != total;
      if (!progress_open) std::fputc('\n', stderr);
      std::fflush(stderr);
    };
  }
  ingest::MergeSummary s;
  try {
    s = ingest::MergeShards(merge);
  } catch (...) {
    if (progress_open) std::fputc('\n', stderr);  // main's error line on a line of its own
    throw;
  }
  if (progress_open) std::fputc('\n', stderr);
  if (s.interrupted) {
    const int sig = signals.signal();
    std::fprintf(stderr,
                 "survey: error: merge interrupted by %s; %s was left as it was: run the same "
                 "command again\n",
                 sig == SIGTERM ? "SIGTERM" : "SIGINT",
                 o.merge.output.c_str());
    return 128 + sig;  // the shell's convention: 130 for SIGINT, 143 for SIGTERM
  }
  if (!o.quiet) {
    std::fprintf(stderr,
                 "merge: %zu shards, %d tiles, %lld intersections, %lld roads; lineage: %d "
                 "matched, offset (%.2f, %.2f) m; wrote %s\n",
                 o.merge.shards.size(),
                 s.tiles,
                 static_cast<long long>(s.intersections),
                 static_cast<long long>(s.roads),
                 s.lineage.matched,
                 s.lineage.offset_east_m,
                 s.lineage.offset_north_m,
                 o.merge.output.c_str());
  }
  return 0;
}

}  // namespace survey::tools
