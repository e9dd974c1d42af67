#pragma once
// Factories of the VIO's visual costs (vision_factors.h), built in their own translation unit.
// Each returns a new ceres::CostFunction (the caller owns it).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ceres {
class CostFunction;
}

namespace metroloc::odometry {

ceres::CostFunction* makeReprojectionCost(const Eigen::Vector2d& xy_anchor, const Eigen::Vector2d& xy_observed,
                                          const Eigen::Isometry3d& T_imu_camera, double sqrt_information);
ceres::CostFunction* makeInverseDepthPriorCost(double inverse_depth, double sqrt_information);

}  // namespace metroloc::odometry
