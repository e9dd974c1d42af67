#include "odometry/odometry_costs.h"

#include "odometry/lidar_factors.h"
#include "odometry/relative_pose_factor.h"
#include "odometry/state_prior.h"

namespace metroloc::odometry {

ceres::CostFunction* makePlaneClusterCost(const Eigen::Vector3d& n, double d, const lidar::PointCluster& c, double sigma,
                                          double cap, double thickness) {
  return PlaneClusterFactor::Create(n, d, c, sigma, cap, thickness);
}

ceres::CostFunction* makeLineCost(const Eigen::Vector3d& c, const Eigen::Vector3d& dir, const Eigen::Vector3d& mu,
                                  const Eigen::Vector3d& u, const Eigen::Matrix3d& R, double so, double sa) {
  return LineFactor::Create(c, dir, mu, u, R, so, sa);
}

ceres::CostFunction* makePosePriorCost(const Eigen::Isometry3d& T0, const Eigen::Matrix<double, 6, 6>& S) {
  return PosePriorFactor::Create(T0, S);
}

ceres::CostFunction* makeStatePriorCost(const StatePrior& prior) { return StatePriorFactor::Create(prior); }

ceres::CostFunction* makeRelativePoseCost(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& S) {
  return RelativePoseCost::Create(T_i_j, S);
}

}  // namespace metroloc::odometry
