#pragma once
// The refinement's cost functions (refine/landmark_factors.h), built in their own translation
// unit so that their autodiff instantiations compile apart from the solver. Each returns a new
// ceres::CostFunction (the caller owns it).
#include <Eigen/Core>

#include "lidar/point_cluster.h"

namespace ceres {
class CostFunction;
}

namespace metroloc::refine {

ceres::CostFunction* makePlaneLandmarkCost(const lidar::PointCluster& cluster_imu, double sigma_m,
                                           double max_effective_points, double thickness_weight);
ceres::CostFunction* makeLineLandmarkCost(const lidar::PointCluster& cluster_imu, double sigma_m,
                                          double max_effective_points, double thickness_weight);
ceres::CostFunction* makeLinePointPrior(const Eigen::Vector3d& c0, const Eigen::Vector3d& u0, double sigma_m);
ceres::CostFunction* makeGnssPositionCost(const Eigen::Vector3d& z_world, const Eigen::Matrix3d& covariance_m2,
                                          const Eigen::Vector3d& lever_arm_imu_m, double dt_s);
ceres::CostFunction* makeGnssPositionWithErrorCost(const Eigen::Vector3d& z_world, const Eigen::Matrix3d& white_covariance_m2,
                                                   const Eigen::Vector3d& lever_arm_imu_m, double dt_s);
ceres::CostFunction* makeGnssErrorProcessCost(const Eigen::Matrix3d& stationary_covariance_m2, double dt_s, double tau_s);
ceres::CostFunction* makeGnssErrorStationaryCost(const Eigen::Matrix3d& stationary_covariance_m2);
ceres::CostFunction* makeWheelSpeedCost(double speed_m_s, double sigma_m_s);
ceres::CostFunction* makeBiasPrior(const Eigen::Vector3d& ba0, const Eigen::Vector3d& bg0, double sigma_ba,
                                   double sigma_bg);

}  // namespace metroloc::refine
