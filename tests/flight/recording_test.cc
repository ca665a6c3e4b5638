#include "survey/flight/recording.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "survey/util/error.h"

#include "test_support.h"

namespace survey::flight {
namespace {

namespace fs = std::filesystem;

RecordingMeta SampleMeta() {
  RecordingMeta m;
  m.name = "round trip";
  m.seed = 42;
  m.origin = {-94.5, 37.08, 310.25};
  m.ground_height_m = 310.25;
  m.imu_rate_hz = 100.0;
  m.frame_rate_hz = 5.0;
  m.imu_grade = ImuGrade::Preset("consumer-mems");
  m.accel_scale_factor_ppm = {12.5, -300.0, 7.0};
  m.gyro_scale_factor_ppm = {-1.0, 2.0, 3.0};
  m.initial_state.t_s = 0.0;
  m.initial_state.position_ned_m = {10.5, -3.25, -150.0};
  m.initial_state.velocity_ned_mps = {50.0, 0.5, 0.0};
  m.initial_state.ned_from_body = NedFromBodyRpy(0.01, -0.02, 1.2);
  m.initial_state.position_sigma_m = 15.0;
  m.initial_state.velocity_sigma_mps = 0.5;
  m.initial_state.heading_sigma_deg = 2.0;
  m.initial_state.attitude_sigma_deg = 0.5;
  m.ortho = "/data/ortho.tif";
  return m;
}

// Writes a small recording: 50 IMU/truth rows at 100 Hz, 2 frames.
void WriteSample(const std::string& dir) {
  geo::PinholeCamera camera = geo::PinholeCamera::FromHfov(64, 48, 60.0);
  RecordingWriter writer(dir, SampleMeta(), camera);
  for (int k = 0; k < 50; ++k) {
    TruthSample t;
    t.t_s = k * 0.01;
    t.position_ned_m = {0.5 * k, 0.01 * k, -150.0};
    t.geodetic = {-94.5 + 1e-6 * k, 37.08, 460.25};
    t.velocity_ned_mps = {50.0, 1.0, 0.0};
    t.ned_from_body = NedFromBodyRpy(0.1, 0.0, 0.01 * k);
    writer.AddTruth(t);
    ImuSample s;
    s.t_s = t.t_s;
    s.accel_mps2 = {0.001 * k, -0.002, -9.80665};
    s.gyro_radps = {1e-5, 2e-4 * k, -3e-3};
    s.baro_height_m = 150.0 + 0.01 * k;
    ImuErrors e;
    e.t_s = t.t_s;
    e.accel_bias_mps2 = {0.01, 0.02, 0.03};
    e.gyro_bias_radps = {1e-4, 2e-4, 3e-4};
    e.baro_bias_m = 1.5;
    writer.AddImu(s, e);
  }
  for (int f = 0; f < 2; ++f) {
    cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar(10 * f, 20, 30));
    cv::Mat valid(48, 64, CV_8UC1, cv::Scalar(255));
    valid(cv::Rect(0, 0, 10, 48)).setTo(0);
    writer.AddFrame(0.2 * f, bgr, valid);
  }
  writer.Finish();
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteTextFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::trunc);
  out << text;
}

// The InputError message of reading `dir`, or "" if it reads.
std::string ReadError(const std::string& dir) {
  try {
    ReadRecording(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Recording, RoundTrip) {
  testing::TempDir tmp;
  const std::string dir = tmp.Path("rec");
  WriteSample(dir);
  const Recording r = ReadRecording(dir);
  const RecordingMeta m = SampleMeta();
  EXPECT_EQ(r.meta.name, m.name);
  EXPECT_EQ(r.meta.seed, 42u);
  EXPECT_DOUBLE_EQ(r.meta.origin.lat_deg, m.origin.lat_deg);
  EXPECT_DOUBLE_EQ(r.meta.origin.height_m, m.origin.height_m);
  EXPECT_DOUBLE_EQ(r.meta.imu_grade.gyro_noise_density_radps_per_sqrthz,
                   m.imu_grade.gyro_noise_density_radps_per_sqrthz);
  EXPECT_DOUBLE_EQ(r.meta.imu_grade.baro_bias_sigma_m, m.imu_grade.baro_bias_sigma_m);
  EXPECT_EQ(r.meta.imu_grade.name, "consumer-mems");
  EXPECT_DOUBLE_EQ(r.meta.accel_scale_factor_ppm.y(), -300.0);
  EXPECT_DOUBLE_EQ(r.meta.initial_state.position_ned_m.y(), -3.25);
  EXPECT_NEAR(r.meta.initial_state.ned_from_body.angularDistance(m.initial_state.ned_from_body),
              0.0,
              1e-12);
  EXPECT_DOUBLE_EQ(r.meta.initial_state.heading_sigma_deg, 2.0);
  EXPECT_EQ(r.meta.ortho, m.ortho);
  EXPECT_EQ(r.camera.width_px, 64);
  EXPECT_DOUBLE_EQ(r.camera.fx_px, geo::PinholeCamera::FromHfov(64, 48, 60.0).fx_px);
  ASSERT_EQ(r.truth.size(), 50u);
  ASSERT_EQ(r.imu.size(), 50u);
  ASSERT_EQ(r.imu_errors.size(), 50u);
  EXPECT_NEAR(r.truth[49].t_s, 0.49, 1e-9);
  EXPECT_NEAR(r.truth[49].position_ned_m.x(), 24.5, 1e-6);
  EXPECT_NEAR(r.truth[49].geodetic.lon_deg, -94.5 + 49e-6, 1e-10);
  EXPECT_NEAR(r.truth[49].ned_from_body.angularDistance(NedFromBodyRpy(0.1, 0.0, 0.49)), 0.0, 1e-9);
  EXPECT_NEAR(r.imu[49].gyro_radps.y(), 2e-4 * 49, 1e-12);
  EXPECT_NEAR(r.imu[10].accel_mps2.z(), -9.80665, 1e-9);
  EXPECT_NEAR(r.imu[3].baro_height_m, 150.03, 1e-6);
  EXPECT_NEAR(r.imu_errors[7].gyro_bias_radps.z(), 3e-4, 1e-15);
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.frames[1].file, "frames/000001.png");
  const raster::Image frame = ReadFrame(r, 1);
  EXPECT_EQ(frame.width(), 64);
  EXPECT_EQ(frame.gsd_m, 0.0);
  EXPECT_EQ(frame.colour.at<cv::Vec3b>(5, 20), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(frame.valid.at<uint8_t>(5, 5), 0);
  EXPECT_EQ(frame.valid.at<uint8_t>(5, 20), 255);
}

TEST(Recording, WriterRefusesANonEmptyDirectory) {
  testing::TempDir tmp;
  WriteSample(tmp.Path("rec"));
  EXPECT_THROW(WriteSample(tmp.Path("rec")), OutputError);
}

TEST(Recording, RollPitchYaw) {
  const Eigen::Vector3d rpy = RollPitchYawDeg(NedFromBodyRpy(0.2, -0.1, -0.5));
  EXPECT_NEAR(rpy.x(), 0.2 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(rpy.y(), -0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(rpy.z(), 360.0 - 0.5 * 180 / M_PI, 1e-9);
}

// Each corruption of a good recording, and the message it must give.
struct Corruption {
  const char* file;
  std::string (*edit)(const std::string&);
  const char* expected;  // part of the message
};

std::string ReplaceFirst(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

// The n-th line (0 = header) of a text.
std::string Line(const std::string& s, int n) {
  std::stringstream ss(s);
  std::string line;
  for (int i = 0; i <= n; ++i) std::getline(ss, line);
  return line;
}

TEST(Recording, RejectsCorruptions) {
  const Corruption cases[] = {
      {"flight.json",
       [](const std::string& s) { return ReplaceFirst(s, "\"seed\"", "\"sed\""); },
       "flight.json: field \"seed\": missing"},
      {"flight.json",
       [](const std::string& s) { return ReplaceFirst(s, "{", "{\"wind_mps\": 3,"); },
       "flight.json: field \"wind_mps\": unknown field"},
      {"flight.json",
       [](const std::string& s) {
         return ReplaceFirst(s, "\"imu_rate_hz\": 100", "\"imu_rate_hz\": \"100\"");
       },
       "flight.json: field \"imu_rate_hz\": not a number"},
      {"flight.json",
       [](const std::string& s) {
         return ReplaceFirst(s, "\"position_sigma_m\"", "\"bias\": 0, \"position_sigma_m\"");
       },
       "field \"initial_state.bias\": unknown field"},
      {"flight.json",
       [](const std::string& s) {
         return ReplaceFirst(s, ",\n  \"ortho\": \"/data/ortho.tif\"", "");
       },
       "field \"ortho\": missing"},
      {"flight.json",
       [](const std::string& s) { return ReplaceFirst(s, "\"ortho\"", "ortho"); },
       "not valid JSON"},
      {"camera.json",
       [](const std::string& s) { return ReplaceFirst(s, "\"fx_px\"", "\"fz_px\""); },
       "camera.json: field \"fx_px\": missing"},
      {"imu.csv",
       [](const std::string& s) {
         return ReplaceFirst(s, Line(s, 4) + "\n" + Line(s, 5) + "\n", "");
       },
       "imu.csv:5: field \"t_s\": gap of 0.03"},
      {"imu.csv",
       [](const std::string& s) {
         return ReplaceFirst(
             s, "\n" + Line(s, 4) + "\n", "\n0.020000" + Line(s, 4).substr(8) + "\n");
       },
       "imu.csv:5: field \"t_s\": time not strictly increasing"},
      {"imu.csv",
       [](const std::string& s) { return ReplaceFirst(s, "-9.8066500000e+00", "abc"); },
       "imu.csv:2: field \"az_mps2\": not a finite number"},
      {"imu.csv",
       [](const std::string& s) { return ReplaceFirst(s, "-9.8066500000e+00", "nan"); },
       "imu.csv:2: field \"az_mps2\": not a finite number"},
      {"imu.csv",
       [](const std::string& s) { return ReplaceFirst(s, "gy_radps", "gyy_radps"); },
       "imu.csv:1: header must be"},
      {"truth.csv",
       [](const std::string& s) { return ReplaceFirst(s, ",", ";"); },
       "truth.csv:1: header must be"},
      {"frames.csv",
       [](const std::string& s) { return ReplaceFirst(s, "000001.png", "000009.png"); },
       "frames.csv:3: field \"file\": frame file missing"},
  };
  for (const Corruption& c : cases) {
    testing::TempDir tmp;
    const std::string dir = tmp.Path("rec");
    WriteSample(dir);
    const fs::path path = fs::path(dir) / c.file;
    const std::string before = ReadText(path);
    const std::string after = c.edit(before);
    ASSERT_NE(before, after) << c.expected;
    WriteTextFile(path, after);
    const std::string message = ReadError(dir);
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "expected \"" << c.expected << "\", got \"" << message << "\"";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(Recording, RejectsAMissingFile) {
  for (const char* name : {"flight.json", "camera.json", "truth.csv", "imu.csv", "frames.csv"}) {
    testing::TempDir tmp;
    const std::string dir = tmp.Path("rec");
    WriteSample(dir);
    fs::remove(fs::path(dir) / name);
    const std::string message = ReadError(dir);
    EXPECT_NE(message.find(name), std::string::npos) << name << ": " << message;
  }
  EXPECT_NE(ReadError("/nonexistent/rec").find("not a flight recording"), std::string::npos);
}

}  // namespace
}  // namespace survey::flight
