#pragma once
// The IMU noise the estimators weight with, from a rig's figures: the rig's white noise where it
// gives one, and bias random walks at least the estimators' defaults (which also cover bias
// instability). Shared by the odometry and refine stages so both weight the IMU alike.
#include <algorithm>

#include "formats/rig.h"
#include "imu/imu_types.h"

namespace metroloc {

inline imu::ImuNoise imuNoiseOf(const Rig& rig) {
  imu::ImuNoise n;  // STIM300-class defaults when the rig gives none
  if (rig.imu.noise) {
    const auto& r = *rig.imu.noise;
    if (r.gyro_noise_rad_s_sqrt_hz > 0) n.gyro_noise_rad_s_sqrt_hz = r.gyro_noise_rad_s_sqrt_hz;
    if (r.accel_noise_m_s2_sqrt_hz > 0) n.accel_noise_m_s2_sqrt_hz = r.accel_noise_m_s2_sqrt_hz;
    n.gyro_bias_random_walk_rad_s2_sqrt_hz =
        std::max(n.gyro_bias_random_walk_rad_s2_sqrt_hz, r.gyro_bias_random_walk_rad_s2_sqrt_hz);
    n.accel_bias_random_walk_m_s3_sqrt_hz =
        std::max(n.accel_bias_random_walk_m_s3_sqrt_hz, r.accel_bias_random_walk_m_s3_sqrt_hz);
  }
  return n;
}

}  // namespace metroloc
