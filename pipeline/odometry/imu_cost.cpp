// The IMU preintegration factor of the estimators and the refinement: imu::ImuCost, with analytic
// Jacobians (the autodiff imu::ImuFactor, 15 residuals over 32 parameters, is its reference in
// tests/imu). Alone in its translation unit: only here are Ceres and the factor's header needed.
#include "imu/imu_factor.h"
#include "odometry/odometry_costs.h"

namespace metroloc::odometry {

ceres::CostFunction* makeImuCost(const imu::ImuPreintegrator* pre, const Eigen::Vector3d& g) {
  return imu::ImuCost::Create(pre, g);
}

}  // namespace metroloc::odometry
