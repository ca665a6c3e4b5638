#include "survey/flight/plan.h"

#include <cmath>

#include "survey/util/error.h"

#include "json_fields.h"

namespace survey::flight {
namespace {

using internal::JsonFields;

double InRange(JsonFields& f,
               const std::string& key,
               double lo,
               double hi,
               bool open_lo,
               std::optional<double> fallback = std::nullopt) {
  if (fallback && !f.Has(key)) return *fallback;
  const double v = f.Number(key);
  if (!((open_lo ? v > lo : v >= lo) && v <= hi)) {
    f.Fail(key, StrCat("must be in ", open_lo ? "(" : "[", lo, ", ", hi, "], got ", v));
  }
  return v;
}

double NonNegative(JsonFields& f, const std::string& key, double fallback) {
  if (!f.Has(key)) return fallback;
  const double v = f.Number(key);
  if (!(v >= 0.0)) f.Fail(key, StrCat("must be >= 0, got ", v));
  return v;
}

ImuGrade ImuFromJson(JsonFields& f) {
  if (f.IsObject("imu")) {
    JsonFields o = f.Object("imu");
    ImuGrade g = ImuGrade::Preset("perfect");
    g.name = "custom";
    for (const ImuGradeParameter& p : ImuGradeParameters()) {
      g.*p.member = NonNegative(o, p.name, 0.0);
    }
    o.CheckNoUnknownFields();
    return g;
  }
  const std::string name = f.String("imu");
  try {
    return ImuGrade::Preset(name);
  } catch (const OptionError& e) {
    f.Fail("imu", e.what());
  }
}

FlightPlan PlanFromJson(JsonFields& f) {
  FlightPlan p;
  if (auto name = f.OptionalString("name")) p.name = *name;
  if (f.Has("seed")) {
    const int64_t seed = f.Integer("seed");
    if (seed < 0) f.Fail("seed", "must be >= 0");
    p.seed = static_cast<uint64_t>(seed);
  }
  std::vector<JsonFields> waypoints = f.Objects("waypoints");
  if (waypoints.size() < 2) {
    f.Fail("waypoints", StrCat("needs at least 2 waypoints, has ", waypoints.size()));
  }
  for (JsonFields& w : waypoints) {
    Waypoint wp;
    wp.lon_deg = InRange(w, "lon", -180.0, 180.0, false);
    wp.lat_deg = InRange(w, "lat", -85.0, 85.0, false);
    w.CheckNoUnknownFields();
    p.waypoints.push_back(wp);
  }
  p.altitude_agl_m = InRange(f, "altitude_agl_m", 10.0, 5000.0, false);
  p.speed_mps = InRange(f, "speed_mps", 0.0, 300.0, true);
  p.max_bank_deg = InRange(f, "max_bank_deg", 0.0, 60.0, true);
  p.roll_rate_deg_s = InRange(f, "roll_rate_deg_s", 0.0, 90.0, true, 20.0);
  p.initial_position_sigma_m = NonNegative(f, "initial_position_sigma_m", 15.0);
  p.initial_heading_sigma_deg = NonNegative(f, "initial_heading_sigma_deg", 2.0);
  p.initial_velocity_sigma_mps = NonNegative(f, "initial_velocity_sigma_mps", 0.5);
  p.initial_attitude_sigma_deg = NonNegative(f, "initial_attitude_sigma_deg", 0.5);
  if (f.Has("camera")) {
    JsonFields c = f.Object("camera");
    p.camera = internal::CameraFromJson(c);
  }
  if (f.Has("imu")) p.imu = ImuFromJson(f);
  p.imu_rate_hz = InRange(f, "imu_rate_hz", 50.0, 2000.0, false, 100.0);
  p.frame_rate_hz = InRange(f, "frame_rate_hz", 0.0, 30.0, true, 5.0);
  const double ratio = p.imu_rate_hz / p.frame_rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    f.Fail(f.Has("frame_rate_hz") ? "frame_rate_hz" : "imu_rate_hz",
           StrCat("imu_rate_hz / frame_rate_hz must be an integer (frames are taken at IMU "
                  "samples), got ",
                  p.imu_rate_hz,
                  " / ",
                  p.frame_rate_hz));
  }
  p.effects.blur_px = InRange(f, "blur_px", 0.0, 10.0, false, 0.0);
  p.effects.noise_sigma = InRange(f, "noise_sigma", 0.0, 50.0, false, 0.0);
  p.effects.brightness_gain = InRange(f, "brightness_gain", 0.0, 4.0, true, 1.0);
  p.effects.brightness_offset = InRange(f, "brightness_offset", -128.0, 128.0, false, 0.0);
  f.CheckNoUnknownFields();
  return p;
}

}  // namespace

FlightPlan ParseFlightPlan(const std::string& text, const std::string& file) {
  JsonFields f = JsonFields::Parse(text, file);
  return PlanFromJson(f);
}

FlightPlan ReadFlightPlan(const std::string& path) {
  JsonFields f = JsonFields::Load(path);
  return PlanFromJson(f);
}

geo::PinholeCamera ParseCamera(const std::string& text, const std::string& file) {
  JsonFields f = JsonFields::Parse(text, file);
  return internal::CameraFromJson(f);
}

}  // namespace survey::flight
