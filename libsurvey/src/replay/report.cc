#include "survey/replay/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "survey/util/angles.h"
#include "survey/util/json_writer.h"

namespace survey::replay {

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

double FlightLengthM(const std::vector<flight::TruthSample>& truth) {
  double l = 0.0;
  for (size_t i = 1; i < truth.size(); ++i) {
    l += (truth[i].position_ned_m - truth[i - 1].position_ned_m).head<2>().norm();
  }
  return l;
}

std::string FormatFixed(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

double FlightReport::Times::Median() const {
  if (values.empty()) return 0.0;
  std::vector<double> v = values;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double FlightReport::Times::Mean() const {
  return values.empty() ? 0.0 : std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

FlightReport::FlightReport(const flight::Recording& recording)
    : truth_(recording.truth), ned_(recording.meta.origin) {
  csv_ << "frame,t_s,true_n_m,true_e_m,true_d_m,est_n_m,est_e_m,est_d_m,sigma_n_m,sigma_e_m,"
          "sigma_d_m,true_heading_deg,est_heading_deg,heading_sigma_deg,unaided_n_m,unaided_e_m,"
          "unaided_d_m,unaided_sigma_n_m,unaided_sigma_e_m,unaided_sigma_d_m,true_lon_deg,"
          "true_lat_deg,est_lon_deg,est_lat_deg,unaided_lon_deg,unaided_lat_deg,detected,"
          "matched,thread,outcome,reason,fix_dof,fix_n_m,fix_e_m,fix_nis,fix_error_m,fix_repeats,"
          "heading_update,velocity_update,velocity_nis,registration_dof,registration_pairs,"
          "registration_error_m,registration_truth_nis,extraction_ms,projection_ms,query_ms,"
          "matching_ms,registration_ms,update_ms,est_vn_mps,est_ve_mps,sigma_vn_mps,sigma_ve_mps,"
          "err_vn_mps,err_ve_mps,err_tilt_n_mrad,err_tilt_e_mrad,sigma_tilt_n_mrad,"
          "sigma_tilt_e_mrad,est_ba_x_mps2,est_ba_y_mps2,est_ba_z_mps2,sigma_ba_x_mps2,"
          "sigma_ba_y_mps2,sigma_ba_z_mps2,est_bg_x_mradps,est_bg_y_mradps,est_bg_z_mradps,"
          "sigma_bg_x_mradps,sigma_bg_y_mradps,sigma_bg_z_mradps\n";
  matches_ << "frame,t_s,map_id,frame_n_m,frame_e_m,map_n_m,map_e_m,distance_m,"
              "heading_correction_deg\n";
}

FrameScore FlightReport::Add(size_t frame_number, const nav::FrameLog& log) {
  const auto Fmt = [](double v, int digits = 4) { return FormatFixed(v, digits); };
  ++frames_;
  const flight::TruthSample* truth = TruthAt(truth_, log.time_s);
  const Eigen::Vector3d est = log.aided.state.position_ned_m;
  const Eigen::Vector3d un = log.unaided.state.position_ned_m;
  detected_ += log.detected;
  matched_ += log.matched;
  FrameScore score;
  if (log.has_fix) {
    if (log.fix_update.accepted()) {
      ++fixes_;
      if (first_fix_frame_ < 0) first_fix_frame_ = static_cast<int>(frame_number);
    } else {
      ++rejected_;
    }
    if (truth != nullptr) {
      const Eigen::Vector2d t2 = truth->position_ned_m.head<2>();
      score.fix_error_m =
          log.fix.dof == 2
              ? (log.fix.position_ne_m - t2).norm()
              : std::abs(log.fix.constrained_direction_ne.dot(log.fix.position_ne_m - t2));
      if (log.fix_update.accepted() && score.fix_error_m > kFalseFixM) ++false_fixes_;
    }
    if (log.fix_update.accepted()) {
      for (const nav::MatchedPair& p : log.pairs) {
        matches_ << log.index << "," << Fmt(log.time_s) << "," << p.map_id << ","
                 << Fmt(p.frame_ne_m.x()) << "," << Fmt(p.frame_ne_m.y()) << ","
                 << Fmt(p.map_ne_m.x()) << "," << Fmt(p.map_ne_m.y()) << ","
                 << Fmt((p.frame_ne_m - p.map_ne_m).norm()) << ","
                 << (log.fix.has_heading ? Fmt(log.fix.heading_correction_deg) : "") << "\n";
      }
    }
  }
  if (truth != nullptr) {
    const double err = (est.head<2>() - truth->position_ned_m.head<2>()).norm();
    const double uerr = (un.head<2>() - truth->position_ned_m.head<2>()).norm();
    score.error_m = err;
    score.unaided_error_m = uerr;
    unaided_final_m_ = uerr;
    unaided_max_m_ = std::max(unaided_max_m_, uerr);
    final_error_m_ = err;
    if (first_fix_frame_ >= 0) {
      sq_sum_ += err * err;
      ++error_count_;
      max_error_m_ = std::max(max_error_m_, err);
    }
  }
  const geo::Geodetic ge = ned_.GeodeticFromNed(est);
  const geo::Geodetic gu = ned_.GeodeticFromNed(un);
  std::ostringstream& csv = csv_;
  csv << log.index << "," << Fmt(log.time_s) << ",";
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
      << Fmt(log.aided.heading_deg) << "," << Fmt(log.aided.heading_sigma_deg) << "," << Fmt(un.x())
      << "," << Fmt(un.y()) << "," << Fmt(un.z()) << "," << Fmt(log.unaided.position_sigma_m.x())
      << "," << Fmt(log.unaided.position_sigma_m.y()) << ","
      << Fmt(log.unaided.position_sigma_m.z()) << ",";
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
        << Fmt(score.fix_error_m) << "," << log.fix_repeats << ",";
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
      log.registration.ok ? TruthAt(truth_, log.anchor_time_s) : nullptr;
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
      << Fmt(log.times.registration_ms, 3) << "," << Fmt(log.times.update_ms, 3) << ",";
  // The filter's velocity, attitude and biases with their 1-sigma, and the
  // velocity and tilt errors against the truth (error state of nav/filter.h:
  // truth = estimate + dx), for the diagnosis of drift between fixes.
  const nav::NominalState& s = log.aided.state;
  const nav::Vector15d& sg = log.aided.sigma;
  csv << Fmt(s.velocity_ned_mps.x()) << "," << Fmt(s.velocity_ned_mps.y()) << ","
      << Fmt(sg(nav::kErrV)) << "," << Fmt(sg(nav::kErrV + 1)) << ",";
  if (truth != nullptr) {
    nav::NominalState t = s;
    t.position_ned_m = truth->position_ned_m;
    t.velocity_ned_mps = truth->velocity_ned_mps;
    t.ned_from_body = truth->ned_from_body;
    const nav::Vector15d dx = nav::ErrorState(s, t);
    csv << Fmt(dx(nav::kErrV)) << "," << Fmt(dx(nav::kErrV + 1)) << ","
        << Fmt(1e3 * dx(nav::kErrTheta)) << "," << Fmt(1e3 * dx(nav::kErrTheta + 1)) << ",";
  } else {
    csv << ",,,,";
  }
  csv << Fmt(1e3 * sg(nav::kErrTheta)) << "," << Fmt(1e3 * sg(nav::kErrTheta + 1));
  for (int i = 0; i < 3; ++i) csv << "," << Fmt(s.accel_bias_mps2(i), 6);
  for (int i = 0; i < 3; ++i) csv << "," << Fmt(sg(nav::kErrBa + i), 6);
  for (int i = 0; i < 3; ++i) csv << "," << Fmt(1e3 * s.gyro_bias_radps(i));
  for (int i = 0; i < 3; ++i) csv << "," << Fmt(1e3 * sg(nav::kErrBg + i));
  csv << "\n";
  extraction_.values.push_back(log.times.extraction_ms);
  projection_.values.push_back(log.times.projection_ms);
  query_.values.push_back(log.times.query_ms);
  matching_.values.push_back(log.times.matching_ms - log.times.query_ms);
  registration_.values.push_back(log.times.registration_ms);
  update_.values.push_back(log.times.update_ms);
  total_.values.push_back(log.times.extraction_ms + log.times.projection_ms +
                          log.times.matching_ms + log.times.registration_ms + log.times.update_ms);
  return score;
}

double FlightReport::RmseM() const {
  return error_count_ > 0 ? std::sqrt(sq_sum_ / error_count_) : 0.0;
}

std::string FlightReport::SummaryJson(const ReportContext& context,
                                      const flight::RecordingMeta& meta,
                                      double duration_s,
                                      const nav::UpdateCounts& counts) const {
  JsonWriter w(2);
  w.BeginObject().Key("recording").String(context.recording).Key("store").String(context.store);
  w.Key("ortho").String(meta.ortho).Key("frames").Int(frames_);
  w.Key("duration_s").Double(duration_s, 6);
  w.Key("flight_length_m").Double(FlightLengthM(truth_), 6);
  w.Key("first_fix_frame").Int(first_fix_frame_);
  w.Key("horizontal_rmse_m");
  error_count_ > 0 ? w.Double(std::sqrt(sq_sum_ / error_count_), 4) : w.Null();
  w.Key("horizontal_max_error_m");
  error_count_ > 0 ? w.Double(max_error_m_, 4) : w.Null();
  w.Key("final_horizontal_error_m").Double(final_error_m_, 4);
  w.Key("fixes").Int(fixes_).Key("fixes_rejected_by_gate").Int(rejected_);
  w.Key("false_fixes").Int(false_fixes_).Key("false_fix_threshold_m").Double(kFalseFixM);
  w.Key("features_detected").Int(detected_).Key("features_matched").Int(matched_);
  w.Key("matched_ratio").Double(detected_ > 0 ? static_cast<double>(matched_) / detected_ : 0.0, 4);
  w.Key("unaided_final_drift_m").Double(unaided_final_m_, 4);
  w.Key("unaided_max_drift_m").Double(unaided_max_m_, 4);
  w.Key("updates").BeginObject();
  for (int k = 0; k < 4; ++k) {
    w.Key(nav::ToString(static_cast<nav::UpdateKind>(k))).BeginObject();
    w.Key("accepted").Int(counts.accepted[k]).Key("rejected").Int(counts.rejected[k]);
    w.Key("invalid").Int(counts.invalid[k]).EndObject();
  }
  w.EndObject();
  w.Key("time_per_frame_ms").BeginObject();
  const std::pair<const char*, const Times*> modules[] = {{"extraction", &extraction_},
                                                          {"projection", &projection_},
                                                          {"query", &query_},
                                                          {"matching", &matching_},
                                                          {"registration", &registration_},
                                                          {"update", &update_},
                                                          {"total", &total_}};
  for (const auto& [name, times] : modules) {
    w.Key(name).BeginObject().Key("median").Double(times->Median(), 4);
    w.Key("mean").Double(times->Mean(), 4).EndObject();
  }
  w.EndObject();
  w.Key("relative_updates").Bool(context.relative_updates);
  w.EndObject();
  return w.str() + "\n";
}

}  // namespace survey::replay
