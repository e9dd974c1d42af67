// The standstill detector (odometry/standstill_detector.h) on IMU readings with the rig's white
// noise: still when every wheel speed is zero and the IMU as quiet as its noise; not still when
// the wheel turns, when there are no wheel speeds, or when the wheel reads zero but the car body
// vibrates (a wheel sensor that dropped out at speed).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "odometry/standstill_detector.h"

namespace metroloc::odometry {
namespace {

// 200 Hz readings over [0, 1] s at rest (gravity, a bias, the noise model's white noise), plus a
// vertical vibration of `vib` m/s^2 amplitude at 7 Hz and a roll rate of vib / 30 rad/s.
std::vector<imu::ImuMeasurement> readings(const imu::ImuNoise& noise, double vib, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const double rate = 200.0;
  const double sa = noise.accel_noise_m_s2_sqrt_hz * std::sqrt(rate), sg = noise.gyro_noise_rad_s_sqrt_hz * std::sqrt(rate);
  std::vector<imu::ImuMeasurement> out;
  for (int k = 0; k <= 200; ++k) {
    imu::ImuMeasurement m;
    m.t_s = k / rate;
    const double s = std::sin(2 * M_PI * 7.0 * m.t_s);
    m.accel_m_s2 = Eigen::Vector3d(0.004, -0.002, 9.80665 + vib * s);
    m.gyro_rad_s = Eigen::Vector3d(vib / 30 * s, 2e-5, -1e-5);
    for (int i = 0; i < 3; ++i) m.accel_m_s2[i] += sa * n(rng), m.gyro_rad_s[i] += sg * n(rng);
    out.push_back(m);
  }
  return out;
}

std::vector<WheelSample> wheel(double speed) {
  std::vector<WheelSample> w;
  for (int k = 0; k <= 50; ++k) w.push_back({k / 50.0, speed});
  return w;
}

TEST(StandstillDetector, StillWhenTheWheelStopsAndTheImuIsQuiet) {
  const imu::ImuNoise noise;
  const StandstillDetector d(StandstillConfig{}, noise);
  int still = 0, intervals = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto imu = readings(noise, 0.0, seed);
    for (double t = 0.0; t + 0.1 <= 1.0 + 1e-9; t += 0.1, ++intervals) {
      still += d.stillOver(wheel(0.0), imu, t, t + 0.1);
      const auto q = d.imuQuietness(imu, t, t + 0.1);
      EXPECT_NEAR(q.accel_ratio, 1.0, 0.6);  // a chi-square over 60 degrees of freedom, normalised
      EXPECT_NEAR(q.gyro_ratio, 1.0, 0.6);
    }
  }
  EXPECT_EQ(still, intervals);
}

TEST(StandstillDetector, NotStillWhenTheWheelTurnsOrIsMissing) {
  const imu::ImuNoise noise;
  const StandstillDetector d(StandstillConfig{}, noise);
  const auto imu = readings(noise, 0.0, 7);
  EXPECT_FALSE(d.stillOver(wheel(0.01), imu, 0.2, 0.3));   // 1 cm/s
  EXPECT_FALSE(d.stillOver({}, imu, 0.2, 0.3));            // no wheel odometer
  std::vector<WheelSample> one = {{0.25, 0.0}};           // fewer than min_wheel_samples
  EXPECT_FALSE(d.stillOver(one, imu, 0.2, 0.3));
  auto turning = wheel(0.0);
  turning[13].speed_m_s = 0.05;                             // one reading in the interval moves
  EXPECT_FALSE(d.stillOver(turning, imu, 0.2, 0.3));
  EXPECT_TRUE(d.stillOver(turning, imu, 0.4, 0.5));         // ... and not in this one
  EXPECT_FALSE(d.stillOver(wheel(0.0), imu, 0.3, 0.3));     // an empty interval
}

TEST(StandstillDetector, AWheelReadingZeroWhileTheCarBodyVibratesIsNotAStandstill) {
  // 0.1 m/s^2 at 7 Hz: a car body at about 4 m/s (sim/vehicle_trajectory.h's vibration model).
  const imu::ImuNoise noise;
  const StandstillDetector d(StandstillConfig{}, noise);
  const auto imu = readings(noise, 0.1, 3);
  int still = 0;
  for (double t = 0.0; t + 0.1 <= 1.0 + 1e-9; t += 0.1) still += d.stillOver(wheel(0.0), imu, t, t + 0.1);
  EXPECT_EQ(still, 0);
  EXPECT_GT(d.imuQuietness(imu, 0.0, 0.1).accel_ratio, 5.0);
}

}  // namespace
}  // namespace metroloc::odometry
