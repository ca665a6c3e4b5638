// survey flight-sim: simulates a flight over georeferenced imagery and writes
// a flight recording (truth, IMU, barometer, camera frames).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

#include "survey/flight/simulate.h"

namespace survey::tools {

// The flight to simulate, as flight-sim and fly take it.
struct SimulationFlags {
  std::string ortho;      // imagery the frames are rendered from
  std::string plan;       // flight plan JSON
  std::string camera;     // "" = the plan's camera
  int64_t seed = -1;      // < 0: the plan's seed
  double height_m = 0.0;  // ground height, WGS84 ellipsoidal
};
// --ortho, --plan, --camera, --seed, --height-m.
void AddSimulationFlags(CLI::App* sub, SimulationFlags* flags);
// The simulation of `flags` (the plan and camera files read; out_dir,
// frames and progress left to the caller). Throws as flight::ReadFlightPlan
// and ReadCameraJson.
flight::SimulateOptions SimulateOptionsOf(const SimulationFlags& flags);

struct FlightSimOptions {
  SimulationFlags simulation;
  std::string out_dir;
  bool no_frames = false;
  bool json = false;
  bool quiet = false;
};
CLI::App* AddFlightSimCommand(CLI::App& app, FlightSimOptions* options);
int RunFlightSim(const FlightSimOptions& options);

}  // namespace survey::tools
