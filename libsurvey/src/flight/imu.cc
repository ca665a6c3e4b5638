#include "survey/flight/imu.h"

#include <cmath>

#include "survey/util/angles.h"
#include "survey/util/error.h"

#include "random.h"

namespace survey::flight {
namespace {

constexpr double kDegToRad = kPi / 180.0;
constexpr double kG = 9.80665;

}  // namespace

const std::vector<ImuGradeParameter>& ImuGradeParameters() {
  static const std::vector<ImuGradeParameter> parameters = {
      {"accel_noise_density_mps2_per_sqrthz", &ImuGrade::accel_noise_density_mps2_per_sqrthz},
      {"accel_bias_random_walk_mps3_per_sqrthz", &ImuGrade::accel_bias_random_walk_mps3_per_sqrthz},
      {"accel_bias_sigma_mps2", &ImuGrade::accel_bias_sigma_mps2},
      {"accel_scale_factor_sigma_ppm", &ImuGrade::accel_scale_factor_sigma_ppm},
      {"gyro_noise_density_radps_per_sqrthz", &ImuGrade::gyro_noise_density_radps_per_sqrthz},
      {"gyro_bias_random_walk_radps2_per_sqrthz",
       &ImuGrade::gyro_bias_random_walk_radps2_per_sqrthz},
      {"gyro_bias_sigma_radps", &ImuGrade::gyro_bias_sigma_radps},
      {"gyro_scale_factor_sigma_ppm", &ImuGrade::gyro_scale_factor_sigma_ppm},
      {"baro_noise_sigma_m", &ImuGrade::baro_noise_sigma_m},
      {"baro_bias_sigma_m", &ImuGrade::baro_bias_sigma_m},
      {"baro_bias_random_walk_m_per_sqrts", &ImuGrade::baro_bias_random_walk_m_per_sqrts},
  };
  return parameters;
}

void ImuGrade::Check() const {
  for (const ImuGradeParameter& p : ImuGradeParameters()) {
    const double value = this->*p.member;
    if (!(std::isfinite(value) && value >= 0.0)) {
      throw OptionError(StrCat("imu ", p.name, " must be finite and >= 0, got ", value));
    }
  }
}

std::vector<std::string> ImuGrade::PresetNames() {
  return {"consumer-mems", "tactical", "perfect"};
}

ImuGrade ImuGrade::Preset(const std::string& name) {
  ImuGrade g;
  g.name = name;
  if (name == "consumer-mems") {
    // White noise and bias random walk: the EuRoC ADIS16448 values of the
    // Kalibr / OpenVINS configurations (kalibr_imu_chain.yaml; FACTS.md),
    // already inflated over the datasheet for unmodelled effects.
    g.gyro_noise_density_radps_per_sqrthz = 1.6968e-4;
    g.gyro_bias_random_walk_radps2_per_sqrthz = 1.9393e-5;
    g.accel_noise_density_mps2_per_sqrthz = 2.0e-3;
    g.accel_bias_random_walk_mps3_per_sqrthz = 3.0e-3;
    // Turn-on bias and scale factor: chosen as typical of a consumer MEMS
    // part after a factory calibration (not from one datasheet): 0.1 deg/s
    // and 5 mg bias, 0.1% scale factor.
    g.gyro_bias_sigma_radps = 0.1 * kDegToRad;
    g.accel_bias_sigma_mps2 = 5e-3 * kG;
    g.gyro_scale_factor_sigma_ppm = 1000.0;
    g.accel_scale_factor_sigma_ppm = 1000.0;
    // A MEMS barometer (chosen): 0.5 m white, 2 m turn-on offset (the
    // day's pressure at sea level is unknown without GNSS), slow drift.
    g.baro_noise_sigma_m = 0.5;
    g.baro_bias_sigma_m = 2.0;
    g.baro_bias_random_walk_m_per_sqrts = 0.02;
  } else if (name == "tactical") {
    // An HG1700-class tactical unit (approximate public figures of that
    // class, not one datasheet): gyro ARW 0.125 deg/sqrt(h), bias 1 deg/h,
    // in-run stability about 0.1 deg/h; accel VRW 0.0065 m/s/sqrt(h)...
    // 0.03 m/s/sqrt(h), bias 1 mg; scale factors 150 and 300 ppm.
    g.gyro_noise_density_radps_per_sqrthz =
        0.125 * kDegToRad / 60.0;  // deg/sqrt(h) -> rad/s/sqrt(Hz)
    g.gyro_bias_random_walk_radps2_per_sqrthz = 0.1 * kDegToRad / 3600.0 / 60.0;
    g.gyro_bias_sigma_radps = 1.0 * kDegToRad / 3600.0;
    g.gyro_scale_factor_sigma_ppm = 150.0;
    g.accel_noise_density_mps2_per_sqrthz = 0.03 / 60.0;  // m/s/sqrt(h) -> m/s^2/sqrt(Hz)
    g.accel_bias_random_walk_mps3_per_sqrthz = 1e-5;
    g.accel_bias_sigma_mps2 = 1e-3 * kG;
    g.accel_scale_factor_sigma_ppm = 300.0;
    g.baro_noise_sigma_m = 0.3;
    g.baro_bias_sigma_m = 2.0;
    g.baro_bias_random_walk_m_per_sqrts = 0.01;
  } else if (name == "perfect") {
    // every parameter zero
  } else {
    std::string names;
    for (const auto& n : PresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw OptionError(StrCat("unknown IMU preset \"", name, "\" (presets: ", names, ")"));
  }
  return g;
}

ImuSimulator::ImuSimulator(const ImuGrade& grade, double rate_hz, uint64_t seed)
    : grade_(grade), rate_hz_(rate_hz), state_(seed ^ 0x494d55u) {
  grade_.Check();
  if (!(rate_hz > 0.0 && rate_hz <= 10000.0)) {
    throw OptionError(StrCat("imu_rate_hz must be in (0, 10000], got ", rate_hz));
  }
  // Turn-on draws, in a fixed order.
  for (int i = 0; i < 3; ++i) accel_scale_ppm_[i] = grade_.accel_scale_factor_sigma_ppm * Normal();
  for (int i = 0; i < 3; ++i) gyro_scale_ppm_[i] = grade_.gyro_scale_factor_sigma_ppm * Normal();
  for (int i = 0; i < 3; ++i) bias_.accel_bias_mps2[i] = grade_.accel_bias_sigma_mps2 * Normal();
  for (int i = 0; i < 3; ++i) bias_.gyro_bias_radps[i] = grade_.gyro_bias_sigma_radps * Normal();
  bias_.baro_bias_m = grade_.baro_bias_sigma_m * Normal();
  last_ = bias_;
}

double ImuSimulator::Normal() {
  internal::NormalState s{state_, has_spare_, spare_};
  const double v = internal::NextNormal(&s);
  state_ = s.state;
  has_spare_ = s.has_spare;
  spare_ = s.spare;
  return v;
}

ImuSample ImuSimulator::Measure(double t_s,
                                const Eigen::Vector3d& specific_force_mps2,
                                const Eigen::Vector3d& angular_rate_radps,
                                double height_m) {
  const double dt = 1.0 / rate_hz_;
  const double sqrt_rate = std::sqrt(rate_hz_);
  const double sqrt_dt = std::sqrt(dt);
  ImuSample s;
  s.t_s = t_s;
  bias_.t_s = t_s;
  last_ = bias_;
  for (int i = 0; i < 3; ++i) {
    s.accel_mps2[i] = (1.0 + 1e-6 * accel_scale_ppm_[i]) * specific_force_mps2[i] +
                      bias_.accel_bias_mps2[i] +
                      grade_.accel_noise_density_mps2_per_sqrthz * sqrt_rate * Normal();
  }
  for (int i = 0; i < 3; ++i) {
    s.gyro_radps[i] = (1.0 + 1e-6 * gyro_scale_ppm_[i]) * angular_rate_radps[i] +
                      bias_.gyro_bias_radps[i] +
                      grade_.gyro_noise_density_radps_per_sqrthz * sqrt_rate * Normal();
  }
  s.baro_height_m = height_m + bias_.baro_bias_m + grade_.baro_noise_sigma_m * Normal();
  // The biases of the next sample.
  for (int i = 0; i < 3; ++i) {
    bias_.accel_bias_mps2[i] += grade_.accel_bias_random_walk_mps3_per_sqrthz * sqrt_dt * Normal();
  }
  for (int i = 0; i < 3; ++i) {
    bias_.gyro_bias_radps[i] += grade_.gyro_bias_random_walk_radps2_per_sqrthz * sqrt_dt * Normal();
  }
  bias_.baro_bias_m += grade_.baro_bias_random_walk_m_per_sqrts * sqrt_dt * Normal();
  return s;
}

}  // namespace survey::flight
