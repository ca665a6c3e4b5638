// Flight plans and camera files (JSON), as `survey flight-sim` and `survey
// fly` read them. The README's "Flight plans and cameras" section documents
// both with examples.
//
// Plan: an object with
//   "waypoints"        array of at least 2 {"lon", "lat"} (WGS84 degrees)
//   "altitude_agl_m"   height above the (flat) ground, [10, 5000]
//   "speed_mps"        ground speed, (0, 300]
//   "max_bank_deg"     largest bank in the coordinated turns, (0, 60]
// and optionally
//   "name" (string, default "flight"), "seed" (integer >= 0, default 1; the
//   command line's --seed overrides it),
//   "initial_position_sigma_m" (default 15), "initial_heading_sigma_deg"
//   (default 2), "initial_velocity_sigma_mps" (default 0.5),
//   "initial_attitude_sigma_deg" (roll and pitch, default 0.5): the filter
//   starts from the truth perturbed by them (after a GNSS loss), all >= 0,
//   "camera" (a camera object as below; a --camera file overrides it),
//   "imu" (a preset name "consumer-mems" | "tactical" | "perfect", or an
//   object of ImuGrade parameters, imu.h, each optional over the zero
//   default, default "consumer-mems"),
//   "imu_rate_hz" (default 100, [50, 2000]), "frame_rate_hz" (default 5,
//   (0, 30], and imu_rate_hz / frame_rate_hz must be an integer: frames are
//   taken at IMU samples),
//   "roll_rate_deg_s" (default 20, (0, 90]),
//   "blur_px" (Gaussian sigma of the frame blur, [0, 10], default 0),
//   "noise_sigma" (white pixel noise, grey levels, [0, 50], default 0),
//   "brightness_gain" ((0, 4], default 1), "brightness_offset" ([-128, 128],
//   default 0): the frames' pixel = gain * imagery + offset.
// Camera: an object with "width_px", "height_px" (integers, [16, 16384]) and
// either "fx_px", "fy_px", "cx_px", "cy_px" (OpenCV pinhole: (0, 0) the
// centre of the top-left pixel) or "hfov_deg" ((0, 170): square pixels,
// centred principal point); optional "mount": "nadir" (the only one).
// Unknown or missing fields, wrong types, non-finite or out-of-range values
// are InputError (exit code 3) of one line naming the file and the field.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "survey/flight/imu.h"
#include "survey/geo/camera.h"

namespace survey::flight {

struct Waypoint {
  double lon_deg = 0.0;
  double lat_deg = 0.0;
};

// Optional changes to the rendered frames (render.h).
struct FrameEffects {
  double blur_px = 0.0;
  double noise_sigma = 0.0;
  double brightness_gain = 1.0;
  double brightness_offset = 0.0;
};

struct FlightPlan {
  std::string name = "flight";
  uint64_t seed = 1;
  std::vector<Waypoint> waypoints;
  double altitude_agl_m = 0.0;
  double speed_mps = 0.0;
  double max_bank_deg = 0.0;
  double roll_rate_deg_s = 20.0;
  double initial_position_sigma_m = 15.0;
  double initial_heading_sigma_deg = 2.0;
  double initial_velocity_sigma_mps = 0.5;
  double initial_attitude_sigma_deg = 0.5;
  std::optional<geo::PinholeCamera> camera;
  ImuGrade imu = ImuGrade::Preset("consumer-mems");
  double imu_rate_hz = 100.0;
  double frame_rate_hz = 5.0;
  FrameEffects effects;
};

// Parses a plan from `text`; `file` names it in messages. Throws InputError.
FlightPlan ParseFlightPlan(const std::string& text, const std::string& file);
// Reads a plan file. Throws InputError (also when it cannot be read).
FlightPlan ReadFlightPlan(const std::string& path);
// Parses a camera object from `text`. Throws InputError.
geo::PinholeCamera ParseCamera(const std::string& text, const std::string& file);

}  // namespace survey::flight
