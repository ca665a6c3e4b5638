// The onboard verbs: `survey navigate` runs the navigator (nav/navigator.h) on
// a flight recording (flight/recording.h), `survey fly` simulates a flight
// into a recording and then navigates it. Both write into --out:
//   nav.csv       one row per frame (columns in the README)
//   matches.csv   one row per matched pair of an accepted fix (Fig. 13)
//   summary.json  the figures of the flight (README)
//   *.png         the report (tools/nav_report.py), when python3 with
//                 matplotlib is found
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "survey/features/extract.h"
#include "survey/nav/navigator.h"

namespace survey::tools {

struct NavigateOptions {
  std::string db;
  std::string frames_dir;  // the recording directory (flight.json, frames.csv, frames/)
  std::string imu;         // "" = DIR/imu.csv (it must be the recording's)
  std::string camera;      // "" = DIR/camera.json; else a camera JSON of the frames' size
  std::string out_dir;
  std::string model;       // "" = the bundled default
  bool immutable = false;  // open the store with OpenMode::kImmutable (ship files)
  bool json = false;       // summary on stdout
  bool quiet = false;
  bool report = true;         // run tools/nav_report.py
  int max_frames = 0;         // 0 = all
  bool relative = true;       // frame-to-frame velocity updates
  bool spline_fixes = false;  // fuse the matcher's roads-only fixes too
  // nav::NavigatorOptions of the same names (their defaults there).
  double fix_correlation_s = nav::NavigatorOptions().fix_correlation_s;
  double fix_correlation_weight = nav::NavigatorOptions().fix_correlation_weight;
  bool fix_bias = nav::NavigatorOptions().fix_bias;
  double fix_white_fraction = nav::NavigatorOptions().fix_white_fraction;
  double fix_shift_sigma_m = nav::NavigatorOptions().fix_shift_sigma_m;
  int relative_baseline_frames = nav::NavigatorOptions().relative_baseline_frames;
  nav::MatcherOptions matcher;
  features::ExtractOptions extract;
};
CLI::App* AddNavigateCommand(CLI::App& app, NavigateOptions* options);
int RunNavigate(const NavigateOptions& options);

struct FlyOptions {
  std::string ortho;         // imagery the frames are rendered from
  std::string plan;          // flight plan JSON
  std::string camera;        // "" = the plan's camera
  double height_m = 0.0;     // ground height, WGS84 ellipsoidal
  int64_t seed = -1;         // < 0: the plan's
  NavigateOptions navigate;  // db, out_dir, model, json, ...
};
CLI::App* AddFlyCommand(CLI::App& app, FlyOptions* options);
int RunFly(const FlyOptions& options);

}  // namespace survey::tools
