// One simulated flight over georeferenced imagery, written as a recording
// (recording.h): the library side of `survey flight-sim`, and what `survey
// fly` calls before it navigates.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "survey/flight/plan.h"
#include "survey/geo/camera.h"

namespace survey::flight {

struct SimulateOptions {
  std::string ortho;      // the imagery the frames are rendered from (any GDAL raster)
  std::string plan_path;  // names the plan in messages
  FlightPlan plan;
  // The camera: this, else the plan's "camera", else 640x480 with a 60
  // degree horizontal field of view.
  std::optional<geo::PinholeCamera> camera;
  std::string out_dir;           // the recording directory
  bool frames = true;            // false: no frames rendered (frames.csv empty)
  std::optional<uint64_t> seed;  // overrides the plan's
  double ground_height_m = 0.0;  // flat terrain, WGS84 ellipsoidal height
  // Called with the fraction done (0..1) now and then; may be empty.
  std::function<void(double)> progress;

  void Check() const;  // throws OptionError naming the option
};

struct SimulateSummary {
  std::string out_dir;
  double length_km = 0.0;
  double duration_s = 0.0;
  int frames = 0;
  int imu_samples = 0;
  double max_bank_deg = 0.0;
  // The ground footprint of a level frame: across (image x) and along
  // (image y) track, metres, and its ground sampling distance at the centre.
  double footprint_across_m = 0.0;
  double footprint_along_m = 0.0;
  double frame_gsd_m = 0.0;
  double mean_valid_fraction = 0.0;  // of the frames' pixels
  double render_ms_per_frame = 0.0;  // mean wall time of rendering one frame
  double seconds = 0.0;              // wall time of the whole simulation
};

// Simulates the flight and writes the recording to options.out_dir, staged
// in a temporary sibling directory and renamed into place once complete (an
// existing recording there is replaced; any other existing file or
// non-empty directory is refused). The NED origin is the first waypoint on
// the ground (ground_height_m). Throws InputError (exit 3) for unreadable or
// ungeoreferenced imagery and for a waypoint outside the imagery (naming
// it), OptionError for invalid options (Check), OutputError when the recording
// cannot be written.
SimulateSummary SimulateFlight(const SimulateOptions& options);

}  // namespace survey::flight
