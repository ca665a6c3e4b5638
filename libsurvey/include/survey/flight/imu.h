// The simulated inertial measurement unit and barometer.
//
// Measurement model, per axis, at the IMU rate f (period dt = 1 / f):
//   accel  = (1 + s_a) * f_true + b_a + n_a     (body FRD specific force, m/s^2)
//   gyro   = (1 + s_g) * w_true + b_g + n_g     (body FRD angular rate, rad/s)
//   baro   = h_true + b_h + n_h                 (height, m; see trajectory.h)
// with
//   s       scale-factor error, drawn once per axis from N(0, sigma_ppm * 1e-6);
//   b(0)    turn-on bias, drawn once per axis from N(0, bias_sigma);
//   b       then a random walk: b(k+1) = b(k) + q * sqrt(dt) * N(0, 1), q the
//           bias random walk density (continuous time, Kalibr/OpenVINS
//           convention: units per second per sqrt(Hz));
//   n       white noise, each sample N(0, density * sqrt(f)) for the noise
//           density (continuous time, units per sqrt(Hz)).
// The sample at t_k uses the bias b(k): the first sample has the turn-on bias.
// Everything is drawn from one seeded generator in a fixed order, so the same
// grade, rate, seed and truth give the same bytes on every platform
// (SplitMix64 + Box-Muller, no std:: distributions).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace survey::flight {

// The noise parameters of an IMU and barometer. All >= 0 and finite.
struct ImuGrade {
  std::string name = "custom";  // a preset's name, or "custom"
  double accel_noise_density_mps2_per_sqrthz = 0.0;
  double accel_bias_random_walk_mps3_per_sqrthz = 0.0;
  double accel_bias_sigma_mps2 = 0.0;  // turn-on bias
  double accel_scale_factor_sigma_ppm = 0.0;
  double gyro_noise_density_radps_per_sqrthz = 0.0;
  double gyro_bias_random_walk_radps2_per_sqrthz = 0.0;
  double gyro_bias_sigma_radps = 0.0;  // turn-on bias
  double gyro_scale_factor_sigma_ppm = 0.0;
  double baro_noise_sigma_m = 0.0;  // white, per sample
  double baro_bias_sigma_m = 0.0;   // turn-on bias
  double baro_bias_random_walk_m_per_sqrts = 0.0;

  // Throws OptionError naming the first parameter that is negative or not
  // finite.
  void Check() const;

  // Presets (numbers and sources in imu.cc and the README):
  //   "consumer-mems": the EuRoC ADIS16448 densities of the Kalibr/OpenVINS
  //     configurations (already inflated over the datasheet); turn-on biases
  //     0.1 deg/s and 5 mg, scale factors 1000 ppm (chosen, typical of a
  //     calibrated consumer part); barometer 0.5 m noise, 2 m offset.
  //   "tactical": an HG1700-class tactical-grade unit (approximate figures
  //     of the class: 0.125 deg/sqrt(h), 1 deg/h, 1 mg; imu.cc).
  //   "perfect": every parameter zero (tests, the noiseless reference).
  // Throws OptionError listing the names for an unknown one.
  static ImuGrade Preset(const std::string& name);
  static std::vector<std::string> PresetNames();
};

// The grade's numeric parameters by name (the struct's field names, as the
// plan's "imu" object and flight.json's "imu_grade" spell them), in order.
struct ImuGradeParameter {
  const char* name;
  double ImuGrade::*member;
};
const std::vector<ImuGradeParameter>& ImuGradeParameters();

struct ImuSample {
  double t_s = 0.0;
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, body FRD
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  // angular rate, body FRD
  double baro_height_m = 0.0;
};

// The error state of the sensor at one sample (truth for the filter's NEES).
struct ImuErrors {
  double t_s = 0.0;
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
  double baro_bias_m = 0.0;
};

// Generates measurements sample by sample. Not thread-safe.
class ImuSimulator {
 public:
  // Throws OptionError if the grade is invalid or rate_hz not in (0, 10000].
  ImuSimulator(const ImuGrade& grade, double rate_hz, uint64_t seed);

  // The measurement at t_s of the true specific force and angular rate (body
  // FRD) and true height; then advances the biases by one period. Call once
  // per sample, in time order, at the rate given to the constructor.
  ImuSample Measure(double t_s,
                    const Eigen::Vector3d& specific_force_mps2,
                    const Eigen::Vector3d& angular_rate_radps,
                    double height_m);

  // The biases the last Measure() used (before that call: the turn-on ones).
  const ImuErrors& errors() const { return last_; }
  // The scale-factor errors drawn at turn-on, ppm per axis.
  const Eigen::Vector3d& accel_scale_factor_ppm() const { return accel_scale_ppm_; }
  const Eigen::Vector3d& gyro_scale_factor_ppm() const { return gyro_scale_ppm_; }

 private:
  double Normal();

  ImuGrade grade_;
  double rate_hz_ = 0.0;
  uint64_t state_ = 0;
  bool has_spare_ = false;
  double spare_ = 0.0;
  Eigen::Vector3d accel_scale_ppm_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_scale_ppm_ = Eigen::Vector3d::Zero();
  ImuErrors bias_;  // the biases of the next sample
  ImuErrors last_;
};

}  // namespace survey::flight
