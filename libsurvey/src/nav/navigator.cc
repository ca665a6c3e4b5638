// The loop and the registration of navigator.h; the filter's equations are in
// filter.h.
#include "survey/nav/navigator.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>

#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::nav {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Road centreline points every `spacing_m` along each road.
std::vector<Eigen::Vector2d> SampleRoads(const std::vector<GroundRoad>& roads, double spacing_m) {
  std::vector<Eigen::Vector2d> samples;
  for (const GroundRoad& road : roads) {
    const auto& c = road.centreline_ne_m;
    if (c.size() < 2) continue;
    double next = 0.5 * spacing_m, walked = 0.0;
    for (size_t i = 1; i < c.size(); ++i) {
      const Eigen::Vector2d seg = c[i] - c[i - 1];
      const double len = seg.norm();
      while (len > 0.0 && next <= walked + len) {
        samples.push_back(c[i - 1] + seg * ((next - walked) / len));
        next += spacing_m;
      }
      walked += len;
    }
  }
  return samples;
}

struct Segment {
  Eigen::Vector2d a, b;
};

std::vector<Segment> Segments(const std::vector<GroundRoad>& roads) {
  std::vector<Segment> segments;
  for (const GroundRoad& road : roads) {
    for (size_t i = 1; i < road.centreline_ne_m.size(); ++i) {
      if ((road.centreline_ne_m[i] - road.centreline_ne_m[i - 1]).squaredNorm() > 1e-12) {
        segments.push_back({road.centreline_ne_m[i - 1], road.centreline_ne_m[i]});
      }
    }
  }
  return segments;
}

EstimateRow Row(const ErrorStateEkf& ekf) {
  EstimateRow row;
  row.state = ekf.state();
  const Matrix15d& p = ekf.covariance();
  row.position_sigma_m = p.diagonal().segment<3>(kErrP).cwiseMax(0.0).cwiseSqrt();
  double heading = ekf.HeadingRad() * kDegPerRad;
  if (heading < 0.0) heading += 360.0;
  row.heading_deg = heading;
  row.heading_sigma_deg = std::sqrt(std::max(0.0, p(kErrTheta + 2, kErrTheta + 2))) * kDegPerRad;
  row.sigma = p.diagonal().cwiseMax(0.0).cwiseSqrt();
  return row;
}

}  // namespace

void RegistrationOptions::Check() const {
  if (!(gate_m > 0.0 && gate_m <= 50.0))
    throw OptionError("registration gate_m must be in (0, 50]");
  if (!(sample_spacing_m >= 0.5 && sample_spacing_m <= 100.0)) {
    throw OptionError("registration sample_spacing_m must be in [0.5, 100]");
  }
  if (!(point_sigma_m > 0.0 && point_sigma_m <= 10.0)) {
    throw OptionError("registration point_sigma_m must be in (0, 10]");
  }
  if (min_pairs < 1) throw OptionError("registration min_pairs must be >= 1");
  if (!(max_sigma_m > 0.0)) throw OptionError("registration max_sigma_m must be > 0");
  if (!(floor_sigma_m >= 0.0 && floor_sigma_m <= 10.0)) {
    throw OptionError("registration floor_sigma_m must be in [0, 10]");
  }
}

void NavigatorOptions::Check() const {
  filter.Check();
  matcher.Check();
  grid.Check();
  registration.Check();
  if (!(baro_period_s > 0.0)) throw OptionError("navigator baro_period_s must be > 0");
  if (relative_baseline_frames < 1 || relative_baseline_frames > 50) {
    throw OptionError("navigator relative_baseline_frames must be in [1, 50]");
  }
  if (!(baro_sigma_m > 0.0)) throw OptionError("navigator baro_sigma_m must be > 0");
  if (!(fix_correlation_s >= 0.0 && fix_correlation_s <= 600.0)) {
    throw OptionError("navigator fix_correlation_s must be in [0, 600]");
  }
  if (!(fix_correlation_weight >= 0.0 && fix_correlation_weight <= 10.0)) {
    throw OptionError("navigator fix_correlation_weight must be in [0, 10]");
  }
  if (!(fix_white_fraction > 0.0 && fix_white_fraction <= 1.0)) {
    throw OptionError("navigator fix_white_fraction must be in (0, 1]");
  }
  if (!(fix_shift_sigma_m >= 0.0 && fix_shift_sigma_m <= 100.0)) {
    throw OptionError("navigator fix_shift_sigma_m must be in [0, 100]");
  }
}

Registration RegisterGroundFeatures(const GroundFeatures& previous,
                                    const GroundFeatures& current,
                                    const RegistrationOptions& options,
                                    const Eigen::Vector2d& initial_shift_ne_m) {
  Registration out;
  const std::vector<Eigen::Vector2d> samples =
      SampleRoads(previous.roads, options.sample_spacing_m);
  const std::vector<Segment> segments = Segments(current.roads);
  const double w = 1.0 / (options.point_sigma_m * options.point_sigma_m);
  Eigen::Vector2d t = initial_shift_ne_m;
  Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
  double chi2 = 0.0;
  int residuals = 0;
  for (int iteration = 0; iteration < 6; ++iteration) {
    // The last iterations associate within 3 point sigmas only: a road
    // sample taken by a neighbouring road or an intersection by its
    // neighbour within gate_m is dropped once the shift has converged.
    const double g =
        iteration < 3 ? options.gate_m : std::min(options.gate_m, 3.0 * options.point_sigma_m);
    const double gate2 = g * g;
    info.setZero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    chi2 = 0.0;
    residuals = 0;
    out.pairs = 0;
    out.centroid_ne_m.setZero();
    for (const GroundIntersection& p : previous.intersections) {
      const Eigen::Vector2d moved = p.position_ne_m + t;
      double best = gate2;
      const GroundIntersection* match = nullptr;
      for (const GroundIntersection& q : current.intersections) {
        const double d2 = (q.position_ne_m - moved).squaredNorm();
        if (d2 < best && q.n_branches() == p.n_branches()) best = d2, match = &q;
      }
      if (match == nullptr) continue;
      const Eigen::Vector2d r = match->position_ne_m - moved;
      info += w * Eigen::Matrix2d::Identity();
      b += w * r;
      chi2 += w * r.squaredNorm();
      residuals += 2;
      ++out.pairs;
      out.centroid_ne_m += p.position_ne_m;
    }
    for (const Eigen::Vector2d& s : samples) {
      const Eigen::Vector2d moved = s + t;
      double best = gate2;
      Eigen::Vector2d foot = Eigen::Vector2d::Zero(), dir = Eigen::Vector2d::UnitX();
      for (const Segment& seg : segments) {
        const Eigen::Vector2d ab = seg.b - seg.a;
        const double u = std::clamp((moved - seg.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const Eigen::Vector2d q = seg.a + u * ab;
        const double d2 = (q - moved).squaredNorm();
        if (d2 < best) best = d2, foot = q, dir = ab;
      }
      if (best >= gate2) continue;
      const Eigen::Vector2d n = Eigen::Vector2d(-dir.y(), dir.x()).normalized();
      const double r = n.dot(foot - moved);
      info += w * n * n.transpose();
      b += w * r * n;
      chi2 += w * r * r;
      residuals += 1;
      ++out.pairs;
      out.centroid_ne_m += s;
    }
    if (out.pairs < options.min_pairs) return out;
    out.centroid_ne_m /= out.pairs;
    // Pseudo-inverse: an unconstrained direction (a straight road) moves no
    // shift along it.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(info);
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    for (int i = 0; i < 2; ++i) {
      const double lambda = eig.eigenvalues()(i);
      if (lambda > 1e-6 * eig.eigenvalues()(1) && lambda > 0.0) {
        const Eigen::Vector2d e = eig.eigenvectors().col(i);
        step += e * (e.dot(b) / lambda);
      }
    }
    t += step;
    if (step.norm() < 1e-3) break;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(info);
  // Scatter beyond the assumed sigma widens the covariance (never narrows it).
  const int redundancy = residuals - 2;
  const double scale = redundancy > 0 ? std::max(1.0, chi2 / redundancy) : 1.0;
  const double max_info = 1.0 / (options.max_sigma_m * options.max_sigma_m);
  const Eigen::Vector2d lambda = eig.eigenvalues() / scale;
  // The part of the error common to all pairs (the frames' projection and
  // extraction errors do not average out over samples): floor_sigma_m added
  // in quadrature.
  const double floor2 = options.floor_sigma_m * options.floor_sigma_m;
  if (lambda(0) >= max_info) {
    out.ok = true;
    out.dof = 2;
    out.shift_ne_m = t;
    out.covariance_m2 = info.inverse() * scale + floor2 * Eigen::Matrix2d::Identity();
  } else if (lambda(1) >= max_info) {
    out.ok = true;
    out.dof = 1;
    out.direction_ne = eig.eigenvectors().col(1);
    out.shift_ne_m = out.direction_ne * out.direction_ne.dot(t);
    out.variance_m2 = 1.0 / lambda(1) + floor2;
  }
  return out;
}

std::string FrameLog::Outcome() const {
  if (has_fix) return ToString(fix_update.status);
  switch (match_status) {
    case MatchStatus::kFix:
      return reason.empty() ? "fix" : reason;
    case MatchStatus::kNoFeatures:
      return "no_features";
    case MatchStatus::kNoCandidates:
      return "no_candidates";
    case MatchStatus::kAmbiguous:
      return "ambiguous";
    case MatchStatus::kInconsistent:
      return "inconsistent";
  }
  return "?";
}

struct Navigator::Impl {
  Impl(const store::Store& store,
       const geo::LocalNed& frame,
       const classify::Model& model,
       const geo::PinholeCamera& camera,
       double ground_down,
       const NominalState& initial,
       const Matrix15d& initial_covariance,
       const NavigatorOptions& navigator_options)
      : options(navigator_options),
        ground_down_m(ground_down),
        aided(options.filter, initial, initial_covariance),
        unaided(options.filter, initial, initial_covariance),
        extractor(model, options.extract, camera, options.grid),
        matcher(store, frame, options.matcher) {}

  NavigatorOptions options;
  double ground_down_m;
  ErrorStateEkf aided;
  ErrorStateEkf unaided;
  FrameFeatureExtractor extractor;
  Matcher matcher;
  double last_baro_s = -std::numeric_limits<double>::infinity();
  // The anchor frame of the next relative update (navigator.h).
  bool have_anchor = false;
  int frames_since_anchor = 0;
  GroundFeatures anchor;
  Eigen::Vector2d anchor_projection_ne = Eigen::Vector2d::Zero();
  ProjectionPose anchor_pose;  // the anchor's projection pose (relative_clone)
  double anchor_time_s = 0.0;
  Eigen::Vector2d integrated_since_anchor_ne = Eigen::Vector2d::Zero();
  bool heading_fused_since_anchor = false;
  // Fused fixes of the last fix_correlation_s: time and map ids (empty for
  // roads-only fixes).
  struct RecentFix {
    double time_s;
    std::vector<int64_t> ids;
  };
  std::deque<RecentFix> recent_fixes;
  // k of fix_correlation_s for a fix at `time_s` with these pairs.
  int Repeats(double time_s, const std::vector<MatchedPair>& pairs) {
    while (!recent_fixes.empty() &&
           recent_fixes.front().time_s < time_s - options.fix_correlation_s - 1e-9)
      recent_fixes.pop_front();
    std::vector<int64_t> ids;
    for (const MatchedPair& p : pairs)
      if (p.map_id != 0) ids.push_back(p.map_id);
    int k = 0;
    for (const RecentFix& r : recent_fixes) {
      bool shared = ids.empty() && r.ids.empty();
      for (int64_t id : ids)
        shared = shared || std::find(r.ids.begin(), r.ids.end(), id) != r.ids.end();
      if (shared) ++k;
    }
    return k;
  }
  // The last fix fused with the fix bias model: its map ids and f.
  bool have_bias_fix = false;
  std::vector<int64_t> bias_fix_ids;
  double bias_fix_f_m2 = 0.0;
  // The bias step of navigator.h for `fix` on `pairs` after the last one.
  FixBiasStep BiasStep(const PositionFix& fix, const std::vector<MatchedPair>& pairs) const {
    const double white = options.fix_white_fraction;
    const double g2 = options.fix_shift_sigma_m * options.fix_shift_sigma_m;
    const Eigen::Matrix2d cov =
        fix.dof == 2 ? fix.covariance_ne_m2
                     : Eigen::Matrix2d(fix.variance_m2 * Eigen::Matrix2d::Identity());
    const double f = (1.0 - white) * 0.5 * cov.trace();
    FixBiasStep step;
    step.bias_covariance_ne_m2 = g2 * Eigen::Matrix2d::Identity() + (1.0 - white) * cov;
    step.white_covariance_ne_m2 = white * cov;
    const double heading_var = std::pow(fix.heading_sigma_deg * kRadPerDeg, 2);
    step.bias_variance_heading_rad2 = (1.0 - white) * heading_var;
    step.white_variance_heading_rad2 = white * heading_var;
    if (have_bias_fix) {
      const std::vector<int64_t> ids = MapIds(pairs);
      double overlap = 0.0;
      if (ids.empty() || bias_fix_ids.empty()) {
        overlap = ids.empty() && bias_fix_ids.empty() ? 1.0 : 0.0;
      } else {
        int shared = 0;
        for (int64_t id : ids)
          shared += std::find(bias_fix_ids.begin(), bias_fix_ids.end(), id) != bias_fix_ids.end();
        overlap = shared / std::sqrt(static_cast<double>(ids.size() * bias_fix_ids.size()));
      }
      const double rho = (g2 + std::sqrt(f * bias_fix_f_m2) * overlap) /
                         std::sqrt((g2 + f) * (g2 + bias_fix_f_m2));
      step.correlation_ne = std::clamp(rho, 0.0, 1.0);
      step.correlation_heading = std::clamp(overlap, 0.0, 1.0);
    }
    return step;
  }
  void RememberBiasFix(const PositionFix& fix, const std::vector<MatchedPair>& pairs) {
    have_bias_fix = true;
    bias_fix_ids = MapIds(pairs);
    const double trace = fix.dof == 2 ? fix.covariance_ne_m2.trace() : 2.0 * fix.variance_m2;
    bias_fix_f_m2 = (1.0 - options.fix_white_fraction) * 0.5 * trace;
  }
  static std::vector<int64_t> MapIds(const std::vector<MatchedPair>& pairs) {
    std::vector<int64_t> ids;
    for (const MatchedPair& p : pairs)
      if (p.map_id != 0) ids.push_back(p.map_id);
    return ids;
  }
  void Remember(double time_s, const std::vector<MatchedPair>& pairs) {
    RecentFix r{time_s, {}};
    for (const MatchedPair& p : pairs)
      if (p.map_id != 0) r.ids.push_back(p.map_id);
    recent_fixes.push_back(std::move(r));
  }
};

Navigator::Navigator(const store::Store& store,
                     const geo::LocalNed& frame,
                     const classify::Model& model,
                     const geo::PinholeCamera& camera,
                     double ground_down_m,
                     const NominalState& initial,
                     const Matrix15d& initial_covariance,
                     const NavigatorOptions& options) {
  options.Check();
  impl_ = std::make_unique<Impl>(
      store, frame, model, camera, ground_down_m, initial, initial_covariance, options);
}

Navigator::~Navigator() = default;

void Navigator::AddImu(const ImuSample& sample, double baro_down_m) {
  const NominalState before = impl_->aided.state();
  impl_->aided.Propagate(sample);
  const NominalState& after = impl_->aided.state();
  impl_->integrated_since_anchor_ne +=
      0.5 * (before.velocity_ned_mps + after.velocity_ned_mps).head<2>() *
      (after.time_s - before.time_s);
  impl_->unaided.Propagate(sample);
  if (sample.time_s - impl_->last_baro_s >= impl_->options.baro_period_s - 1e-9) {
    impl_->last_baro_s = sample.time_s;
    impl_->aided.UpdateHeight(baro_down_m, impl_->options.baro_sigma_m);
    impl_->unaided.UpdateHeight(baro_down_m, impl_->options.baro_sigma_m);
  }
}

FrameLog Navigator::AddFrame(int index, const raster::Image& frame) {
  Impl& m = *impl_;
  FrameLog log;
  log.index = index;
  const NominalState predicted = m.aided.state();
  log.time_s = predicted.time_s;
  log.predicted_ne_m = predicted.position_ned_m.head<2>();
  const geo::CameraPose pose =
      geo::CameraPoseFromBody(predicted.position_ned_m, predicted.ned_from_body);

  FrameTimes frame_times;
  const GroundFeatures features =
      m.extractor.Extract(frame, predicted.time_s, pose, m.ground_down_m, &frame_times);
  log.times.extraction_ms = frame_times.extraction.total_ms();
  log.times.projection_ms = frame_times.projection_ms;
  log.detected = static_cast<int>(features.intersections.size() + features.roads.size());

  bool heading_fused = false;
  if (m.options.absolute_updates) {
    const Matrix15d& p = m.aided.covariance();
    auto start = Clock::now();
    const double heading_sigma_deg =
        std::sqrt(std::max(0.0, p(kErrTheta + 2, kErrTheta + 2))) * kDegPerRad;
    MatchResult match = m.matcher.Match(
        features, log.predicted_ne_m, p.block<2, 2>(kErrP, kErrP), heading_sigma_deg);
    log.times.matching_ms = MsSince(start);
    log.times.query_ms = match.query_ms;
    log.detected = match.detected;
    log.matched = match.matched;
    log.thread = match.thread;
    log.match_status = match.status;
    log.reason = match.reason;
    log.region_queries = static_cast<int>(m.matcher.region_queries());
    if (match.status == MatchStatus::kFix && match.thread == MatchThread::kSpline &&
        !m.options.spline_fixes) {
      log.reason = "spline_fix_off";
      log.matched = 0;
    } else if (match.status == MatchStatus::kFix) {
      log.has_fix = true;
      log.fix = match.fix;
      log.pairs = std::move(match.pairs);
      start = Clock::now();
      // The tilt term's lever: the matched frame features' centroid from the
      // nadir point the frame was projected from.
      Eigen::Vector2d tilt_lever = Eigen::Vector2d::Zero();
      if (!log.pairs.empty()) {
        for (const MatchedPair& pair : log.pairs) tilt_lever += pair.frame_ne_m;
        tilt_lever = tilt_lever / static_cast<double>(log.pairs.size()) - log.predicted_ne_m;
      }
      if (m.options.fix_bias) {
        const FixBiasStep step = m.BiasStep(log.fix, log.pairs);
        log.fix_update = m.aided.UpdatePositionBiased(
            log.fix, m.ground_down_m, step, &log.heading_update, tilt_lever);
        if (log.fix_update.accepted()) m.RememberBiasFix(log.fix, log.pairs);
      } else {
        if (m.options.fix_correlation_s > 0.0) {
          log.fix_repeats = m.Repeats(predicted.time_s, log.pairs);
          const double inflate = 1.0 + m.options.fix_correlation_weight * log.fix_repeats;
          log.fix.covariance_ne_m2 *= inflate;
          log.fix.variance_m2 *= inflate;
          log.fix.heading_sigma_deg *= std::sqrt(inflate);
        }
        log.fix_update =
            m.aided.UpdatePosition(log.fix, m.ground_down_m, &log.heading_update, tilt_lever);
        if (log.fix_update.accepted() && m.options.fix_correlation_s > 0.0)
          m.Remember(predicted.time_s, log.pairs);
      }
      log.times.update_ms += MsSince(start);
      heading_fused = log.heading_update.accepted();
      if (!log.fix_update.accepted()) log.matched = 0;  // not fused
    }
  }

  m.heading_fused_since_anchor = m.heading_fused_since_anchor || heading_fused;
  bool anchor_here = !m.have_anchor;
  if (m.options.relative_updates && m.have_anchor &&
      ++m.frames_since_anchor >= m.options.relative_baseline_frames) {
    const double dt = predicted.time_s - m.anchor_time_s;
    const bool cloned = m.options.relative_clone;
    ProjectionPose current{predicted.position_ned_m, predicted.ned_from_body};
    if ((cloned || !m.heading_fused_since_anchor) && dt > 1e-3) {
      auto start = Clock::now();
      const Eigen::Vector2d initial =
          cloned ? m.aided.PredictedShift(m.anchor_pose, current, m.ground_down_m)
                 : Eigen::Vector2d::Zero();
      log.registration =
          RegisterGroundFeatures(m.anchor, features, m.options.registration, initial);
      log.times.registration_ms = MsSince(start);
      if (log.registration.ok && cloned) {
        start = Clock::now();
        // The levers of the registered features in each frame.
        const Registration& r = log.registration;
        m.anchor_pose.lever_ne_m = r.centroid_ne_m - m.anchor_projection_ne;
        current.lever_ne_m = r.centroid_ne_m + r.shift_ne_m - log.predicted_ne_m;
        log.displacement_ne_m =
            log.predicted_ne_m - m.anchor_projection_ne - log.registration.shift_ne_m;
        log.anchor_time_s = m.anchor_time_s;
        const Registration& g = log.registration;
        log.velocity_update =
            g.dof == 2 ? m.aided.UpdateShift2(
                             g.shift_ne_m, g.covariance_m2, m.anchor_pose, current, m.ground_down_m)
                       : m.aided.UpdateShift1(g.direction_ne,
                                              g.direction_ne.dot(g.shift_ne_m),
                                              g.variance_m2,
                                              m.anchor_pose,
                                              current,
                                              m.ground_down_m);
        log.times.update_ms += MsSince(start);
      } else if (log.registration.ok) {
        start = Clock::now();
        // d = (p_k - p_A) - t, against the filter's integrated velocity D.
        const Eigen::Vector2d d =
            log.predicted_ne_m - m.anchor_projection_ne - log.registration.shift_ne_m;
        log.displacement_ne_m = d;
        log.anchor_time_s = m.anchor_time_s;
        const Eigen::Vector2d velocity_error = (d - m.integrated_since_anchor_ne) / dt;
        // The predicted velocity (before this frame's fix), the one D was
        // integrated from.
        const Eigen::Vector2d v = predicted.velocity_ned_mps.head<2>();
        if (log.registration.dof == 2) {
          log.velocity_update = m.aided.UpdateVelocity2(v + velocity_error,
                                                        log.registration.covariance_m2 / (dt * dt));
        } else {
          const Eigen::Vector2d u = log.registration.direction_ne;
          log.velocity_update = m.aided.UpdateVelocity1(
              u, u.dot(v + velocity_error), log.registration.variance_m2 / (dt * dt));
        }
        log.times.update_ms += MsSince(start);
      }
    }
    // Each frame in one pair only: consecutive pairs sharing a frame would
    // have correlated errors (the shared frame's extraction noise enters both
    // with opposite signs).
    m.have_anchor = false;
    m.aided.DropAnchorClone();
  } else if (!m.have_anchor) {
    anchor_here = true;
  }
  if (anchor_here) {
    m.have_anchor = true;
    m.frames_since_anchor = 0;
    m.anchor = features;
    m.anchor_projection_ne = log.predicted_ne_m;
    m.anchor_time_s = predicted.time_s;
    m.heading_fused_since_anchor = heading_fused;
    m.anchor_pose = ProjectionPose{predicted.position_ned_m, predicted.ned_from_body};
    if (m.options.relative_updates && m.options.relative_clone) m.aided.CloneAnchorPose();
  }
  // D integrates the velocity from the anchor's time on (AddImu).
  if (anchor_here) m.integrated_since_anchor_ne.setZero();
  log.aided = Row(m.aided);
  log.unaided = Row(m.unaided);
  return log;
}

EstimateRow Navigator::Aided() const { return Row(impl_->aided); }
EstimateRow Navigator::Unaided() const { return Row(impl_->unaided); }
const ErrorStateEkf& Navigator::aided_filter() const { return impl_->aided; }
const ErrorStateEkf& Navigator::unaided_filter() const { return impl_->unaided; }

}  // namespace survey::nav
