#pragma once
// Standstill of the vehicle over an interval, from the wheel odometer, confirmed by the IMU. A
// metro train stands at each station for tens of seconds. There the LiDAR and the camera see the
// same scene frame after frame, and their relative constraints (a few millimetres each, between
// states 0.1 s apart) cannot hold a slow creep of the IMU's bias: the fused odometry moved 3-60 mm
// over a 10-20 s dwell on the simulator (docs/ODOMETRY.md "Standstill"). A tachometer stops
// giving pulses when the wheel stops, so a speed of zero over the whole interval is a standstill;
// the IMU must agree (its readings as quiet as its white noise, no car-body vibration), so a wheel
// sensor that drops out at speed is not taken for one. Without a wheel odometer, none is
// detected: an IMU alone cannot tell a standstill from a constant slow speed.
#include <vector>

#include "imu/imu_types.h"

namespace metroloc::odometry {

struct WheelSample {
  double t_s = 0.0;
  double speed_m_s = 0.0;
};

struct StandstillConfig {
  double wheel_speed_m_s = 0.001;  // every wheel speed in the interval at or below this
  int min_wheel_samples = 2;       // at least this many wheel speeds in the interval
  // The IMU's sample variance over its white noise's (rig.yaml imu.noise, per sample at its rate),
  // averaged over the axes, accelerometer and gyroscope each: at most this (at rest about 1; a
  // chi-square over 3 (N - 1) degrees of freedom, 1.6 at 99.9 % for 20 samples).
  double imu_variance_ratio = 2.0;
  int min_imu_samples = 5;
};

class StandstillDetector {
 public:
  StandstillDetector(const StandstillConfig& config, const imu::ImuNoise& noise);

  // Whether the vehicle stood still over [t0_s, t1_s]. `wheel` and `imu` are in time order.
  bool stillOver(const std::vector<WheelSample>& wheel, const std::vector<imu::ImuMeasurement>& imu, double t0_s,
                 double t1_s) const;

  // The IMU test alone: the accelerometer's and the gyroscope's variance ratios over [t0_s, t1_s]
  // (negative if fewer than min_imu_samples readings).
  struct ImuQuietness {
    double accel_ratio = -1.0, gyro_ratio = -1.0;
  };
  ImuQuietness imuQuietness(const std::vector<imu::ImuMeasurement>& imu, double t0_s, double t1_s) const;

 private:
  StandstillConfig config_;
  imu::ImuNoise noise_;
};

}  // namespace metroloc::odometry
