#include "odometry/vio_costs.h"

#include "odometry/line_factors.h"
#include "odometry/vision_factors.h"

namespace metroloc::odometry {

ceres::CostFunction* makeReprojectionCost(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Isometry3d& T,
                                          double w) {
  return ReprojectionFactor::Create(a, b, T, w);
}

ceres::CostFunction* makeInverseDepthPriorCost(double lambda, double w) {
  return InverseDepthPriorFactor::Create(lambda, w);
}

ceres::CostFunction* makeLineReprojectionCost(const Eigen::Vector2d& s, const Eigen::Vector2d& e,
                                              const Eigen::Isometry3d& T, double w) {
  return LineReprojectionFactor::Create(s, e, T, w);
}

ceres::CostFunction* makeAnchorLineCost(const Eigen::Vector2d& s, const Eigen::Vector2d& e, double w) {
  return AnchorLineFactor::Create(s, e, w);
}

ceres::CostFunction* makeLineDepthPriorCost(const Eigen::Vector2d& s, const Eigen::Vector2d& e,
                                            const Eigen::Vector2d& lambda, const Eigen::Vector2d& w) {
  return LineDepthPriorFactor::Create(s, e, lambda, w);
}

ceres::Manifold* makeLineManifold() { return makeLineManifoldRaw(); }

}  // namespace metroloc::odometry
