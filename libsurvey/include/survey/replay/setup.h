// A flight recording (flight/recording.h) made ready for the navigator
// (nav/navigator.h): the store the matcher reads, the checks that the flight
// lies over it, and the filter's options, initial state and covariance from
// the recording's sensor description. `survey navigate` and `survey fly` use
// it; onboard software builds the same from its own sensors' data sheets.
#pragma once

#include <string>

#include "survey/flight/plan.h"
#include "survey/flight/recording.h"
#include "survey/nav/filter.h"
#include "survey/nav/navigator.h"
#include "survey/store/query.h"
#include "survey/store/store.h"

namespace survey::replay {

// What a user tunes: the navigator's options (the matcher's gates, the
// extraction, relative updates, spline fixes, the fix correlation, ...) and
// how many frames. SetUpNavigator replaces what the recording describes.
struct ReplayOptions {
  nav::NavigatorOptions navigator;
  int max_frames = 0;  // frames navigated, 0 = all

  // The matcher's options and max_frames >= 0; the rest is checked with the
  // navigator's (nav::NavigatorOptions::Check). Throws OptionError.
  void Check() const;
};

// The store the matcher reads. A ship file (FILE.manifest.json beside it) is
// opened through the aircraft's open path, store::OpenShipFile: its manifest,
// hash and versions are checked and its intersections indexed in memory, so a
// modified or truncated ship file is refused (InputError) before the flight.
// Any other store is opened read-only, or immutable with `immutable`.
store::Store OpenMatcherStore(const std::string& path, bool immutable);

// The store's extent; InputError naming `store_name` when it holds no features.
store::LonLatBox ExtentOf(const store::Store& store, const std::string& store_name);

// How far outside a store's extent a flight may start or a waypoint lie,
// degrees (about 200 m).
inline constexpr double kExtentMarginDeg = 0.002;

// True when (lon, lat) is within kExtentMarginDeg of `extent`.
bool NearExtent(const store::LonLatBox& extent, double lon_deg, double lat_deg);

// InputError naming `recording_name` and `store_name` unless the recording's
// initial state is near `extent`; InputError when it has fewer than two IMU
// samples.
void CheckRecordingOverStore(const flight::Recording& recording,
                             const store::LonLatBox& extent,
                             const std::string& recording_name,
                             const std::string& store_name);

// InputError naming `plan_name`, the waypoint and `store_name` for the first
// waypoint of `plan` not near `extent`.
void CheckPlanOverStore(const flight::FlightPlan& plan,
                        const store::LonLatBox& extent,
                        const std::string& plan_name,
                        const std::string& store_name);

// The recording's camera replaced by the camera JSON at `path` (flight's
// format); InputError naming `path` when its size is not the frames'.
void ReplaceCamera(flight::Recording* recording, const std::string& path);

// The navigator's options, start and start covariance for a recording.
struct NavigatorSetup {
  nav::NavigatorOptions options;
  nav::NominalState initial;
  nav::Matrix15d initial_covariance = nav::Matrix15d::Identity();
};

// options.navigator with, from the recording's sensor description (its IMU
// grade is the sensor's data sheet; the drawn errors in imu_errors.csv are
// not read):
//  - the IMU noise and bias random walks of the grade, floored at 1e-4 m/s^2
//    and 1e-5 rad/s per sqrt(Hz), 1e-5 m/s^3 and 1e-7 rad/s^2 per sqrt(Hz)
//    (the floors keep the covariance positive for the "perfect" grade;
//    scale-factor errors are not in the state and are covered by them);
//  - an IMU gap of 2.5 periods tolerated; the barometer fused every second
//    with the 1-sigma of its noise and offset together, at least 0.5 m;
//  - the start and its 1-sigmas of the initial state (at least 0.5 m,
//    0.05 m/s, 0.1 deg; height the barometer's, at least 2 m; biases the
//    grade's, at least 1e-3 m/s^2 and 1e-5 rad/s);
//  - the matcher's distance gate raised to the initial k-sigma radius
//    (search_sigma times the position sigma times sqrt 2): the paper's 8 m
//    assumes a small prediction error, a start after a GNSS loss has not.
NavigatorSetup SetUpNavigator(const flight::RecordingMeta& meta, const ReplayOptions& options);

}  // namespace survey::replay
