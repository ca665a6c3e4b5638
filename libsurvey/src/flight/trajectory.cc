#include "survey/flight/trajectory.h"

#include <algorithm>
#include <cmath>

#include "survey/util/angles.h"
#include "survey/util/error.h"

namespace survey::flight {
namespace {

constexpr double kDegToRad = kPi / 180.0;

double WrapPi(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// One turn: bank sign * phi_p, rolled in over ramp_s, held hold_s, rolled out
// over ramp_s.
struct Turn {
  double sign = 1.0;
  double phi_p_rad = 0.0;
  double ramp_s = 1.0;
  double hold_s = 0.0;
  double duration_s() const { return 2.0 * ramp_s + hold_s; }

  // Bank angle and its rate at time tau into the turn. The roll-in is the
  // cycloidal ramp phi_p * R(tau / ramp_s), R(u) = u - sin(2 pi u) / (2 pi):
  // roll rate and roll acceleration are both continuous (zero at its ends),
  // which keeps a strapdown integration at the IMU rate accurate.
  void Bank(double tau, double* phi, double* phi_dot) const {
    if (tau <= 0.0 || tau >= duration_s()) {
      *phi = 0.0;
      *phi_dot = 0.0;
    } else if (tau < ramp_s) {
      *phi = sign * phi_p_rad * Ramp(tau / ramp_s);
      *phi_dot = sign * phi_p_rad * RampRate(tau / ramp_s) / ramp_s;
    } else if (tau < ramp_s + hold_s) {
      *phi = sign * phi_p_rad;
      *phi_dot = 0.0;
    } else {
      const double u = (tau - ramp_s - hold_s) / ramp_s;
      *phi = sign * phi_p_rad * (1.0 - Ramp(u));
      *phi_dot = -sign * phi_p_rad * RampRate(u) / ramp_s;
    }
  }
  static double Ramp(double u) { return u - std::sin(2.0 * kPi * u) / (2.0 * kPi); }
  static double RampRate(double u) { return 1.0 - std::cos(2.0 * kPi * u); }
};

// A piece of the flight: straight (no turn) or a turn, from start_s.
struct Segment {
  double start_s = 0.0;
  double duration_s = 0.0;
  bool is_turn = false;
  Turn turn;
};

// Heading change of a roll-in (or roll-out) to phi_p over ramp_s, radians
// (Simpson's rule; the trajectory integrates the same rate by RK4).
double RampHeadingChange(double phi_p, double ramp_s, const TrajectoryOptions& o) {
  const int n = 400;
  const double h = ramp_s / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double phi = phi_p * Turn::Ramp(static_cast<double>(i) / n);
    const double wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += wgt * std::tan(phi);
  }
  return o.gravity_mps2 / o.speed_mps * sum * h / 3.0;
}

double RampSeconds(double phi_p, const TrajectoryOptions& o) {
  return std::max(1.0, phi_p / (o.roll_rate_deg_s * kDegToRad));
}

// The turn that changes heading by delta (signed, radians).
Turn DesignTurn(double delta, const TrajectoryOptions& o) {
  Turn t;
  t.sign = delta >= 0.0 ? 1.0 : -1.0;
  const double target = std::abs(delta);
  const double phi_max = o.max_bank_deg * kDegToRad;
  const double full = 2.0 * RampHeadingChange(phi_max, RampSeconds(phi_max, o), o);
  if (full <= target) {
    t.phi_p_rad = phi_max;
    t.ramp_s = RampSeconds(phi_max, o);
    const double rate = o.gravity_mps2 * std::tan(phi_max) / o.speed_mps;
    t.hold_s = (target - full) / rate;
    return t;
  }
  // Too small a turn for the full bank: the peak bank that gives it.
  double lo = 0.0, hi = phi_max;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (2.0 * RampHeadingChange(mid, RampSeconds(mid, o), o) < target ? lo : hi) = mid;
  }
  t.phi_p_rad = 0.5 * (lo + hi);
  t.ramp_s = RampSeconds(t.phi_p_rad, o);
  t.hold_s = 0.0;
  return t;
}

// State integrated in time: heading and horizontal position.
struct State {
  double psi = 0.0;
  double n = 0.0;
  double e = 0.0;
};

class Integrator {
 public:
  Integrator(const std::vector<Segment>* segments, const TrajectoryOptions* o)
      : segments_(segments), o_(o) {}

  void Bank(double t, double* phi, double* phi_dot) const {
    *phi = 0.0;
    *phi_dot = 0.0;
    // Segments are few; the last one that started before t holds it.
    for (auto it = segments_->rbegin(); it != segments_->rend(); ++it) {
      if (it->start_s <= t) {
        if (it->is_turn) it->turn.Bank(t - it->start_s, phi, phi_dot);
        return;
      }
    }
  }
  State Derivative(double t, const State& s) const {
    double phi = 0.0, phi_dot = 0.0;
    Bank(t, &phi, &phi_dot);
    State d;
    d.psi = o_->gravity_mps2 * std::tan(phi) / o_->speed_mps;
    d.n = o_->speed_mps * std::cos(s.psi);
    d.e = o_->speed_mps * std::sin(s.psi);
    return d;
  }
  State Step(double t, const State& s, double h) const {
    auto add = [](const State& a, const State& b, double k) {
      return State{a.psi + k * b.psi, a.n + k * b.n, a.e + k * b.e};
    };
    const State k1 = Derivative(t, s);
    const State k2 = Derivative(t + 0.5 * h, add(s, k1, 0.5 * h));
    const State k3 = Derivative(t + 0.5 * h, add(s, k2, 0.5 * h));
    const State k4 = Derivative(t + h, add(s, k3, h));
    return State{s.psi + h / 6.0 * (k1.psi + 2 * k2.psi + 2 * k3.psi + k4.psi),
                 s.n + h / 6.0 * (k1.n + 2 * k2.n + 2 * k3.n + k4.n),
                 s.e + h / 6.0 * (k1.e + 2 * k2.e + 2 * k3.e + k4.e)};
  }

 private:
  const std::vector<Segment>* segments_;
  const TrajectoryOptions* o_;
};

constexpr int kSubsteps = 4;

// Where a turn ends relative to its start (heading 0 at the origin).
Eigen::Vector2d TurnDisplacement(const Turn& turn, const TrajectoryOptions& o) {
  std::vector<Segment> one = {Segment{0.0, turn.duration_s(), true, turn}};
  Integrator integrator(&one, &o);
  const double h = 1.0 / (o.rate_hz * kSubsteps);
  const int steps = static_cast<int>(std::ceil(turn.duration_s() / h));
  const double step = turn.duration_s() / steps;
  State s;
  for (int i = 0; i < steps; ++i) s = integrator.Step(i * step, s, step);
  return {s.n, s.e};
}

}  // namespace

void TrajectoryOptions::Check() const {
  auto range = [](const char* name, double v, double lo, double hi, bool open_lo) {
    if (!(std::isfinite(v) && (open_lo ? v > lo : v >= lo) && v <= hi)) {
      throw OptionError(
          StrCat(name, " must be in ", open_lo ? "(" : "[", lo, ", ", hi, "], got ", v));
    }
  };
  range("speed_mps", speed_mps, 0.0, 300.0, true);
  range("altitude_agl_m", altitude_agl_m, 10.0, 5000.0, false);
  range("max_bank_deg", max_bank_deg, 0.0, 60.0, true);
  range("roll_rate_deg_s", roll_rate_deg_s, 0.0, 90.0, true);
  range("imu_rate_hz", rate_hz, 10.0, 2000.0, false);
  range("gravity_mps2", gravity_mps2, 9.0, 10.5, false);
  if (!std::isfinite(ground_down_m)) throw OptionError("ground_down_m must be finite");
}

Trajectory Trajectory::Plan(const std::vector<Eigen::Vector2d>& wp, const TrajectoryOptions& o) {
  o.Check();
  if (wp.size() < 2)
    throw InputError(StrCat("a flight needs at least 2 waypoints, got ", wp.size()));
  const size_t n = wp.size();
  std::vector<double> leg_length(n - 1), leg_heading(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d d = wp[i + 1] - wp[i];
    leg_length[i] = d.norm();
    if (!(leg_length[i] >= 1.0)) {
      throw InputError(StrCat(
          "waypoints ", i, " and ", i + 1, " are ", leg_length[i], " m apart (at least 1 m)"));
    }
    leg_heading[i] = std::atan2(d.y(), d.x());
  }
  // Turns at the inner waypoints and how far before/after them they reach.
  std::vector<Turn> turns(n);
  std::vector<double> reach_m(n, 0.0);
  for (size_t j = 1; j + 1 < n; ++j) {
    const double delta = WrapPi(leg_heading[j] - leg_heading[j - 1]);
    if (std::abs(delta) > 175.0 * kDegToRad) {
      throw InputError(StrCat("waypoint ",
                              j,
                              ": the track turns by ",
                              std::abs(delta) / kDegToRad,
                              " degrees (at most 175: fly a racetrack with offset legs)"));
    }
    if (std::abs(delta) < 1e-9) continue;
    turns[j] = DesignTurn(delta, o);
    const Eigen::Vector2d d = TurnDisplacement(turns[j], o);
    // The symmetric turn ends at reach * (u_in + u_out) from its start.
    const double c = 1.0 + std::cos(std::abs(delta));
    const double s = std::sin(std::abs(delta));
    reach_m[j] = (d.x() * c + std::abs(d.y()) * s) / (c * c + s * s);
  }
  std::vector<Segment> segments;
  double t = 0.0;
  for (size_t i = 0; i + 1 < n; ++i) {
    const double straight_m = leg_length[i] - reach_m[i] - reach_m[i + 1];
    if (straight_m < 0.0) {
      throw InputError(StrCat("waypoints ",
                              i,
                              " and ",
                              i + 1,
                              " are ",
                              leg_length[i],
                              " m apart, too close for the turns at them (",
                              reach_m[i] + reach_m[i + 1],
                              " m at ",
                              o.speed_mps,
                              " m/s and up to ",
                              o.max_bank_deg,
                              " degrees of bank)"));
    }
    segments.push_back(Segment{t, straight_m / o.speed_mps, false, Turn{}});
    t += segments.back().duration_s;
    if (i + 2 < n && turns[i + 1].phi_p_rad > 0.0) {
      segments.push_back(Segment{t, turns[i + 1].duration_s(), true, turns[i + 1]});
      t += segments.back().duration_s;
    }
  }
  const double duration = t;

  Trajectory traj;
  traj.options_ = o;
  Integrator integrator(&segments, &o);
  const double dt = 1.0 / o.rate_hz;
  const int count = static_cast<int>(std::floor(duration / dt + 1e-9)) + 1;
  traj.samples_.reserve(count);
  State s;
  s.psi = leg_heading[0];
  s.n = wp[0].x();
  s.e = wp[0].y();
  const double height_down = o.ground_down_m - o.altitude_agl_m;
  const double v = o.speed_mps;
  const double g = o.gravity_mps2;
  for (int k = 0; k < count; ++k) {
    const double tk = k * dt;
    if (k > 0) {
      const double h = dt / kSubsteps;
      for (int i = 0; i < kSubsteps; ++i) s = integrator.Step((k - 1) * dt + i * h, s, h);
    }
    double phi = 0.0, phi_dot = 0.0;
    integrator.Bank(tk, &phi, &phi_dot);
    const double psi_dot = g * std::tan(phi) / v;
    TrajectorySample out;
    out.t_s = tk;
    out.position_ned_m = {s.n, s.e, height_down};
    out.velocity_ned_mps = {v * std::cos(s.psi), v * std::sin(s.psi), 0.0};
    out.roll_rad = phi;
    double yaw = std::fmod(s.psi, 2.0 * kPi);
    if (yaw < 0.0) yaw += 2.0 * kPi;
    out.yaw_rad = yaw;
    out.ned_from_body = Eigen::Quaterniond(Eigen::AngleAxisd(s.psi, Eigen::Vector3d::UnitZ()) *
                                           Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()));
    // ZYX Euler rates with pitch 0: w = (phi', psi' sin(phi), psi' cos(phi)).
    out.angular_rate_radps = {phi_dot, psi_dot * std::sin(phi), psi_dot * std::cos(phi)};
    const Eigen::Vector3d accel_ned(
        -v * std::sin(s.psi) * psi_dot, v * std::cos(s.psi) * psi_dot, 0.0);
    out.specific_force_mps2 =
        out.ned_from_body.conjugate() * (accel_ned - Eigen::Vector3d(0.0, 0.0, g));
    traj.max_roll_deg_ = std::max(traj.max_roll_deg_, std::abs(phi) / kDegToRad);
    traj.samples_.push_back(out);
  }
  return traj;
}

}  // namespace survey::flight
