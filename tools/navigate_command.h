// The onboard verbs: `survey navigate` runs the navigator on a flight
// recording (replay/replay.h), `survey fly` simulates a flight into a
// recording (flight/simulate.h) and then navigates it. Both write into --out
// nav.csv, matches.csv and summary.json (replay/report.h) and the report
// plots *.png (tools/nav_report.py), when python3 with matplotlib is found.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "survey/replay/setup.h"

#include "flight_sim_command.h"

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
  bool report = true;            // run tools/nav_report.py
  replay::ReplayOptions replay;  // matcher, extraction, updates, --max-frames
};
CLI::App* AddNavigateCommand(CLI::App& app, NavigateOptions* options);
int RunNavigate(const NavigateOptions& options);

struct FlyOptions {
  SimulationFlags simulation;  // ortho, plan, camera, seed, height
  NavigateOptions navigate;    // db, out_dir, model, json, ...
};
CLI::App* AddFlyCommand(CLI::App& app, FlyOptions* options);
int RunFly(const FlyOptions& options);

}  // namespace survey::tools
