#pragma once
// One step of the IMU between two state times, as every sliding window here takes it: the raw
// measurements sliced to [from.t_s, t1_s] (ends interpolated), Earth rate and Coriolis removed
// with from's attitude and velocity, strapdown-propagated from `from` (the prediction of the next
// state) and preintegrated at from's biases (the IMU factor, equation 2).
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "imu/earth_model.h"
#include "imu/imu_preintegrator.h"
#include "imu/imu_propagator.h"
#include "imu/imu_types.h"
#include "odometry/lio_estimator.h"  // ImuState

namespace metroloc::odometry {

struct ImuStep {
  std::vector<imu::ImuMeasurement> slice;  // Earth rate removed
  Eigen::Vector3d g_world = Eigen::Vector3d(0, 0, -9.80665);
  std::unique_ptr<imu::ImuPropagator> propagator;
  std::unique_ptr<imu::ImuPreintegrator> preintegrator;
  ImuState predicted;  // at t1_s, from's biases
};

// `raw` sorted by time and covering [from.t_s, t1_s].
ImuStep imuStep(const std::vector<imu::ImuMeasurement>& raw, const imu::EarthModel& earth, const imu::ImuNoise& noise,
                const ImuState& from, double t1_s);

}  // namespace metroloc::odometry
