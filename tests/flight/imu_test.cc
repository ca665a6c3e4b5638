#include "survey/flight/imu.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "survey/util/error.h"

namespace survey::flight {
namespace {

// Overlapping-free Allan deviation of a series at cluster size m samples.
double AllanDeviation(const std::vector<double>& x, size_t m) {
  std::vector<double> means;
  for (size_t i = 0; i + m <= x.size(); i += m) {
    double sum = 0.0;
    for (size_t k = i; k < i + m; ++k) sum += x[k];
    means.push_back(sum / m);
  }
  double sum = 0.0;
  for (size_t i = 0; i + 1 < means.size(); ++i) sum += std::pow(means[i + 1] - means[i], 2);
  return std::sqrt(0.5 * sum / (means.size() - 1));
}

constexpr double kRateHz = 100.0;

// Gyro x and accel z readings of a sensor at rest with only the given grade.
void Record(const ImuGrade& grade,
            size_t n,
            std::vector<double>* gyro,
            std::vector<double>* accel,
            std::vector<double>* baro = nullptr) {
  ImuSimulator imu(grade, kRateHz, 77);
  for (size_t k = 0; k < n; ++k) {
    const ImuSample s =
        imu.Measure(k / kRateHz, Eigen::Vector3d(0, 0, -9.8), Eigen::Vector3d::Zero(), 100.0);
    gyro->push_back(s.gyro_radps.x());
    accel->push_back(s.accel_mps2.z() + 9.8);
    if (baro) baro->push_back(s.baro_height_m - 100.0);
  }
}

TEST(Imu, WhiteNoiseMatchesTheDensity) {
  ImuGrade g = ImuGrade::Preset("perfect");
  g.gyro_noise_density_radps_per_sqrthz = 1.7e-4;
  g.accel_noise_density_mps2_per_sqrthz = 2e-3;
  g.baro_noise_sigma_m = 0.5;
  std::vector<double> gyro, accel, baro;
  Record(g, 400000, &gyro, &accel, &baro);
  auto sd = [](const std::vector<double>& x) {
    double s = 0, s2 = 0;
    for (double v : x) s += v, s2 += v * v;
    return std::sqrt(s2 / x.size() - std::pow(s / x.size(), 2));
  };
  // Discrete sigma = density * sqrt(rate).
  EXPECT_NEAR(sd(gyro) / (1.7e-4 * std::sqrt(kRateHz)), 1.0, 0.01);
  EXPECT_NEAR(sd(accel) / (2e-3 * std::sqrt(kRateHz)), 1.0, 0.01);
  EXPECT_NEAR(sd(baro) / 0.5, 1.0, 0.01);
  // Allan deviation of white noise: density / sqrt(tau), here at 1 s and 10 s.
  EXPECT_NEAR(AllanDeviation(gyro, 100) / 1.7e-4, 1.0, 0.05);
  EXPECT_NEAR(AllanDeviation(gyro, 1000) / (1.7e-4 / std::sqrt(10.0)), 1.0, 0.1);
}

TEST(Imu, BiasRandomWalkMatchesItsDensity) {
  ImuGrade g = ImuGrade::Preset("perfect");
  g.gyro_bias_random_walk_radps2_per_sqrthz = 2e-5;
  g.accel_bias_random_walk_mps3_per_sqrthz = 3e-3;
  std::vector<double> gyro, accel;
  Record(g, 2000000, &gyro, &accel);  // 20000 s
  // Allan deviation of a rate random walk K: K sqrt(tau / 3), at tau = 10 s.
  EXPECT_NEAR(AllanDeviation(gyro, 1000) / (2e-5 * std::sqrt(10.0 / 3.0)), 1.0, 0.1);
  EXPECT_NEAR(AllanDeviation(accel, 1000) / (3e-3 * std::sqrt(10.0 / 3.0)), 1.0, 0.1);
  // And the increments over 1 s have variance K^2 * 1 s.
  double s2 = 0.0;
  size_t n = 0;
  for (size_t k = 100; k < gyro.size(); k += 100, ++n) s2 += std::pow(gyro[k] - gyro[k - 100], 2);
  EXPECT_NEAR(std::sqrt(s2 / n) / 2e-5, 1.0, 0.03);
}

TEST(Imu, TurnOnBiasAndScaleFactor) {
  ImuGrade g = ImuGrade::Preset("perfect");
  g.gyro_bias_sigma_radps = 1e-3;
  g.accel_scale_factor_sigma_ppm = 500.0;
  double s2_bias = 0.0, s2_scale = 0.0;
  const int runs = 4000;
  for (int seed = 0; seed < runs; ++seed) {
    ImuSimulator imu(g, kRateHz, seed);
    const ImuSample s = imu.Measure(0.0, Eigen::Vector3d(10, 0, 0), Eigen::Vector3d::Zero(), 0.0);
    EXPECT_DOUBLE_EQ(s.gyro_radps.x(), imu.errors().gyro_bias_radps.x());
    EXPECT_NEAR(s.accel_mps2.x(), 10.0 * (1 + 1e-6 * imu.accel_scale_factor_ppm().x()), 1e-12);
    s2_bias += std::pow(s.gyro_radps.x(), 2);
    s2_scale += std::pow(imu.accel_scale_factor_ppm().x(), 2);
  }
  EXPECT_NEAR(std::sqrt(s2_bias / runs) / 1e-3, 1.0, 0.05);
  EXPECT_NEAR(std::sqrt(s2_scale / runs) / 500.0, 1.0, 0.05);
}

TEST(Imu, DeterministicForASeed) {
  const ImuGrade g = ImuGrade::Preset("consumer-mems");
  ImuSimulator a(g, kRateHz, 5), b(g, kRateHz, 5), c(g, kRateHz, 6);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d f(0.1, 0.2, -9.8), w(0.01, 0.0, 0.02);
    const ImuSample sa = a.Measure(k / kRateHz, f, w, 10.0);
    const ImuSample sb = b.Measure(k / kRateHz, f, w, 10.0);
    const ImuSample sc = c.Measure(k / kRateHz, f, w, 10.0);
    EXPECT_EQ(sa.accel_mps2, sb.accel_mps2);
    EXPECT_EQ(sa.gyro_radps, sb.gyro_radps);
    EXPECT_NE(sa.gyro_radps, sc.gyro_radps);
  }
}

TEST(Imu, PresetsAndChecks) {
  for (const std::string& name : ImuGrade::PresetNames()) {
    EXPECT_NO_THROW(ImuGrade::Preset(name).Check()) << name;
  }
  // consumer-mems white noise is EuRoC's ADIS16448 (FACTS.md).
  EXPECT_DOUBLE_EQ(ImuGrade::Preset("consumer-mems").gyro_noise_density_radps_per_sqrthz,
                   1.6968e-4);
  // Tactical: 0.125 deg/sqrt(h) angle random walk.
  EXPECT_NEAR(ImuGrade::Preset("tactical").gyro_noise_density_radps_per_sqrthz,
              0.125 * M_PI / 180 / 60,
              1e-12);
  EXPECT_THROW(ImuGrade::Preset("navigation"), OptionError);
  ImuGrade bad = ImuGrade::Preset("perfect");
  bad.baro_noise_sigma_m = -1;
  EXPECT_THROW(bad.Check(), OptionError);
  EXPECT_THROW(ImuSimulator(ImuGrade::Preset("perfect"), 0.0, 1), OptionError);
}

}  // namespace
}  // namespace survey::flight
