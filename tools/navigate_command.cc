// survey navigate: the navigator on a flight recording; the report files.
#include "navigate_command.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "survey/classify/default_model.h"
#include "survey/flight/plan.h"
#include "survey/flight/recording.h"
#include "survey/flight/simulate.h"
#include "survey/store/ship_file.h"
#include "survey/store/store.h"
#include "survey/util/angles.h"
#include "survey/util/error.h"
#include "survey/util/json_writer.h"

#include "commands.h"

namespace survey::tools {
namespace fs = std::filesystem;
namespace {

// The store the matcher reads. A ship file (FILE.manifest.json beside it) is
// opened through the aircraft's open path, store::OpenShipFile: its manifest,
// hash and versions are checked and its intersections indexed in memory, so a
// modified or truncated ship file is refused before the flight. Any other
// store is opened read-only, or immutable with --immutable.
store::Store OpenMatcherStore(const std::string& path, bool immutable) {
  std::error_code ec;
  if (fs::exists(store::ShipManifestPath(path), ec)) return store::OpenShipFile(path);
  return store::Store(path, immutable ? store::OpenMode::kImmutable : store::OpenMode::kReadOnly);
}

constexpr double kFalseFixM = 8.0;  // issue 12: an accepted fix more than 8 m wrong

// The truth sample at time t (IMU rate; nearest).
const flight::TruthSample* TruthAt(const std::vector<flight::TruthSample>& truth, double t) {
  if (truth.empty()) return nullptr;
  auto it = std::lower_bound(
      truth.begin(), truth.end(), t, [](const auto& s, double v) { return s.t_s < v; });
  if (it == truth.end()) return &truth.back();
  if (it != truth.begin() && std::abs((it - 1)->t_s - t) < std::abs(it->t_s - t)) --it;
  return std::abs(it->t_s - t) < 0.02 ? &*it : nullptr;
}

double YawDeg(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  double y = std::atan2(r(1, 0), r(0, 0)) * kDegPerRad;
  return y < 0 ? y + 360.0 : y;
}

struct Stats {
  std::vector<double> values;
  double Median() const {
    if (values.empty()) return 0.0;
    std::vector<double> v = values;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
  double Mean() const {
    return values.empty() ? 0.0
                          : std::accumulate(values.begin(), values.end(), 0.0) / values.size();
  }
};

std::string Fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// The report script: $SURVEY_NAV_REPORT, else tools/nav_report.py of the
// source tree this binary was built from, else beside the binary.
std::string FindReportScript() {
  if (const char* env = std::getenv("SURVEY_NAV_REPORT")) return fs::exists(env) ? env : "";
  const fs::path source = fs::path(SURVEY_TOOLS_SOURCE_DIR) / "nav_report.py";
  if (fs::exists(source)) return source.string();
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = self.parent_path() / "nav_report.py";
    if (fs::exists(beside)) return beside.string();
  }
  return "";
}

void WriteFile(const fs::path& path, const std::string& text) {
  WriteTextOutput(path.string(), text);
}

// Removes `dir` on the way out of a failing verb if the verb made it, so a
// failure leaves no output folder behind.
struct RemoveIfMade {
  std::string dir;
  bool made = false, done = false;
  ~RemoveIfMade() {
    std::error_code ignored;
    if (made && !done) fs::remove_all(dir, ignored);
  }
};

// The matcher's options beyond the paper's gates (nav/matcher.h), for
// navigate and fly alike.
void AddMatcherExtraOptions(CLI::App* sub, nav::MatcherOptions* m) {
  sub->add_flag("--adaptive-angle-gate,!--no-adaptive-angle-gate",
                m->adaptive_angle_gate,
                "Branch angle gate from the descriptor's uncertainty and the heading sigma, "
                "--max-angle-deg its floor")
      ->capture_default_str();
  sub->add_option("--centreline-sigma-px",
                  m->centreline_sigma_px,
                  "Adaptive gate: lateral 1-sigma of a branch line's end, pixels")
      ->capture_default_str();
  sub->add_option("--branch-window-m",
                  m->branch_window_m,
                  "Adaptive gate: arc of a branch's line fit, metres")
      ->capture_default_str();
  sub->add_option(
         "--store-gsd-m", m->store_gsd_m, "Adaptive gate: the store's GSD (0: its surveys')")
      ->capture_default_str();
}

}  // namespace

CLI::App* AddNavigateCommand(CLI::App& app, NavigateOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "navigate",
      "Navigate a flight recording (survey fly writes one) against a feature store without\n"
      "GNSS: strapdown IMU in an error-state Kalman filter, barometric height, absolute fixes\n"
      "from matching each frame's road features with the store (gated, never a false one\n"
      "fused on purpose) and ground velocity from frame-to-frame registration. Writes\n"
      "nav.csv, matches.csv, summary.json and the report plots into --out; progress on\n"
      "stderr, --json prints the summary on stdout. Exit codes as survey --help; 3 for a\n"
      "recording that is invalid (gaps or non-monotonic IMU time, missing fields), that\n"
      "starts outside the store's extent, or a store that is not a survey store.");
  sub->add_option("--db",
                  o->db,
                  "Feature store (opened read-only), or a ship file (verified and indexed when\n"
                  "FILE.manifest.json is beside it)")
      ->required();
  sub->add_option(
         "--frames", o->frames_dir, "Recording directory (flight.json, frames.csv, frames/)")
      ->required();
  sub->add_option("--imu", o->imu, "IMU CSV (default: the recording's imu.csv, the only one read)");
  sub->add_option("--camera", o->camera, "Camera JSON (default: the recording's camera.json)");
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("--model", o->model, "Classifier model (default: the bundled one)");
  sub->add_flag(
      "--immutable", o->immutable, "Open the store immutable (a ship file on read-only media)");
  sub->add_flag("--json", o->json, "Print the summary JSON on stdout");
  sub->add_flag("--quiet", o->quiet, "No progress on stderr");
  sub->add_flag("!--no-report", o->report, "Do not run tools/nav_report.py");
  sub->add_flag("!--no-relative", o->relative, "No frame-to-frame velocity updates");
  sub->add_flag("--spline-fixes", o->spline_fixes, "Fuse the roads-only (spline) fixes too");
  sub->add_option("--fix-correlation-s",
                  o->fix_correlation_s,
                  "Fixes sharing a map feature within this many seconds are correlated (0 off)")
      ->capture_default_str();
  sub->add_option("--fix-correlation-weight",
                  o->fix_correlation_weight,
                  "A fix with k such repeats is fused with its covariance times 1 + weight k")
      ->capture_default_str();
  sub->add_flag("--fix-bias,!--no-fix-bias",
                o->fix_bias,
                "Fixes as a bias shared by fixes on the same map features plus white noise "
                "(nav/navigator.h), instead of the repeated-fix inflation")
      ->capture_default_str();
  sub->add_option("--fix-white-fraction",
                  o->fix_white_fraction,
                  "With --fix-bias: the share of a fix's covariance that is white")
      ->capture_default_str();
  sub->add_option("--fix-shift-sigma-m",
                  o->fix_shift_sigma_m,
                  "With --fix-bias: 1-sigma of the shift common to all map features (m)")
      ->capture_default_str();
  sub->add_option("--relative-baseline-frames",
                  o->relative_baseline_frames,
                  "Frames between the two frames of a relative (velocity) update")
      ->capture_default_str();
  sub->add_option("--max-frames", o->max_frames, "Stop after this many frames (0 = all)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--max-angle-deg", o->matcher.max_angle_deg, "Matcher branch angle gate")
      ->capture_default_str();
  sub->add_option("--max-distance-m",
                  o->matcher.max_distance_m,
                  "Matcher position gate (raised to the initial k-sigma radius, bounded by the "
                  "k-sigma ellipse)")
      ->capture_default_str();
  sub->add_option("--search-sigma", o->matcher.search_sigma, "k of the k-sigma search ellipse")
      ->capture_default_str();
  AddMatcherExtraOptions(sub, &o->matcher);
  AddExtractionOptions(sub, &o->extract);
  return sub;
}

int RunNavigate(const NavigateOptions& o) {
  o.matcher.Check();
  const fs::path dir(o.frames_dir);
  if (!o.imu.empty()) {
    std::error_code ec;
    if (!fs::equivalent(o.imu, dir / "imu.csv", ec)) {
      throw OptionError("--imu " + o.imu + ": must be the recording's imu.csv (" +
                        (dir / "imu.csv").string() + "); a recording is read as a whole");
    }
  }
  const store::Store store = OpenMatcherStore(o.db, o.immutable);
  const store::StoreInfo info = store.Info();
  if (!info.extent) throw InputError(o.db + ": the store holds no features");

  flight::Recording rec = flight::ReadRecording(o.frames_dir);
  if (!o.camera.empty()) {
    const geo::PinholeCamera camera = flight::ReadCameraJson(o.camera);
    if (camera.width_px != rec.camera.width_px || camera.height_px != rec.camera.height_px) {
      throw InputError(o.camera + ": camera of " + std::to_string(camera.width_px) + "x" +
                       std::to_string(camera.height_px) + " px, the frames are " +
                       std::to_string(rec.camera.width_px) + "x" +
                       std::to_string(rec.camera.height_px));
    }
    rec.camera = camera;
  }
  if (rec.imu.size() < 2) throw InputError(o.frames_dir + ": the recording has no IMU samples");
  const flight::RecordingMeta& meta = rec.meta;
  const flight::InitialState& init = meta.initial_state;
  const geo::LocalNed ned(meta.origin);

  // The flight must start over the map.
  {
    const geo::Geodetic g = ned.GeodeticFromNed(init.position_ned_m);
    const store::LonLatBox& e = *info.extent;
    const double margin_deg = 0.002;  // about 200 m
    if (g.lon_deg < e.lon_min_deg - margin_deg || g.lon_deg > e.lon_max_deg + margin_deg ||
        g.lat_deg < e.lat_min_deg - margin_deg || g.lat_deg > e.lat_max_deg + margin_deg) {
      throw InputError(o.frames_dir + ": the flight starts at lon " + Fmt(g.lon_deg, 6) + ", lat " +
                       Fmt(g.lat_deg, 6) + ", outside the extent of " + o.db);
    }
  }

  // The filter from the recording's sensor description (the grade is the
  // sensor's data sheet; the drawn errors in imu_errors.csv are not read).
  nav::NavigatorOptions options;
  options.matcher = o.matcher;
  options.extract = o.extract;
  options.relative_updates = o.relative;
  options.spline_fixes = o.spline_fixes;
  options.fix_correlation_s = o.fix_correlation_s;
  options.fix_correlation_weight = o.fix_correlation_weight;
  options.fix_bias = o.fix_bias;
  options.fix_white_fraction = o.fix_white_fraction;
  options.fix_shift_sigma_m = o.fix_shift_sigma_m;
  options.relative_baseline_frames = o.relative_baseline_frames;
  const flight::ImuGrade& grade = meta.imu_grade;
  options.filter.gravity_mps2 = meta.gravity_mps2;
  // Floors keep the covariance positive for the "perfect" grade; scale-factor
  // errors are not in the state and are covered by the noise floor.
  options.filter.imu.accel_noise_density =
      std::max(grade.accel_noise_density_mps2_per_sqrthz, 1e-4);
  options.filter.imu.gyro_noise_density = std::max(grade.gyro_noise_density_radps_per_sqrthz, 1e-5);
  options.filter.imu.accel_bias_random_walk =
      std::max(grade.accel_bias_random_walk_mps3_per_sqrthz, 1e-5);
  options.filter.imu.gyro_bias_random_walk =
      std::max(grade.gyro_bias_random_walk_radps2_per_sqrthz, 1e-7);
  options.filter.max_imu_gap_s = 2.5 / meta.imu_rate_hz + 1e-6;
  options.baro_sigma_m =
      std::max(0.5, std::hypot(grade.baro_noise_sigma_m, grade.baro_bias_sigma_m));
  options.baro_period_s = 1.0;

  nav::NominalState initial;
  initial.time_s = init.t_s;
  initial.position_ned_m = init.position_ned_m;
  initial.velocity_ned_mps = init.velocity_ned_mps;
  initial.ned_from_body = init.ned_from_body;
  nav::Vector15d sigma;
  const double ps = std::max(init.position_sigma_m, 0.5);
  const double vs = std::max(init.velocity_sigma_mps, 0.05);
  const double att = std::max(init.attitude_sigma_deg, 0.1) * kRadPerDeg;
  const double hdg = std::max(init.heading_sigma_deg, 0.1) * kRadPerDeg;
  sigma << ps, ps, std::max(options.baro_sigma_m, 2.0), vs, vs, vs, att, att, hdg,
      Eigen::Vector3d::Constant(std::max(grade.accel_bias_sigma_mps2, 1e-3)),
      Eigen::Vector3d::Constant(std::max(grade.gyro_bias_sigma_radps, 1e-5));
  const nav::Matrix15d p0 = sigma.cwiseAbs2().asDiagonal();
  // The matcher's distance gate is also bounded by the k-sigma ellipse of the
  // filter (matcher.h); the paper's 8 m assumes a small prediction error, so
  // a start after a GNSS loss raises it to the initial k-sigma radius.
  options.matcher.max_distance_m =
      std::max(o.matcher.max_distance_m, o.matcher.search_sigma * ps * std::sqrt(2.0));

  const classify::Model model =
      classify::LoadModelOrDefault(o.model, raster::BandLayout::kRgb, "the frames");
  const double ground_down = meta.GroundDownM();
  nav::Navigator navigator(store, ned, model, rec.camera, ground_down, initial, p0, options);

  // A failure from here on (an unreadable frame, a full disk) removes the
  // output folder if this run made it.
  RemoveIfMade cleanup{o.out_dir, !fs::exists(o.out_dir)};
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw OutputError(o.out_dir + ": cannot create: " + ec.message());

  std::ostringstream csv, matches;
  csv << "frame,t_s,true_n_m,true_e_m,true_d_m,est_n_m,est_e_m,est_d_m,sigma_n_m,sigma_e_m,"
         "sigma_d_m,true_heading_deg,est_heading_deg,heading_sigma_deg,unaided_n_m,unaided_e_m,"
         "unaided_d_m,unaided_sigma_n_m,unaided_sigma_e_m,unaided_sigma_d_m,true_lon_deg,"
         "true_lat_deg,est_lon_deg,est_lat_deg,unaided_lon_deg,unaided_lat_deg,detected,"
         "matched,thread,outcome,reason,fix_dof,fix_n_m,fix_e_m,fix_nis,fix_error_m,fix_repeats,"
         "heading_update,velocity_update,velocity_nis,registration_dof,registration_pairs,"
         "registration_error_m,registration_truth_nis,extraction_ms,projection_ms,query_ms,"
         "matching_ms,registration_ms,update_ms\n";
  matches << "frame,t_s,map_id,frame_n_m,frame_e_m,map_n_m,map_e_m,distance_m,"
             "heading_correction_deg\n";

  size_t imu_i = 0;
  auto feed_imu_until = [&](double t) {
    while (imu_i < rec.imu.size() && rec.imu[imu_i].t_s <= t + 1e-9) {
      const flight::ImuSample& s = rec.imu[imu_i++];
      if (s.t_s < init.t_s - 1e-9) continue;
      nav::ImuSample n;
      n.time_s = s.t_s;
      n.specific_force_mps2 = s.accel_mps2;
      n.angular_rate_radps = s.gyro_radps;
      navigator.AddImu(n, meta.origin.height_m - s.baro_height_m);
    }
  };

  int fixes = 0, false_fixes = 0, rejected = 0, detected = 0, matched = 0, frames_done = 0;
  int first_fix_frame = -1;
  double sq_sum = 0.0, max_error = 0.0, unaided_final = 0.0, unaided_max = 0.0, final_error = 0.0;
  int error_count = 0;
  Stats t_extract, t_project, t_query, t_match, t_register, t_update, t_total;
  const size_t n_frames =
      o.max_frames > 0 ? std::min<size_t>(o.max_frames, rec.frames.size()) : rec.frames.size();
  for (size_t f = 0; f < n_frames; ++f) {
    const flight::FrameRecord& fr = rec.frames[f];
    if (fr.t_s < init.t_s) continue;
    feed_imu_until(fr.t_s);
    const raster::Image image = flight::ReadFrame(rec, f);
    const nav::FrameLog log = navigator.AddFrame(fr.index, image);
    ++frames_done;
    const flight::TruthSample* truth = TruthAt(rec.truth, log.time_s);
    const Eigen::Vector3d est = log.aided.state.position_ned_m;
    const Eigen::Vector3d un = log.unaided.state.position_ned_m;
    detected += log.detected;
    matched += log.matched;
    double fix_error = NAN;
    if (log.has_fix) {
      if (log.fix_update.accepted()) {
        ++fixes;
        if (first_fix_frame < 0) first_fix_frame = static_cast<int>(f);
      } else {
        ++rejected;
      }
      if (truth != nullptr) {
        const Eigen::Vector2d t2 = truth->position_ned_m.head<2>();
        fix_error =
            log.fix.dof == 2
                ? (log.fix.position_ne_m - t2).norm()
                : std::abs(log.fix.constrained_direction_ne.dot(log.fix.position_ne_m - t2));
        if (log.fix_update.accepted() && fix_error > kFalseFixM) ++false_fixes;
      }
      if (log.fix_update.accepted()) {
        for (const nav::MatchedPair& p : log.pairs) {
          matches << fr.index << "," << Fmt(log.time_s) << "," << p.map_id << ","
                  << Fmt(p.frame_ne_m.x()) << "," << Fmt(p.frame_ne_m.y()) << ","
                  << Fmt(p.map_ne_m.x()) << "," << Fmt(p.map_ne_m.y()) << ","
                  << Fmt((p.frame_ne_m - p.map_ne_m).norm()) << ","
                  << (log.fix.has_heading ? Fmt(log.fix.heading_correction_deg) : "") << "\n";
        }
      }
    }
    double err = NAN, uerr = NAN;
    if (truth != nullptr) {
      err = (est.head<2>() - truth->position_ned_m.head<2>()).norm();
      uerr = (un.head<2>() - truth->position_ned_m.head<2>()).norm();
      unaided_final = uerr;
      unaided_max = std::max(unaided_max, uerr);
      final_error = err;
      if (first_fix_frame >= 0) {
        sq_sum += err * err;
        ++error_count;
        max_error = std::max(max_error, err);
      }
    }
    const geo::Geodetic ge = ned.GeodeticFromNed(est);
    const geo::Geodetic gu = ned.GeodeticFromNed(un);
    csv << fr.index << "," << Fmt(log.time_s) << ",";
    if (truth != nullptr) {
      csv << Fmt(truth->position_ned_m.x()) << "," << Fmt(truth->position_ned_m.y()) << ","
          << Fmt(truth->position_ned_m.z()) << ",";
    } else {
      csv << ",,,";
    }
    csv << Fmt(est.x()) << "," << Fmt(est.y()) << "," << Fmt(est.z()) << ","
        << Fmt(log.aided.position_sigma_m.x()) << "," << Fmt(log.aided.position_sigma_m.y()) << ","
        << Fmt(log.aided.position_sigma_m.z()) << ","
        << (truth != nullptr ? Fmt(YawDeg(truth->ned_from_body)) : "") << ","
        << Fmt(log.aided.heading_deg) << "," << Fmt(log.aided.heading_sigma_deg) << ","
        << Fmt(un.x()) << "," << Fmt(un.y()) << "," << Fmt(un.z()) << ","
        << Fmt(log.unaided.position_sigma_m.x()) << "," << Fmt(log.unaided.position_sigma_m.y())
        << "," << Fmt(log.unaided.position_sigma_m.z()) << ",";
    if (truth != nullptr) {
      csv << Fmt(truth->geodetic.lon_deg, 8) << "," << Fmt(truth->geodetic.lat_deg, 8) << ",";
    } else {
      csv << ",,";
    }
    csv << Fmt(ge.lon_deg, 8) << "," << Fmt(ge.lat_deg, 8) << "," << Fmt(gu.lon_deg, 8) << ","
        << Fmt(gu.lat_deg, 8) << "," << log.detected << "," << log.matched << ","
        << nav::ToString(log.thread) << "," << log.Outcome() << ",\"";
    for (char c : log.reason) csv << (c == '"' ? '\'' : c);
    csv << "\",";
    if (log.has_fix) {
      csv << log.fix.dof << "," << Fmt(log.fix.position_ne_m.x()) << ","
          << Fmt(log.fix.position_ne_m.y()) << "," << Fmt(log.fix_update.nis) << ","
          << Fmt(fix_error) << "," << log.fix_repeats << ",";
    } else {
      csv << ",,,,,,";
    }
    csv << (log.heading_update.dof > 0 ? nav::ToString(log.heading_update.status) : "") << ","
        << (log.velocity_update.dof > 0 ? nav::ToString(log.velocity_update.status) : "") << ","
        << (log.velocity_update.dof > 0 ? Fmt(log.velocity_update.nis) : "") << ","
        << log.registration.dof << "," << log.registration.pairs << ",";
    // The registration against the truth: the error of its displacement and
    // its NIS under the registration's own covariance (mean dof if honest).
    const flight::TruthSample* anchor_truth =
        log.registration.ok ? TruthAt(rec.truth, log.anchor_time_s) : nullptr;
    if (truth != nullptr && anchor_truth != nullptr) {
      const Eigen::Vector2d e = log.displacement_ne_m - (truth->position_ned_m.head<2>() -
                                                         anchor_truth->position_ned_m.head<2>());
      const nav::Registration& g = log.registration;
      const double nis = g.dof == 2 ? e.dot(g.covariance_m2.inverse() * e)
                                    : std::pow(g.direction_ne.dot(e), 2) / g.variance_m2;
      csv << Fmt(g.dof == 2 ? e.norm() : std::abs(g.direction_ne.dot(e))) << "," << Fmt(nis) << ",";
    } else {
      csv << ",,";
    }
    csv << Fmt(log.times.extraction_ms, 3) << "," << Fmt(log.times.projection_ms, 3) << ","
        << Fmt(log.times.query_ms, 3) << "," << Fmt(log.times.matching_ms, 3) << ","
        << Fmt(log.times.registration_ms, 3) << "," << Fmt(log.times.update_ms, 3) << "\n";
    t_extract.values.push_back(log.times.extraction_ms);
    t_project.values.push_back(log.times.projection_ms);
    t_query.values.push_back(log.times.query_ms);
    t_match.values.push_back(log.times.matching_ms - log.times.query_ms);
    t_register.values.push_back(log.times.registration_ms);
    t_update.values.push_back(log.times.update_ms);
    t_total.values.push_back(log.times.extraction_ms + log.times.projection_ms +
                             log.times.matching_ms + log.times.registration_ms +
                             log.times.update_ms);
    if (!o.quiet && (f % 20 == 0 || f + 1 == n_frames)) {
      std::fprintf(stderr,
                   "\rframe %zu/%zu  t %.1f s  fixes %d  error %.1f m  unaided %.1f m   ",
                   f + 1,
                   n_frames,
                   log.time_s,
                   fixes,
                   err,
                   uerr);
      std::fflush(stderr);
    }
  }
  if (!o.quiet) std::fprintf(stderr, "\n");
  WriteFile(fs::path(o.out_dir) / "nav.csv", csv.str());
  WriteFile(fs::path(o.out_dir) / "matches.csv", matches.str());

  const nav::UpdateCounts& counts = navigator.aided_filter().counts();
  const double length_m = [&] {
    double l = 0.0;
    for (size_t i = 1; i < rec.truth.size(); ++i) {
      l += (rec.truth[i].position_ned_m - rec.truth[i - 1].position_ned_m).head<2>().norm();
    }
    return l;
  }();
  JsonWriter w(2);
  w.BeginObject().Key("recording").String(o.frames_dir).Key("store").String(o.db);
  w.Key("ortho").String(meta.ortho).Key("frames").Int(frames_done);
  w.Key("duration_s").Double(rec.imu.back().t_s - init.t_s, 6);
  w.Key("flight_length_m").Double(length_m, 6);
  w.Key("first_fix_frame").Int(first_fix_frame);
  w.Key("horizontal_rmse_m");
  error_count > 0 ? w.Double(std::sqrt(sq_sum / error_count), 4) : w.Null();
  w.Key("horizontal_max_error_m");
  error_count > 0 ? w.Double(max_error, 4) : w.Null();
  w.Key("final_horizontal_error_m").Double(final_error, 4);
  w.Key("fixes").Int(fixes).Key("fixes_rejected_by_gate").Int(rejected);
  w.Key("false_fixes").Int(false_fixes).Key("false_fix_threshold_m").Double(kFalseFixM);
  w.Key("features_detected").Int(detected).Key("features_matched").Int(matched);
  w.Key("matched_ratio").Double(detected > 0 ? static_cast<double>(matched) / detected : 0.0, 4);
  w.Key("unaided_final_drift_m").Double(unaided_final, 4);
  w.Key("unaided_max_drift_m").Double(unaided_max, 4);
  w.Key("updates").BeginObject();
  for (int k = 0; k < 4; ++k) {
    w.Key(nav::ToString(static_cast<nav::UpdateKind>(k))).BeginObject();
    w.Key("accepted").Int(counts.accepted[k]).Key("rejected").Int(counts.rejected[k]);
    w.Key("invalid").Int(counts.invalid[k]).EndObject();
  }
  w.EndObject();
  w.Key("time_per_frame_ms").BeginObject();
  const std::pair<const char*, const Stats*> modules[] = {{"extraction", &t_extract},
                                                          {"projection", &t_project},
                                                          {"query", &t_query},
                                                          {"matching", &t_match},
                                                          {"registration", &t_register},
                                                          {"update", &t_update},
                                                          {"total", &t_total}};
  for (const auto& [name, stats] : modules) {
    w.Key(name).BeginObject().Key("median").Double(stats->Median(), 4);
    w.Key("mean").Double(stats->Mean(), 4).EndObject();
  }
  w.EndObject();
  w.Key("relative_updates").Bool(o.relative);
  w.EndObject();
  const std::string summary = w.str() + "\n";
  WriteFile(fs::path(o.out_dir) / "summary.json", summary);
  cleanup.done = true;  // the plots below are optional: their failure is a note

  if (o.report) {
    const std::string script = FindReportScript();
    if (script.empty() || !fs::exists("/usr/bin/python3")) {
      std::fprintf(stderr,
                   "survey: no report plots: tools/nav_report.py or /usr/bin/python3 not found\n");
    } else {
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + o.out_dir + "'" +
                              (o.quiet ? " > /dev/null" : " 1>&2");
      const int rc = std::system(cmd.c_str());
      if (rc != 0) {
        std::fprintf(stderr,
                     "survey: the report script failed (exit %d); is python3-matplotlib "
                     "installed (tools/install_deps.sh)?\n",
                     rc);
      }
    }
  }
  if (o.json) std::printf("%s", summary.c_str());
  return 0;
}

CLI::App* AddFlyCommand(CLI::App& app, FlyOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "fly",
      "Simulate a flight over --ortho with --plan (as survey flight-sim, into OUT/recording)\n"
      "and navigate it against the store (as survey navigate): nav.csv, matches.csv,\n"
      "summary.json and the report plots in --out. A plan with a waypoint outside the\n"
      "store's extent is refused (exit 3).");
  NavigateOptions* n = &o->navigate;
  sub->add_option("--db",
                  n->db,
                  "Feature store (opened read-only), or a ship file (verified and indexed when\n"
                  "FILE.manifest.json is beside it)")
      ->required();
  sub->add_option("--ortho", o->ortho, "Imagery the frames are rendered from")->required();
  sub->add_option("--plan", o->plan, "Flight plan JSON")->required();
  sub->add_option("--camera", o->camera, "Camera JSON (default: the plan's camera)");
  sub->add_option("--out", n->out_dir, "Output directory")->required();
  sub->add_option("--model", n->model, "Classifier model (default: the bundled one)");
  sub->add_option("--height-m", o->height_m, "Ground height (flat terrain, WGS84 ellipsoidal)")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Overrides the plan's seed (< 0: the plan's)");
  sub->add_flag("--immutable", n->immutable, "Open the store immutable (a ship file)");
  sub->add_flag("--json", n->json, "Print the summary JSON on stdout");
  sub->add_flag("--quiet", n->quiet, "No progress on stderr");
  sub->add_flag("!--no-report", n->report, "Do not run tools/nav_report.py");
  sub->add_flag("!--no-relative", n->relative, "No frame-to-frame velocity updates");
  sub->add_flag("--spline-fixes", n->spline_fixes, "Fuse the roads-only (spline) fixes too");
  sub->add_option("--max-angle-deg", n->matcher.max_angle_deg, "Matcher branch angle gate")
      ->capture_default_str();
  sub->add_option("--max-distance-m",
                  n->matcher.max_distance_m,
                  "Matcher position gate (raised to the initial k-sigma radius, bounded by the "
                  "k-sigma ellipse)")
      ->capture_default_str();
  sub->add_option("--search-sigma", n->matcher.search_sigma, "k of the k-sigma search ellipse")
      ->capture_default_str();
  AddMatcherExtraOptions(sub, &n->matcher);
  AddExtractionOptions(sub, &n->extract);
  return sub;
}

int RunFly(const FlyOptions& o) {
  const NavigateOptions& n = o.navigate;
  n.matcher.Check();
  flight::SimulateOptions s;
  s.ortho = o.ortho;
  s.plan_path = o.plan;
  s.plan = flight::ReadFlightPlan(o.plan);
  if (!o.camera.empty()) s.camera = flight::ReadCameraJson(o.camera);
  if (o.seed >= 0) s.seed = static_cast<uint64_t>(o.seed);
  s.ground_height_m = o.height_m;
  {
    const store::Store store = OpenMatcherStore(n.db, n.immutable);
    const store::StoreInfo info = store.Info();
    if (!info.extent) throw InputError(n.db + ": the store holds no features");
    const store::LonLatBox& e = *info.extent;
    const double margin_deg = 0.002;  // about 200 m
    for (size_t i = 0; i < s.plan.waypoints.size(); ++i) {
      const flight::Waypoint& w = s.plan.waypoints[i];
      if (w.lon_deg < e.lon_min_deg - margin_deg || w.lon_deg > e.lon_max_deg + margin_deg ||
          w.lat_deg < e.lat_min_deg - margin_deg || w.lat_deg > e.lat_max_deg + margin_deg) {
        throw InputError(o.plan + ": waypoint " + std::to_string(i) + " (lon " + Fmt(w.lon_deg, 6) +
                         ", lat " + Fmt(w.lat_deg, 6) + ") is outside the extent of " + n.db);
      }
    }
  }
  // A failure from here on (an unreadable --ortho, a full disk) removes the
  // output folder if this run made it: nothing is left behind.
  RemoveIfMade cleanup{n.out_dir, !fs::exists(n.out_dir)};
  std::error_code ec;
  fs::create_directories(n.out_dir, ec);
  if (ec) throw OutputError(n.out_dir + ": cannot create: " + ec.message());
  s.out_dir = (fs::path(n.out_dir) / "recording").string();
  int last_decile = -1;
  if (!n.quiet) {
    s.progress = [&last_decile](double done) {
      const int decile = static_cast<int>(done * 10.0 + 1e-9);
      if (decile != last_decile) {
        last_decile = decile;
        std::fprintf(stderr, "fly: simulating %d%%\n", 10 * decile);
      }
    };
  }
  const flight::SimulateSummary r = flight::SimulateFlight(s);
  if (!n.quiet) {
    std::fprintf(stderr,
                 "fly: %.2f km, %d frames, footprint %.0f x %.0f m at %.2f m/px; navigating\n",
                 r.length_km,
                 r.frames,
                 r.footprint_across_m,
                 r.footprint_along_m,
                 r.frame_gsd_m);
  }
  NavigateOptions nav = n;
  nav.frames_dir = s.out_dir;
  const int code = RunNavigate(nav);
  cleanup.done = true;
  return code;
}

}  // namespace survey::tools
