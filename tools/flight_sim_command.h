// survey flight-sim: simulates a flight over georeferenced imagery and writes
// a flight recording (truth, IMU, barometer, camera frames).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace survey::tools {

struct FlightSimOptions {
  std::string ortho;
  std::string plan;
  std::string camera;  // optional camera JSON; overrides the plan's camera
  std::string out_dir;
  bool no_frames = false;
  int64_t seed = -1;  // < 0: the plan's seed
  double height_m = 0.0;
  bool json = false;
  bool quiet = false;
};
CLI::App* AddFlightSimCommand(CLI::App& app, FlightSimOptions* options);
int RunFlightSim(const FlightSimOptions& options);

}  // namespace survey::tools
