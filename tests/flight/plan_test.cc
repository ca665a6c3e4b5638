#include "survey/flight/plan.h"

#include <gtest/gtest.h>

#include <string>

#include "survey/util/error.h"

namespace survey::flight {
namespace {

const char* kPlan = R"({
  "name": "lawnmower",
  "seed": 9,
  "waypoints": [{"lon": -94.55, "lat": 37.08}, {"lon": -94.53, "lat": 37.08}],
  "altitude_agl_m": 150,
  "speed_mps": 50,
  "max_bank_deg": 30,
  "initial_position_sigma_m": 20,
  "camera": {"width_px": 1024, "height_px": 768, "hfov_deg": 60},
  "imu": "tactical",
  "frame_rate_hz": 10,
  "blur_px": 0.7
})";

std::string Replace(const std::string& s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p == std::string::npos) return s;
  return s.substr(0, p) + to + s.substr(p + from.size());
}

std::string PlanError(const std::string& text) {
  try {
    ParseFlightPlan(text, "plan.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Plan, ParsesAndDefaults) {
  const FlightPlan p = ParseFlightPlan(kPlan, "plan.json");
  EXPECT_EQ(p.name, "lawnmower");
  EXPECT_EQ(p.seed, 9u);
  ASSERT_EQ(p.waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(p.waypoints[1].lon_deg, -94.53);
  EXPECT_DOUBLE_EQ(p.altitude_agl_m, 150.0);
  EXPECT_DOUBLE_EQ(p.initial_position_sigma_m, 20.0);
  EXPECT_DOUBLE_EQ(p.initial_heading_sigma_deg, 2.0);  // default
  ASSERT_TRUE(p.camera.has_value());
  EXPECT_EQ(p.camera->width_px, 1024);
  EXPECT_NEAR(p.camera->HfovDeg(), 60.0, 1e-9);
  EXPECT_EQ(p.imu.name, "tactical");
  EXPECT_DOUBLE_EQ(p.frame_rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(p.imu_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(p.effects.blur_px, 0.7);
  EXPECT_DOUBLE_EQ(p.effects.brightness_gain, 1.0);

  const FlightPlan minimal = ParseFlightPlan(
      R"({"waypoints": [{"lon": 1, "lat": 2}, {"lon": 1.01, "lat": 2}], "altitude_agl_m": 100,
          "speed_mps": 30, "max_bank_deg": 20})",
      "p");
  EXPECT_EQ(minimal.imu.name, "consumer-mems");
  EXPECT_FALSE(minimal.camera.has_value());
  EXPECT_DOUBLE_EQ(minimal.initial_position_sigma_m, 15.0);
  EXPECT_DOUBLE_EQ(minimal.frame_rate_hz, 5.0);

  const FlightPlan custom = ParseFlightPlan(
      Replace(kPlan, "\"tactical\"", R"({"gyro_bias_sigma_radps": 1e-3, "baro_noise_sigma_m": 2})"),
      "p");
  EXPECT_EQ(custom.imu.name, "custom");
  EXPECT_DOUBLE_EQ(custom.imu.gyro_bias_sigma_radps, 1e-3);
  EXPECT_DOUBLE_EQ(custom.imu.accel_noise_density_mps2_per_sqrthz, 0.0);
}

TEST(Plan, RejectsBadFieldsWithOneLineNamingTheField) {
  const std::pair<std::string, std::string> cases[] = {
      {Replace(kPlan, "\"name\"", "\"nmae\""), "plan.json: field \"nmae\": unknown field"},
      {Replace(kPlan, "\"speed_mps\": 50,", ""), "field \"speed_mps\": missing"},
      {Replace(kPlan, "\"speed_mps\": 50", "\"speed_mps\": \"fast\""),
       "field \"speed_mps\": not a number"},
      {Replace(kPlan, "\"speed_mps\": 50", "\"speed_mps\": -5"),
       "field \"speed_mps\": must be in (0, 300]"},
      {Replace(kPlan, "\"speed_mps\": 50", "\"speed_mps\": 1e999"), "field \"speed_mps\""},
      {Replace(kPlan, "\"max_bank_deg\": 30", "\"max_bank_deg\": 0"),
       "field \"max_bank_deg\": must be in (0, 60]"},
      {Replace(kPlan, "\"max_bank_deg\": 30", "\"max_bank_deg\": 61"),
       "field \"max_bank_deg\": must be in (0, 60]"},
      {Replace(kPlan, ", {\"lon\": -94.53, \"lat\": 37.08}", ""),
       "field \"waypoints\": needs at least 2 waypoints"},
      {Replace(kPlan, "\"lon\": -94.53", "\"lon\": null"),
       "field \"waypoints[1].lon\": not a number"},
      {Replace(kPlan, "\"lon\": -94.53", "\"long\": -94.53"),
       "field \"waypoints[1].lon\": missing"},
      {Replace(kPlan, "\"lat\": 37.08}]", "\"lat\": 37.08, \"alt\": 3}]"),
       "field \"waypoints[1].alt\": unknown field"},
      {Replace(kPlan, "\"seed\": 9", "\"seed\": 9.5"), "field \"seed\": not an integer"},
      {Replace(kPlan, "\"hfov_deg\": 60", "\"hfov_deg\": 175"),
       "field \"camera.hfov_deg\": must be in (0, 170)"},
      {Replace(kPlan,
               "\"hfov_deg\": 60",
               "\"fx_px\": 500, \"fy_px\": 500, \"cx_px\": 2000, \"cy_px\": 300"),
       "principal point"},
      {Replace(kPlan, "\"hfov_deg\": 60", "\"fx_px\": 500, \"fy_px\": 500, \"cx_px\": 500"),
       "field \"camera.cy_px\": missing"},
      {Replace(kPlan, "\"hfov_deg\": 60", "\"hfov_deg\": 60, \"fx_px\": 500"),
       "give either hfov_deg or fx_px"},
      {Replace(kPlan, "\"width_px\": 1024", "\"width_px\": 8"), "field \"camera.width_px\""},
      {Replace(kPlan, "\"height_px\": 768,", "\"height_px\": 768, \"mount\": \"forward\","),
       "field \"camera.mount\": must be \"nadir\""},
      {Replace(kPlan, "\"tactical\"", "\"navigation\""), "field \"imu\": unknown IMU preset"},
      {Replace(kPlan, "\"tactical\"", R"({"gyro_bias": 1})"), "field \"imu.gyro_bias\": unknown"},
      {Replace(kPlan, "\"frame_rate_hz\": 10", "\"frame_rate_hz\": 7"),
       "field \"frame_rate_hz\": imu_rate_hz / frame_rate_hz must be an integer"},
      {Replace(kPlan, "\"blur_px\": 0.7", "\"blur_px\": -1"), "field \"blur_px\""},
      {Replace(kPlan, "\"initial_position_sigma_m\": 20", "\"initial_position_sigma_m\": -1"),
       "field \"initial_position_sigma_m\": must be >= 0"},
      {Replace(kPlan, "\"name\": \"lawnmower\",", "\"name\": \"lawnmower\""), "not valid JSON"},
      {"[1, 2]", "not a JSON object"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string message = PlanError(text);
    EXPECT_NE(message.find(expected), std::string::npos)
        << "expected \"" << expected << "\", got \"" << message << "\"";
    EXPECT_EQ(message.rfind("plan.json: ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(Plan, CameraFiles) {
  const geo::PinholeCamera c = ParseCamera(
      R"({"width_px": 640, "height_px": 480, "fx_px": 520.5, "fy_px": 521, "cx_px": 319.5,
          "cy_px": 240.25, "mount": "nadir"})",
      "cam.json");
  EXPECT_DOUBLE_EQ(c.fx_px, 520.5);
  EXPECT_DOUBLE_EQ(c.cy_px, 240.25);
  EXPECT_THROW(ParseCamera(R"({"width_px": 640, "height_px": 480, "fx_px": -1, "fy_px": 500,
                                "cx_px": 320, "cy_px": 240})",
                           "cam.json"),
               InputError);
  EXPECT_THROW(ParseCamera(R"({"width_px": 640, "height_px": 480})", "cam.json"), InputError);
  EXPECT_THROW(ParseCamera(R"({"width_px": 640.5, "height_px": 480, "hfov_deg": 60})", "cam.json"),
               InputError);
}

}  // namespace
}  // namespace survey::flight
