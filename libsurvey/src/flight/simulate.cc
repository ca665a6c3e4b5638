#include "survey/flight/simulate.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "survey/flight/imu.h"
#include "survey/flight/recording.h"
#include "survey/flight/render.h"
#include "survey/flight/trajectory.h"
#include "survey/geo/georegistration.h"
#include "survey/raster/raster.h"
#include "survey/util/angles.h"
#include "survey/util/atomic_file.h"
#include "survey/util/error.h"

#include "random.h"

namespace survey::flight {
namespace {

namespace fs = std::filesystem;
constexpr double kDegToRad = kPi / 180.0;

// The filter's start: the truth perturbed (north, east, velocity, attitude;
// down is left exact: the barometer holds the height).
InitialState PerturbedStart(const TrajectorySample& truth, const FlightPlan& plan, uint64_t seed) {
  internal::NormalState rng{seed ^ 0x5354415254ull};
  InitialState s;
  s.t_s = truth.t_s;
  s.position_sigma_m = plan.initial_position_sigma_m;
  s.velocity_sigma_mps = plan.initial_velocity_sigma_mps;
  s.heading_sigma_deg = plan.initial_heading_sigma_deg;
  s.attitude_sigma_deg = plan.initial_attitude_sigma_deg;
  s.position_ned_m = truth.position_ned_m;
  s.position_ned_m.x() += s.position_sigma_m * internal::NextNormal(&rng);
  s.position_ned_m.y() += s.position_sigma_m * internal::NextNormal(&rng);
  s.velocity_ned_mps = truth.velocity_ned_mps;
  for (int i = 0; i < 3; ++i) {
    s.velocity_ned_mps[i] += s.velocity_sigma_mps * internal::NextNormal(&rng);
  }
  const Eigen::Vector3d rpy = RollPitchYawDeg(truth.ned_from_body) * kDegToRad;
  const double roll = rpy.x() + s.attitude_sigma_deg * kDegToRad * internal::NextNormal(&rng);
  const double pitch = rpy.y() + s.attitude_sigma_deg * kDegToRad * internal::NextNormal(&rng);
  const double yaw = rpy.z() + s.heading_sigma_deg * kDegToRad * internal::NextNormal(&rng);
  s.ned_from_body = NedFromBodyRpy(roll, pitch, yaw);
  return s;
}

// Refuses to replace `target` unless it is absent, an empty folder or a
// flight recording.
void CheckReplaceable(const fs::path& target) {
  std::error_code ec;
  if (!fs::exists(target, ec)) return;
  const bool recording = fs::is_regular_file(target / "flight.json", ec);
  const bool empty = fs::is_directory(target, ec) && fs::is_empty(target, ec);
  if (!recording && !empty) {
    throw OutputError(
        StrCat(target.string(), ": exists and is not a flight recording (not replaced)"));
  }
}

// Replaces `target` by the complete recording staged in `staged`
// (util/atomic_file.h: every file fsynced, the folder renamed into place as
// one). An existing recording is moved aside (a hidden folder beside it)
// for the rename and put back if the commit fails.
void Publish(StagedDirectory& staged, const fs::path& target) {
  CheckReplaceable(target);
  std::error_code ec;
  fs::path old;
  if (fs::exists(target, ec) && !fs::is_empty(target, ec)) {
    old = target.parent_path() /
          ("." + target.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    fs::rename(target, old, ec);
    if (ec) throw OutputError(StrCat(target.string(), ": cannot replace: ", ec.message()));
  }
  try {
    staged.Commit();
  } catch (...) {
    if (!old.empty()) fs::rename(old, target, ec);
    throw;
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace

void SimulateOptions::Check() const {
  if (out_dir.empty()) throw OptionError("--out: the recording directory is required");
  if (!std::isfinite(ground_height_m)) {
    throw OptionError(StrCat("--height-m (ground_height_m) must be finite, not ", ground_height_m));
  }
}

SimulateSummary SimulateFlight(const SimulateOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  const FlightPlan& plan = o.plan;
  const std::string plan_name = o.plan_path.empty() ? std::string("plan") : o.plan_path;
  o.Check();
  const geo::PinholeCamera camera =
      o.camera ? *o.camera
               : (plan.camera ? *plan.camera : geo::PinholeCamera::FromHfov(640, 480, 60.0));
  camera.Check();
  const uint64_t seed = o.seed ? *o.seed : plan.seed;

  // The imagery and where the waypoints are on it.
  raster::RasterInfo info;
  {
    raster::RasterReader reader(o.ortho);
    info = reader.info();
  }
  if (!info.georef.valid) {
    throw InputError(StrCat(o.ortho, ": not georeferenced (a flight needs the imagery's CRS)"));
  }
  const geo::Georegistration georeg = [&] {
    try {
      return geo::Georegistration(info.georef);
    } catch (const InputError& e) {  // e.g. a CRS with no transformation to WGS84
      throw InputError(StrCat(o.ortho, ": ", e.what()));
    }
  }();
  const geo::Geodetic origin{
      plan.waypoints.at(0).lon_deg, plan.waypoints[0].lat_deg, o.ground_height_m};
  const geo::LocalNed ned(origin);
  std::vector<Eigen::Vector2d> waypoints_ne;
  for (size_t i = 0; i < plan.waypoints.size(); ++i) {
    const Waypoint& w = plan.waypoints[i];
    cv::Point2d px;
    try {
      px = georeg.PixelFromGeodetic(w.lon_deg, w.lat_deg);
    } catch (const InputError&) {
      px = cv::Point2d(-1, -1);
    }
    if (!(px.x >= 0 && px.y >= 0 && px.x <= info.width && px.y <= info.height)) {
      throw InputError(StrCat(plan_name,
                              ": waypoint ",
                              i,
                              " (lon ",
                              w.lon_deg,
                              ", lat ",
                              w.lat_deg,
                              ") is outside the imagery ",
                              o.ortho));
    }
    waypoints_ne.push_back(
        ned.NedFromGeodetic({w.lon_deg, w.lat_deg, o.ground_height_m}).head<2>());
  }

  TrajectoryOptions topt;
  topt.speed_mps = plan.speed_mps;
  topt.altitude_agl_m = plan.altitude_agl_m;
  topt.max_bank_deg = plan.max_bank_deg;
  topt.roll_rate_deg_s = plan.roll_rate_deg_s;
  topt.rate_hz = plan.imu_rate_hz;
  topt.ground_down_m = 0.0;  // the origin is on the ground
  Trajectory trajectory;
  try {
    trajectory = Trajectory::Plan(waypoints_ne, topt);
  } catch (const Error& e) {
    throw InputError(StrCat(plan_name, ": ", e.what()));
  }

  RecordingMeta meta;
  meta.name = plan.name;
  meta.seed = seed;
  meta.origin = origin;
  meta.ground_height_m = o.ground_height_m;
  meta.gravity_mps2 = topt.gravity_mps2;
  meta.imu_rate_hz = plan.imu_rate_hz;
  meta.frame_rate_hz = plan.frame_rate_hz;
  meta.imu_grade = plan.imu;
  meta.ortho = fs::absolute(o.ortho).string();
  ImuSimulator imu(plan.imu, plan.imu_rate_hz, seed);
  meta.accel_scale_factor_ppm = imu.accel_scale_factor_ppm();
  meta.gyro_scale_factor_ppm = imu.gyro_scale_factor_ppm();
  const auto& truth = trajectory.samples();
  meta.initial_state = PerturbedStart(truth.front(), plan, seed);

  const fs::path target = fs::absolute(o.out_dir).lexically_normal();
  // Before the flight is simulated: a folder that would not be replaced.
  CheckReplaceable(target);

  SimulateSummary summary;
  {
    StagedDirectory staged(target.string());  // removed unless committed
    RecordingWriter writer(staged.path(), meta, camera);
    std::unique_ptr<FrameRenderer> renderer;
    if (o.frames) {
      renderer = std::make_unique<FrameRenderer>(
          o.ortho, ned, meta.GroundDownM(), camera, plan.effects, seed);
    }
    const int stride = static_cast<int>(std::lround(plan.imu_rate_hz / plan.frame_rate_hz));
    double render_s = 0.0, valid_sum = 0.0;
    const size_t report_every = std::max<size_t>(1, truth.size() / 20);
    for (size_t k = 0; k < truth.size(); ++k) {
      const TrajectorySample& s = truth[k];
      TruthSample t;
      t.t_s = s.t_s;
      t.position_ned_m = s.position_ned_m;
      t.geodetic = ned.GeodeticFromNed(s.position_ned_m);
      t.velocity_ned_mps = s.velocity_ned_mps;
      t.ned_from_body = s.ned_from_body;
      writer.AddTruth(t);
      // Barometric height in the flat model: above the origin's ellipsoid
      // height, origin.height_m - down.
      const ImuSample m = imu.Measure(s.t_s,
                                      s.specific_force_mps2,
                                      s.angular_rate_radps,
                                      origin.height_m - s.position_ned_m.z());
      writer.AddImu(m, imu.errors());
      if (renderer && k % stride == 0) {
        const auto r0 = std::chrono::steady_clock::now();
        const RenderedFrame frame = renderer->Render(
            geo::CameraPoseFromBody(s.position_ned_m, s.ned_from_body), summary.frames);
        render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
        valid_sum += frame.valid_fraction;
        writer.AddFrame(s.t_s, frame.bgr, frame.valid);
        ++summary.frames;
      }
      if (o.progress && (k % report_every == 0)) o.progress(static_cast<double>(k) / truth.size());
    }
    writer.Finish();
    summary.render_ms_per_frame = summary.frames ? 1000.0 * render_s / summary.frames : 0.0;
    summary.mean_valid_fraction = summary.frames ? valid_sum / summary.frames : 0.0;
    Publish(staged, target);
  }
  if (o.progress) o.progress(1.0);

  summary.out_dir = target.string();
  summary.length_km = trajectory.length_m() / 1000.0;
  summary.duration_s = trajectory.duration_s();
  summary.imu_samples = static_cast<int>(truth.size());
  summary.max_bank_deg = trajectory.max_roll_deg();
  // The footprint of a level frame at the first sample.
  const geo::CameraPose level = geo::CameraPoseFromBody(
      truth.front().position_ned_m, NedFromBodyRpy(0.0, 0.0, truth.front().yaw_rad));
  auto ground = [&](double x, double y) {
    return *geo::GroundFromPixel(camera, level, meta.GroundDownM(), Eigen::Vector2d(x, y));
  };
  const double cx = camera.cx_px, cy = camera.cy_px;
  summary.footprint_across_m = (ground(camera.width_px - 0.5, cy) - ground(-0.5, cy)).norm();
  summary.footprint_along_m = (ground(cx, camera.height_px - 0.5) - ground(cx, -0.5)).norm();
  summary.frame_gsd_m = (ground(cx + 0.5, cy) - ground(cx - 0.5, cy)).norm();
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

}  // namespace survey::flight
