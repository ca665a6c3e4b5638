// survey navigate and survey fly: flags, progress and the report plots; the
// replay itself is replay/replay.h.
#include "navigate_command.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "survey/classify/default_model.h"
#include "survey/flight/plan.h"
#include "survey/flight/recording.h"
#include "survey/flight/simulate.h"
#include "survey/replay/replay.h"
#include "survey/replay/report.h"
#include "survey/replay/setup.h"
#include "survey/store/store.h"
#include "survey/util/error.h"

#include "commands.h"

namespace survey::tools {
namespace fs = std::filesystem;
namespace {

// The report script: $SURVEY_NAV_REPORT, else tools/nav_report.py of the
// source tree this binary was built from, else beside the binary.
std::string FindReportScript() {
  if (const char* env = std::getenv("SURVEY_NAV_REPORT")) return fs::exists(env) ? env : "";
  const fs::path source = fs::path(SURVEY_TOOLS_SOURCE_DIR) / "nav_report.py";
  if (fs::exists(source)) return source.string();
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = self.parent_path() / "nav_report.py";
    if (fs::exists(beside)) return beside.string();
  }
  return "";
}

// Removes `dir` on the way out of a failing verb if the verb made it, so a
// failure leaves no output folder behind.
struct RemoveIfMade {
  std::string dir;
  bool made = false, done = false;
  ~RemoveIfMade() {
    std::error_code ignored;
    if (made && !done) fs::remove_all(dir, ignored);
  }
};

// The matcher's options beyond the paper's gates (nav/matcher.h), for
// navigate and fly alike.
void AddMatcherExtraOptions(CLI::App* sub, nav::MatcherOptions* m) {
  sub->add_flag("--adaptive-angle-gate,!--no-adaptive-angle-gate",
                m->adaptive_angle_gate,
                "Branch angle gate from the descriptor's uncertainty and the heading sigma, "
                "--max-angle-deg its floor")
      ->capture_default_str();
  sub->add_option("--centreline-sigma-px",
                  m->centreline_sigma_px,
                  "Adaptive gate: lateral 1-sigma of a branch line's end, pixels")
      ->capture_default_str();
  sub->add_option("--branch-window-m",
                  m->branch_window_m,
                  "Adaptive gate: arc of a branch's line fit, metres")
      ->capture_default_str();
  sub->add_option(
         "--store-gsd-m", m->store_gsd_m, "Adaptive gate: the store's GSD (0: its surveys')")
      ->capture_default_str();
  sub->add_flag("--consensus-candidates,!--no-consensus-candidates",
                m->consensus_candidates,
                "Pattern thread: intersections failing only the descriptor gates (n_b within "
                "one, azimuths within --consensus-angle-deg) match when --consensus-min-pairs "
                "agree on one transform")
      ->capture_default_str();
  sub->add_option("--consensus-angle-deg",
                  m->consensus_angle_deg,
                  "Mean branch difference bound of a consensus candidate")
      ->capture_default_str();
  sub->add_option("--one-intersection-max-gate-m",
                  m->one_intersection_max_gate_m,
                  "One-intersection fixes only while the position gate's radius is at most this "
                  "(0: always)")
      ->capture_default_str();
  sub->add_option("--consensus-min-pairs",
                  m->consensus_min_pairs,
                  "Pairs a consensus-candidate pattern needs (3-16)")
      ->capture_default_str();
}

// The flags navigate and fly share: the store, the outputs, the navigator.
void AddNavigatorFlags(CLI::App* sub, NavigateOptions* o) {
  sub->add_option("--db",
                  o->db,
                  "Feature store (opened read-only), or a ship file (verified and indexed when\n"
                  "FILE.manifest.json is beside it)")
      ->required();
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("--model", o->model, "Classifier model (default: the bundled one)");
  sub->add_flag(
      "--immutable", o->immutable, "Open the store immutable (a ship file on read-only media)");
  sub->add_flag("--json", o->json, "Print the summary JSON on stdout");
  sub->add_flag("--quiet", o->quiet, "No progress on stderr");
  sub->add_flag("!--no-report", o->report, "Do not run tools/nav_report.py");
  nav::NavigatorOptions* r = &o->replay.navigator;
  sub->add_flag("!--no-relative", r->relative_updates, "No frame-to-frame velocity updates");
  sub->add_flag("--spline-fixes", r->spline_fixes, "Fuse the roads-only (spline) fixes too");
  sub->add_option("--max-angle-deg", r->matcher.max_angle_deg, "Matcher branch angle gate")
      ->capture_default_str();
  sub->add_option("--max-distance-m",
                  r->matcher.max_distance_m,
                  "Matcher position gate (raised to the initial k-sigma radius, bounded by the "
                  "k-sigma ellipse)")
      ->capture_default_str();
  sub->add_option("--search-sigma", r->matcher.search_sigma, "k of the k-sigma search ellipse")
      ->capture_default_str();
  AddMatcherExtraOptions(sub, &r->matcher);
  AddExtractionOptions(sub, &r->extract);
}

}  // namespace

CLI::App* AddNavigateCommand(CLI::App& app, NavigateOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "navigate",
      "Navigate a flight recording (survey fly writes one) against a feature store without\n"
      "GNSS: strapdown IMU in an error-state Kalman filter, barometric height, absolute fixes\n"
      "from matching each frame's road features with the store (gated, never a false one\n"
      "fused on purpose) and ground velocity from frame-to-frame registration. Writes\n"
      "nav.csv, matches.csv, summary.json and the report plots into --out; progress on\n"
      "stderr, --json prints the summary on stdout. Exit codes as survey --help; 3 for a\n"
      "recording that is invalid (gaps or non-monotonic IMU time, missing fields), that\n"
      "starts outside the store's extent, or a store that is not a survey store.");
  sub->add_option(
         "--frames", o->frames_dir, "Recording directory (flight.json, frames.csv, frames/)")
      ->required();
  sub->add_option("--imu", o->imu, "IMU CSV (default: the recording's imu.csv, the only one read)");
  sub->add_option("--camera", o->camera, "Camera JSON (default: the recording's camera.json)");
  AddNavigatorFlags(sub, o);
  nav::NavigatorOptions* r = &o->replay.navigator;
  sub->add_option("--fix-correlation-s",
                  r->fix_correlation_s,
                  "Fixes sharing a map feature within this many seconds are correlated (0 off)")
      ->capture_default_str();
  sub->add_option("--fix-correlation-weight",
                  r->fix_correlation_weight,
                  "A fix with k such repeats is fused with its covariance times 1 + weight k")
      ->capture_default_str();
  sub->add_flag("--fix-bias,!--no-fix-bias",
                r->fix_bias,
                "Fixes as a bias shared by fixes on the same map features plus white noise "
                "(nav/navigator.h), instead of the repeated-fix inflation")
      ->capture_default_str();
  sub->add_option("--fix-white-fraction",
                  r->fix_white_fraction,
                  "With --fix-bias: the share of a fix's covariance that is white")
      ->capture_default_str();
  sub->add_option("--fix-shift-sigma-m",
                  r->fix_shift_sigma_m,
                  "With --fix-bias: 1-sigma of the shift common to all map features (m)")
      ->capture_default_str();
  sub->add_flag("--relative-clone,!--no-relative-clone",
                r->relative_clone,
                "Relative updates as the feature shift against a clone of the anchor's pose "
                "(nav/filter.h), across heading fixes too")
      ->capture_default_str();
  sub->add_option("--relative-baseline-frames",
                  r->relative_baseline_frames,
                  "Frames between the two frames of a relative (velocity) update")
      ->capture_default_str();
  sub->add_option("--max-frames", o->replay.max_frames, "Stop after this many frames (0 = all)")
      ->check(CLI::NonNegativeNumber);
  return sub;
}

int RunNavigate(const NavigateOptions& o) {
  o.replay.Check();
  const fs::path dir(o.frames_dir);
  if (!o.imu.empty()) {
    std::error_code ec;
    if (!fs::equivalent(o.imu, dir / "imu.csv", ec)) {
      throw OptionError("--imu " + o.imu + ": must be the recording's imu.csv (" +
                        (dir / "imu.csv").string() + "); a recording is read as a whole");
    }
  }
  const store::Store store = replay::OpenMatcherStore(o.db, o.immutable);
  const store::LonLatBox extent = replay::ExtentOf(store, o.db);
  flight::Recording rec = flight::ReadRecording(o.frames_dir);
  if (!o.camera.empty()) replay::ReplaceCamera(&rec, o.camera);
  replay::CheckRecordingOverStore(rec, extent, o.frames_dir, o.db);
  const replay::NavigatorSetup setup = replay::SetUpNavigator(rec.meta, o.replay);
  const classify::Model model =
      classify::LoadModelOrDefault(o.model, raster::BandLayout::kRgb, "the frames");
  replay::FlightReplay flight_replay(store, rec, model, setup);

  // A failure from here on (an unreadable frame, a full disk) removes the
  // output folder if this run made it.
  RemoveIfMade cleanup{o.out_dir, !fs::exists(o.out_dir)};
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw OutputError(o.out_dir + ": cannot create: " + ec.message());

  replay::FlightReport report(rec);
  flight_replay.Run(o.replay.max_frames, &report, [&o](const replay::FlightReplay::Progress& p) {
    if (o.quiet || ((p.frame - 1) % 20 != 0 && p.frame != p.frames)) return;
    std::fprintf(stderr,
                 "\rframe %zu/%zu  t %.1f s  fixes %d  error %.1f m  unaided %.1f m   ",
                 p.frame,
                 p.frames,
                 p.time_s,
                 p.fixes,
                 p.score.error_m,
                 p.score.unaided_error_m);
    std::fflush(stderr);
  });
  if (!o.quiet) std::fprintf(stderr, "\n");
  WriteTextOutput((fs::path(o.out_dir) / "nav.csv").string(), report.NavCsv());
  WriteTextOutput((fs::path(o.out_dir) / "matches.csv").string(), report.MatchesCsv());
  const std::string summary =
      report.SummaryJson({o.frames_dir, o.db, o.replay.navigator.relative_updates},
                         rec.meta,
                         rec.imu.back().t_s - rec.meta.initial_state.t_s,
                         flight_replay.navigator().aided_filter().counts());
  WriteTextOutput((fs::path(o.out_dir) / "summary.json").string(), summary);
  cleanup.done = true;  // the plots below are optional: their failure is a note

  if (o.report) {
    const std::string script = FindReportScript();
    if (script.empty() || !fs::exists("/usr/bin/python3")) {
      std::fprintf(stderr,
                   "survey: no report plots: tools/nav_report.py or /usr/bin/python3 not found\n");
    } else {
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + o.out_dir + "'" +
                              (o.quiet ? " > /dev/null" : " 1>&2");
      const int rc = std::system(cmd.c_str());
      if (rc != 0) {
        std::fprintf(stderr,
                     "survey: the report script failed (exit %d); is python3-matplotlib "
                     "installed (tools/install_deps.sh)?\n",
                     rc);
      }
    }
  }
  if (o.json) std::printf("%s", summary.c_str());
  return 0;
}

CLI::App* AddFlyCommand(CLI::App& app, FlyOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "fly",
      "Simulate a flight over --ortho with --plan (as survey flight-sim, into OUT/recording)\n"
      "and navigate it against the store (as survey navigate): nav.csv, matches.csv,\n"
      "summary.json and the report plots in --out. A plan with a waypoint outside the\n"
      "store's extent is refused (exit 3).");
  AddSimulationFlags(sub, &o->simulation);
  AddNavigatorFlags(sub, &o->navigate);
  return sub;
}

int RunFly(const FlyOptions& o) {
  const NavigateOptions& n = o.navigate;
  n.replay.Check();
  flight::SimulateOptions s = SimulateOptionsOf(o.simulation);
  {
    const store::Store store = replay::OpenMatcherStore(n.db, n.immutable);
    replay::CheckPlanOverStore(s.plan, replay::ExtentOf(store, n.db), o.simulation.plan, n.db);
  }
  // A failure from here on (an unreadable --ortho, a full disk) removes the
  // output folder if this run made it: nothing is left behind.
  RemoveIfMade cleanup{n.out_dir, !fs::exists(n.out_dir)};
  std::error_code ec;
  fs::create_directories(n.out_dir, ec);
  if (ec) throw OutputError(n.out_dir + ": cannot create: " + ec.message());
  s.out_dir = (fs::path(n.out_dir) / "recording").string();
  if (!n.quiet) s.progress = DecileProgress("fly: simulating");
  const flight::SimulateSummary r = flight::SimulateFlight(s);
  if (!n.quiet) {
    std::fprintf(stderr,
                 "fly: %.2f km, %d frames, footprint %.0f x %.0f m at %.2f m/px; navigating\n",
                 r.length_km,
                 r.frames,
                 r.footprint_across_m,
                 r.footprint_along_m,
                 r.frame_gsd_m);
  }
  NavigateOptions nav = n;
  nav.frames_dir = s.out_dir;
  const int code = RunNavigate(nav);
  cleanup.done = true;
  return code;
}

}  // namespace survey::tools
