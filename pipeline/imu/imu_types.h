#pragma once
// IMU measurements and the noise figures the estimators weight them with.
#include <Eigen/Core>

namespace metroloc::imu {

struct ImuMeasurement {
  double t_s = 0.0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
};

// Continuous-time densities (white noise) and bias random walks, as in a rig.yaml's imu.noise.
struct ImuNoise {
  double gyro_noise_rad_s_sqrt_hz = 4.363e-5;         // STIM300 ARW 0.15 deg/sqrt(h)
  double accel_noise_m_s2_sqrt_hz = 1.167e-3;         // STIM300 VRW 0.07 m/s/sqrt(h)
  double gyro_bias_random_walk_rad_s2_sqrt_hz = 1e-6;  // inflated over the datasheet to cover instability
  double accel_bias_random_walk_m_s3_sqrt_hz = 1e-4;
};

}  // namespace metroloc::imu
