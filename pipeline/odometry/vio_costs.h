#pragma once
// Factories of the VIO's visual costs (vision_factors.h), built in their own translation unit.
// Each returns a new ceres::CostFunction (the caller owns it).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ceres {
class CostFunction;
class Manifold;
}  // namespace ceres

namespace metroloc::odometry {

ceres::CostFunction* makeReprojectionCost(const Eigen::Vector2d& xy_anchor, const Eigen::Vector2d& xy_observed,
                                          const Eigen::Isometry3d& T_imu_camera, double sqrt_information);
ceres::CostFunction* makeInverseDepthPriorCost(double inverse_depth, double sqrt_information);
// Line features (line_factors.h): over (pose of the anchor frame, pose of frame j, line), and the
// anchor frame's own observation over (line); the manifold of the line's parameter block.
ceres::CostFunction* makeLineReprojectionCost(const Eigen::Vector2d& start_j, const Eigen::Vector2d& end_j,
                                              const Eigen::Isometry3d& T_imu_camera, double sqrt_information);
ceres::CostFunction* makeAnchorLineCost(const Eigen::Vector2d& start_a, const Eigen::Vector2d& end_a,
                                        double sqrt_information);
// The LiDAR prior on a line anchored with depths: inverse depths of the anchor's endpoint rays.
ceres::CostFunction* makeLineDepthPriorCost(const Eigen::Vector2d& start_a, const Eigen::Vector2d& end_a,
                                            const Eigen::Vector2d& inverse_depth, const Eigen::Vector2d& sqrt_information);
ceres::Manifold* makeLineManifold();

}  // namespace metroloc::odometry
