// survey flight-sim: a simulated flight written as a recording.
#include "flight_sim_command.h"

#include <cstdio>

#include "survey/flight/plan.h"
#include "survey/flight/recording.h"
#include "survey/flight/simulate.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "commands.h"

namespace survey::tools {

void AddSimulationFlags(CLI::App* sub, SimulationFlags* o) {
  sub->add_option("--ortho", o->ortho, "Imagery the frames are rendered from")->required();
  sub->add_option("--plan", o->plan, "Flight plan JSON")->required();
  sub->add_option("--camera", o->camera, "Camera JSON (overrides the plan's \"camera\")");
  sub->add_option("--seed", o->seed, "Random seed (default: the plan's, else 1)")
      ->check(CLI::Validator(
          [](std::string& value) {
            return value.rfind('-', 0) == 0 ? std::string("must be >= 0") : std::string();
          },
          "N >= 0"));
  sub->add_option("--height-m", o->height_m, "Ground height (flat terrain, WGS84 ellipsoidal)")
      ->capture_default_str();
}

flight::SimulateOptions SimulateOptionsOf(const SimulationFlags& o) {
  flight::SimulateOptions s;
  s.ortho = o.ortho;
  s.plan_path = o.plan;
  s.plan = flight::ReadFlightPlan(o.plan);
  if (!o.camera.empty()) s.camera = flight::ReadCameraJson(o.camera);
  if (o.seed >= 0) s.seed = static_cast<uint64_t>(o.seed);
  s.ground_height_m = o.height_m;
  return s;
}

CLI::App* AddFlightSimCommand(CLI::App& app, FlightSimOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "flight-sim",
      "Simulate a flight over georeferenced imagery (any GDAL raster) and write a flight\n"
      "recording to --out: flight.json, camera.json, truth.csv (100 Hz truth), imu.csv\n"
      "(specific force, angular rate, barometric height with the plan's IMU grade),\n"
      "imu_errors.csv (the true biases), frames.csv and frames/*.png (RGBA, alpha 0 =\n"
      "outside the imagery). Flat, non-rotating NED about the first waypoint on the\n"
      "ground. Plan and camera formats: README \"Flight plans and cameras\". Exit codes:\n"
      "2 bad option, 3 bad plan/camera/imagery (a waypoint outside the imagery), 5\n"
      "cannot write.");
  AddSimulationFlags(sub, &o->simulation);
  sub->add_option("--out,-o", o->out_dir, "Recording directory (replaced if a recording)")
      ->required();
  sub->add_flag("--no-frames", o->no_frames, "Write truth and IMU only, no frames");
  sub->add_flag("--json", o->json, "Print a JSON summary on stdout");
  sub->add_flag("--quiet,-q", o->quiet, "No progress on stderr");
  return sub;
}

int RunFlightSim(const FlightSimOptions& o) {
  flight::SimulateOptions s = SimulateOptionsOf(o.simulation);
  s.out_dir = o.out_dir;
  s.frames = !o.no_frames;
  if (!o.quiet) s.progress = DecileProgress("flight-sim:");
  const flight::SimulateSummary r = flight::SimulateFlight(s);
  if (!o.quiet) {
    std::fprintf(stderr,
                 "flight-sim: %.2f km in %.1f s, %d frames (%.1f ms each), footprint %.0f x %.0f "
                 "m at %.2f m/px, wrote %s in %.1f s\n",
                 r.length_km,
                 r.duration_s,
                 r.frames,
                 r.render_ms_per_frame,
                 r.footprint_across_m,
                 r.footprint_along_m,
                 r.frame_gsd_m,
                 r.out_dir.c_str(),
                 r.seconds);
  }
  if (o.json) {
    JsonWriter w(2);
    w.BeginObject();
    w.Key("out").String(r.out_dir);
    w.Key("length_km").Double(r.length_km, 6);
    w.Key("duration_s").Double(r.duration_s, 6);
    w.Key("frames").Int(r.frames);
    w.Key("imu_samples").Int(r.imu_samples);
    w.Key("max_bank_deg").Double(r.max_bank_deg, 6);
    w.Key("footprint_across_m").Double(r.footprint_across_m, 6);
    w.Key("footprint_along_m").Double(r.footprint_along_m, 6);
    w.Key("frame_gsd_m").Double(r.frame_gsd_m, 6);
    w.Key("mean_valid_fraction").Double(r.mean_valid_fraction, 6);
    w.Key("render_ms_per_frame").Double(r.render_ms_per_frame, 4);
    w.Key("seconds").Double(r.seconds, 4);
    w.EndObject();
    std::printf("%s\n", w.str().c_str());
  }
  return kExitOk;
}

}  // namespace survey::tools
