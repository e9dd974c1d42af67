#pragma once
// The odometry's cost functions (LIO and IMU odometry), built in their own translation units (odometry_costs.cpp and the
// imu library) so that the autodiff instantiations compile in parallel and the estimator's file
// does not pay for them. Each returns a new ceres::CostFunction (the caller owns it).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "lidar/point_cluster.h"

namespace ceres {
class CostFunction;
}

namespace metroloc::imu {
class ImuPreintegrator;
}

namespace metroloc::odometry {

struct StatePrior;

ceres::CostFunction* makePlaneClusterCost(const Eigen::Vector3d& n_world, double d, const lidar::PointCluster& cluster_imu,
                                          double sigma_m, double max_effective_points, double thickness_weight);
ceres::CostFunction* makeLineCost(const Eigen::Vector3d& centre_world, const Eigen::Vector3d& direction_world,
                                  const Eigen::Vector3d& mu_imu, const Eigen::Vector3d& u_imu,
                                  const Eigen::Matrix3d& R_world_imu_guess, double sigma_offset_m, double sigma_angle_rad);
ceres::CostFunction* makePosePriorCost(const Eigen::Isometry3d& T0, const Eigen::Matrix<double, 6, 6>& sqrt_information);
ceres::CostFunction* makeStatePriorCost(const StatePrior& prior);
// odometry/relative_pose_factor.h: two pose blocks [i, j].
ceres::CostFunction* makeRelativePoseCost(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& sqrt_information);
ceres::CostFunction* makeImuCost(const imu::ImuPreintegrator* pre, const Eigen::Vector3d& g_world);
// Zero velocity on a speed-and-biases block ([v_world, accel bias, gyro bias]): residual v / sigma.
ceres::CostFunction* makeZeroVelocityCost(double sigma_m_s);

}  // namespace metroloc::odometry
