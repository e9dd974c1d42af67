#include "odometry/vio_costs.h"

#include "odometry/vision_factors.h"

namespace metroloc::odometry {

ceres::CostFunction* makeReprojectionCost(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Isometry3d& T,
                                          double w) {
  return ReprojectionFactor::Create(a, b, T, w);
}

ceres::CostFunction* makeInverseDepthPriorCost(double lambda, double w) {
  return InverseDepthPriorFactor::Create(lambda, w);
}

}  // namespace metroloc::odometry
