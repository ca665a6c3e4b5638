#include "survey/flight/recording.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "survey/util/angles.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "json_fields.h"

namespace survey::flight {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / kPi;

constexpr const char* kTruthHeader =
    "t_s,north_m,east_m,down_m,lat_deg,lon_deg,height_m,vn_mps,ve_mps,vd_mps,qw,qx,qy,qz,"
    "roll_deg,pitch_deg,yaw_deg";
constexpr const char* kImuHeader =
    "t_s,ax_mps2,ay_mps2,az_mps2,gx_radps,gy_radps,gz_radps,baro_height_m";
constexpr const char* kImuErrorsHeader =
    "t_s,bax_mps2,bay_mps2,baz_mps2,bgx_radps,bgy_radps,bgz_radps,baro_bias_m";
constexpr const char* kFramesHeader = "index,t_s,file";

void WriteVector(JsonWriter& w, const Eigen::Vector3d& v) {
  w.DoubleArray({v.x(), v.y(), v.z()}, 17);
}

std::string MetaJson(const RecordingMeta& m) {
  JsonWriter w(2);
  w.BeginObject();
  w.Key("format").String(kRecordingFormat);
  w.Key("format_version").Int(kRecordingFormatVersion);
  w.Key("name").String(m.name);
  w.Key("seed").Int(static_cast<int64_t>(m.seed));
  w.Key("origin").BeginObject();
  w.Key("lon_deg").Double(m.origin.lon_deg, 17);
  w.Key("lat_deg").Double(m.origin.lat_deg, 17);
  w.Key("height_m").Double(m.origin.height_m, 17);
  w.EndObject();
  w.Key("ground_height_m").Double(m.ground_height_m, 17);
  w.Key("gravity_mps2").Double(m.gravity_mps2, 17);
  w.Key("imu_rate_hz").Double(m.imu_rate_hz, 17);
  w.Key("frame_rate_hz").Double(m.frame_rate_hz, 17);
  w.Key("imu_grade").BeginObject();
  w.Key("name").String(m.imu_grade.name);
  for (const auto& p : ImuGradeParameters()) w.Key(p.name).Double(m.imu_grade.*p.member, 17);
  w.EndObject();
  w.Key("imu_scale_factors").BeginObject();
  w.Key("accel_ppm");
  WriteVector(w, m.accel_scale_factor_ppm);
  w.Key("gyro_ppm");
  WriteVector(w, m.gyro_scale_factor_ppm);
  w.EndObject();
  const InitialState& s = m.initial_state;
  w.Key("initial_state").BeginObject();
  w.Key("t_s").Double(s.t_s, 17);
  w.Key("position_ned_m");
  WriteVector(w, s.position_ned_m);
  w.Key("velocity_ned_mps");
  WriteVector(w, s.velocity_ned_mps);
  w.Key("attitude_wxyz")
      .DoubleArray(
          {s.ned_from_body.w(), s.ned_from_body.x(), s.ned_from_body.y(), s.ned_from_body.z()}, 17);
  w.Key("position_sigma_m").Double(s.position_sigma_m, 17);
  w.Key("velocity_sigma_mps").Double(s.velocity_sigma_mps, 17);
  w.Key("heading_sigma_deg").Double(s.heading_sigma_deg, 17);
  w.Key("attitude_sigma_deg").Double(s.attitude_sigma_deg, 17);
  w.EndObject();
  w.Key("ortho").String(m.ortho);
  w.EndObject();
  return w.str() + "\n";
}

// A CSV output through stdio with a large buffer, written to its hidden
// temporary (util/atomic_file.h) and renamed into place by Close(): a
// recording that fails half way leaves no truncated CSV under its name.
class CsvOut {
 public:
  void Open(const fs::path& path, const char* header) {
    file_ = std::make_unique<AtomicFile>(path.string());
    out_ = std::fopen(file_->temp_path().c_str(), "wb");
    if (!out_) {
      throw OutputError(StrCat(file_->path(), ": cannot write: ", std::strerror(errno)));
    }
    std::setvbuf(out_, nullptr, _IOFBF, 1 << 20);
    std::fprintf(out_, "%s\n", header);
  }
  FILE* get() {
    SURVEY_CHECK(out_ != nullptr) << "recording already finished";
    return out_;
  }
  void Close() {
    if (!out_) return;
    const bool failed = std::ferror(out_) != 0;
    const bool close_failed = std::fclose(out_) != 0;
    out_ = nullptr;
    if (failed || close_failed) throw OutputError(StrCat(file_->path(), ": cannot write"));
    file_->Commit();
  }
  ~CsvOut() {
    if (out_) std::fclose(out_);
  }

 private:
  std::unique_ptr<AtomicFile> file_;  // removes the temporary unless committed
  FILE* out_ = nullptr;
};

}  // namespace

Eigen::Vector3d RollPitchYawDeg(const Eigen::Quaterniond& ned_from_body) {
  const Eigen::Matrix3d r = ned_from_body.normalized().toRotationMatrix();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  double yaw = std::atan2(r(1, 0), r(0, 0)) * kDeg;
  if (yaw < 0.0) yaw += 360.0;
  if (yaw >= 360.0) yaw -= 360.0;
  return {roll * kDeg, pitch * kDeg, yaw};
}

Eigen::Quaterniond NedFromBodyRpy(double roll_rad, double pitch_rad, double yaw_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()));
}

struct RecordingWriter::Impl {
  fs::path dir;
  geo::PinholeCamera camera;
  CsvOut truth, imu, imu_errors, frames;
  int next_frame = 0;
};

RecordingWriter::RecordingWriter(const std::string& dir,
                                 const RecordingMeta& meta,
                                 const geo::PinholeCamera& camera)
    : impl_(std::make_unique<Impl>()) {
  impl_->dir = dir;
  impl_->camera = camera;
  std::error_code ec;
  if (fs::exists(impl_->dir, ec) && !fs::is_empty(impl_->dir, ec)) {
    throw OutputError(StrCat(dir, ": exists and is not empty"));
  }
  fs::create_directories(impl_->dir / "frames", ec);
  if (ec) throw OutputError(StrCat(dir, ": cannot create: ", ec.message()));
  WriteTextAtomically((impl_->dir / "flight.json").string(), MetaJson(meta));
  WriteTextAtomically((impl_->dir / "camera.json").string(), CameraJson(camera));
  impl_->truth.Open(impl_->dir / "truth.csv", kTruthHeader);
  impl_->imu.Open(impl_->dir / "imu.csv", kImuHeader);
  impl_->imu_errors.Open(impl_->dir / "imu_errors.csv", kImuErrorsHeader);
  impl_->frames.Open(impl_->dir / "frames.csv", kFramesHeader);
}

RecordingWriter::~RecordingWriter() = default;

void RecordingWriter::AddTruth(const TruthSample& s) {
  const Eigen::Quaterniond q = s.ned_from_body.normalized();
  const Eigen::Vector3d rpy = RollPitchYawDeg(q);
  std::fprintf(impl_->truth.get(),
               "%.6f,%.6f,%.6f,%.6f,%.11f,%.11f,%.6f,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f,"
               "%.6f,%.6f,%.6f\n",
               s.t_s,
               s.position_ned_m.x(),
               s.position_ned_m.y(),
               s.position_ned_m.z(),
               s.geodetic.lat_deg,
               s.geodetic.lon_deg,
               s.geodetic.height_m,
               s.velocity_ned_mps.x(),
               s.velocity_ned_mps.y(),
               s.velocity_ned_mps.z(),
               q.w(),
               q.x(),
               q.y(),
               q.z(),
               rpy.x(),
               rpy.y(),
               rpy.z());
}

void RecordingWriter::AddImu(const ImuSample& s, const ImuErrors& e) {
  std::fprintf(impl_->imu.get(),
               "%.6f,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%.6f\n",
               s.t_s,
               s.accel_mps2.x(),
               s.accel_mps2.y(),
               s.accel_mps2.z(),
               s.gyro_radps.x(),
               s.gyro_radps.y(),
               s.gyro_radps.z(),
               s.baro_height_m);
  std::fprintf(impl_->imu_errors.get(),
               "%.6f,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%.6f\n",
               e.t_s,
               e.accel_bias_mps2.x(),
               e.accel_bias_mps2.y(),
               e.accel_bias_mps2.z(),
               e.gyro_bias_radps.x(),
               e.gyro_bias_radps.y(),
               e.gyro_bias_radps.z(),
               e.baro_bias_m);
}

void RecordingWriter::AddFrame(double t_s, const cv::Mat& bgr, const cv::Mat& valid) {
  const geo::PinholeCamera& c = impl_->camera;
  SURVEY_CHECK(bgr.type() == CV_8UC3 && bgr.cols == c.width_px && bgr.rows == c.height_px);
  SURVEY_CHECK(valid.type() == CV_8UC1 && valid.size() == bgr.size());
  cv::Mat bgra;
  const cv::Mat planes[] = {bgr, valid};
  const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
  bgra.create(bgr.size(), CV_8UC4);
  cv::mixChannels(planes, 2, &bgra, 1, from_to, 4);
  char name[32];
  std::snprintf(name, sizeof(name), "frames/%06d.png", impl_->next_frame);
  const fs::path path = impl_->dir / name;
  // Level 1: a fifth of the default's time for 10-20% more bytes.
  WriteFileAtomically(path.string(), [&](const std::string& temp_path) {
    bool ok = false;
    try {
      ok = cv::imwrite(temp_path, bgra, {cv::IMWRITE_PNG_COMPRESSION, 1});
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw OutputError(StrCat(path.string(), ": cannot write"));
  });
  std::fprintf(impl_->frames.get(), "%d,%.6f,%s\n", impl_->next_frame, t_s, name);
  ++impl_->next_frame;
}

void RecordingWriter::Finish() {
  impl_->truth.Close();
  impl_->imu.Close();
  impl_->imu_errors.Close();
  impl_->frames.Close();
}

// ---------------------------------------------------------------------------
// Reading.

namespace {

// Reads a CSV with a fixed header, line by line, with messages naming the
// file, the line and the column.
class CsvIn {
 public:
  CsvIn(const fs::path& path, const char* header) : path_(path.string()), in_(path_) {
    if (!in_) throw InputError(StrCat(path_, ": cannot read (missing?)"));
    std::string line;
    if (!std::getline(in_, line)) throw InputError(StrCat(path_, ": empty, no header line"));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line != header) {
      throw InputError(StrCat(path_, ":1: header must be \"", header, "\", got \"", line, "\""));
    }
    std::string h = header;
    std::stringstream ss(h);
    for (std::string name; std::getline(ss, name, ',');) columns_.push_back(name);
  }
  // Reads the next non-empty row into fields; false at the end.
  bool Next() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      fields_.clear();
      size_t start = 0;
      while (true) {
        const size_t comma = line.find(',', start);
        fields_.push_back(line.substr(start, comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      if (fields_.size() != columns_.size()) {
        Fail(StrCat("has ", fields_.size(), " fields, the header ", columns_.size()));
      }
      return true;
    }
    if (in_.bad()) throw InputError(StrCat(path_, ": read error"));
    return false;
  }
  double Number(size_t column) const {
    const std::string& s = fields_[column];
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
      FailField(column, StrCat("not a finite number: \"", s, "\""));
    }
    return v;
  }
  int Integer(size_t column) const {
    const std::string& s = fields_[column];
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < 0 || v > 1 << 30) {
      FailField(column, StrCat("not a non-negative integer: \"", s, "\""));
    }
    return static_cast<int>(v);
  }
  const std::string& Text(size_t column) const { return fields_[column]; }
  [[noreturn]] void Fail(const std::string& reason) const {
    throw InputError(StrCat(path_, ":", line_, ": ", reason));
  }
  [[noreturn]] void FailField(size_t column, const std::string& reason) const {
    throw InputError(StrCat(path_, ":", line_, ": field \"", columns_[column], "\": ", reason));
  }
  // Checks t strictly after `previous` (and within max_gap_s unless 0).
  void CheckTime(double t, double previous, bool first, double max_gap_s) const {
    if (first) return;
    if (!(t > previous)) {
      FailField(0, StrCat("time not strictly increasing (", t, " after ", previous, ")"));
    }
    if (max_gap_s > 0.0 && t - previous > max_gap_s) {
      FailField(0,
                StrCat("gap of ",
                       t - previous,
                       " s after ",
                       previous,
                       " s (more than ",
                       max_gap_s,
                       " s, 2.5 IMU periods)"));
    }
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> columns_;
  std::vector<std::string> fields_;
  int line_ = 1;  // lines read so far (the header is line 1)
};

Eigen::Vector3d Vector(internal::JsonFields& f, const std::string& key) {
  const std::vector<double> v = f.Numbers(key, 3);
  return {v[0], v[1], v[2]};
}

double NonNegative(internal::JsonFields& f, const std::string& key) {
  const double v = f.Number(key);
  if (!(v >= 0.0)) f.Fail(key, StrCat("must be >= 0, got ", v));
  return v;
}

double Positive(internal::JsonFields& f, const std::string& key) {
  const double v = f.Number(key);
  if (!(v > 0.0)) f.Fail(key, StrCat("must be > 0, got ", v));
  return v;
}

RecordingMeta ReadMeta(const fs::path& path) {
  internal::JsonFields f = internal::JsonFields::Load(path.string());
  RecordingMeta m;
  if (const std::string format = f.String("format"); format != kRecordingFormat) {
    f.Fail("format", StrCat("must be \"", kRecordingFormat, "\", got \"", format, "\""));
  }
  if (const int64_t version = f.Integer("format_version"); version != kRecordingFormatVersion) {
    throw IncompatibleError(StrCat(path.string(),
                                   ": format_version ",
                                   version,
                                   " is not supported (this survey reads ",
                                   kRecordingFormatVersion,
                                   ")"));
  }
  m.name = f.String("name");
  const int64_t seed = f.Integer("seed");
  if (seed < 0) f.Fail("seed", "must be >= 0");
  m.seed = static_cast<uint64_t>(seed);
  {
    internal::JsonFields o = f.Object("origin");
    m.origin.lon_deg = o.Number("lon_deg");
    m.origin.lat_deg = o.Number("lat_deg");
    m.origin.height_m = o.Number("height_m");
    if (std::abs(m.origin.lat_deg) > 89.0) o.Fail("lat_deg", "must be in [-89, 89]");
    if (std::abs(m.origin.lon_deg) > 180.0) o.Fail("lon_deg", "must be in [-180, 180]");
    o.CheckNoUnknownFields();
  }
  m.ground_height_m = f.Number("ground_height_m");
  m.gravity_mps2 = Positive(f, "gravity_mps2");
  m.imu_rate_hz = Positive(f, "imu_rate_hz");
  m.frame_rate_hz = Positive(f, "frame_rate_hz");
  {
    internal::JsonFields g = f.Object("imu_grade");
    m.imu_grade.name = g.String("name");
    for (const auto& p : ImuGradeParameters()) m.imu_grade.*p.member = NonNegative(g, p.name);
    g.CheckNoUnknownFields();
  }
  {
    internal::JsonFields s = f.Object("imu_scale_factors");
    m.accel_scale_factor_ppm = Vector(s, "accel_ppm");
    m.gyro_scale_factor_ppm = Vector(s, "gyro_ppm");
    s.CheckNoUnknownFields();
  }
  {
    internal::JsonFields s = f.Object("initial_state");
    InitialState& i = m.initial_state;
    i.t_s = s.Number("t_s");
    i.position_ned_m = Vector(s, "position_ned_m");
    i.velocity_ned_mps = Vector(s, "velocity_ned_mps");
    const std::vector<double> q = s.Numbers("attitude_wxyz", 4);
    i.ned_from_body = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    const double norm = i.ned_from_body.norm();
    if (!(std::abs(norm - 1.0) < 1e-6)) {
      s.Fail("attitude_wxyz", StrCat("not a unit quaternion (norm ", norm, ")"));
    }
    i.ned_from_body.normalize();
    i.position_sigma_m = NonNegative(s, "position_sigma_m");
    i.velocity_sigma_mps = NonNegative(s, "velocity_sigma_mps");
    i.heading_sigma_deg = NonNegative(s, "heading_sigma_deg");
    i.attitude_sigma_deg = NonNegative(s, "attitude_sigma_deg");
    s.CheckNoUnknownFields();
  }
  m.ortho = f.String("ortho");
  f.CheckNoUnknownFields();
  return m;
}

}  // namespace

Recording ReadRecording(const std::string& dir_name) {
  const fs::path dir(dir_name);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(StrCat(dir_name, ": not a flight recording directory (missing)"));
  }
  Recording r;
  r.dir = dir_name;
  r.meta = ReadMeta(dir / "flight.json");
  r.camera = ReadCameraJson((dir / "camera.json").string());

  {
    CsvIn csv(dir / "truth.csv", kTruthHeader);
    while (csv.Next()) {
      TruthSample s;
      s.t_s = csv.Number(0);
      s.position_ned_m = {csv.Number(1), csv.Number(2), csv.Number(3)};
      s.geodetic.lat_deg = csv.Number(4);
      s.geodetic.lon_deg = csv.Number(5);
      s.geodetic.height_m = csv.Number(6);
      s.velocity_ned_mps = {csv.Number(7), csv.Number(8), csv.Number(9)};
      s.ned_from_body =
          Eigen::Quaterniond(csv.Number(10), csv.Number(11), csv.Number(12), csv.Number(13));
      const double norm = s.ned_from_body.norm();
      if (!(std::abs(norm - 1.0) < 1e-6)) csv.FailField(10, "not a unit quaternion");
      s.ned_from_body.normalize();
      for (size_t c = 14; c < 17; ++c) csv.Number(c);  // derived, but must be numbers
      csv.CheckTime(s.t_s, r.truth.empty() ? 0.0 : r.truth.back().t_s, r.truth.empty(), 0.0);
      r.truth.push_back(s);
    }
  }
  const double max_gap_s = 2.5 / r.meta.imu_rate_hz;
  {
    CsvIn csv(dir / "imu.csv", kImuHeader);
    while (csv.Next()) {
      ImuSample s;
      s.t_s = csv.Number(0);
      s.accel_mps2 = {csv.Number(1), csv.Number(2), csv.Number(3)};
      s.gyro_radps = {csv.Number(4), csv.Number(5), csv.Number(6)};
      s.baro_height_m = csv.Number(7);
      csv.CheckTime(s.t_s, r.imu.empty() ? 0.0 : r.imu.back().t_s, r.imu.empty(), max_gap_s);
      r.imu.push_back(s);
    }
    if (r.imu.size() < 2) csv.Fail("fewer than 2 IMU samples");
  }
  {
    CsvIn csv(dir / "imu_errors.csv", kImuErrorsHeader);
    while (csv.Next()) {
      ImuErrors e;
      e.t_s = csv.Number(0);
      e.accel_bias_mps2 = {csv.Number(1), csv.Number(2), csv.Number(3)};
      e.gyro_bias_radps = {csv.Number(4), csv.Number(5), csv.Number(6)};
      e.baro_bias_m = csv.Number(7);
      const size_t i = r.imu_errors.size();
      if (i >= r.imu.size() || r.imu[i].t_s != e.t_s) {
        csv.FailField(0, "does not match the time of imu.csv's row");
      }
      r.imu_errors.push_back(e);
    }
    if (r.imu_errors.size() != r.imu.size()) {
      csv.Fail(StrCat("has ", r.imu_errors.size(), " rows, imu.csv ", r.imu.size()));
    }
  }
  {
    CsvIn csv(dir / "frames.csv", kFramesHeader);
    while (csv.Next()) {
      FrameRecord f;
      f.index = csv.Integer(0);
      f.t_s = csv.Number(1);
      f.file = csv.Text(2);
      if (f.index != static_cast<int>(r.frames.size())) {
        csv.FailField(0, StrCat("must be ", r.frames.size(), " (frames numbered from 0)"));
      }
      csv.CheckTime(f.t_s, r.frames.empty() ? 0.0 : r.frames.back().t_s, r.frames.empty(), 0.0);
      if (f.file.empty() || !fs::is_regular_file(dir / f.file, ec)) {
        csv.FailField(2, StrCat("frame file missing: ", (dir / f.file).string()));
      }
      r.frames.push_back(f);
    }
  }
  return r;
}

raster::Image ReadFrame(const Recording& recording, size_t i) {
  SURVEY_CHECK(i < recording.frames.size()) << "frame " << i;
  const std::string path = (fs::path(recording.dir) / recording.frames[i].file).string();
  // Through GDAL rather than cv::imread: libpng, called by OpenCV, prints
  // its own messages about a damaged PNG on stderr; GDAL's PNG driver passes
  // them to the one diagnostics handler (raster/diagnostics.h). RGBA: the
  // alpha band is the valid mask (alpha 0 = nodata).
  raster::RasterReader reader(path);
  const raster::RasterInfo& info = reader.info();
  if (info.data_type != "Byte" || info.layout != raster::BandLayout::kRgb) {
    throw InputError(StrCat(path, ": frame must be 8-bit RGBA"));
  }
  if (info.width != recording.camera.width_px || info.height != recording.camera.height_px) {
    throw InputError(StrCat(path,
                            ": frame is ",
                            info.width,
                            "x",
                            info.height,
                            ", the camera ",
                            recording.camera.width_px,
                            "x",
                            recording.camera.height_px));
  }
  raster::Image image = reader.ReadAll();
  image.georef = raster::GeoRef();
  image.gsd_m = 0.0;
  return image;
}

}  // namespace survey::flight
