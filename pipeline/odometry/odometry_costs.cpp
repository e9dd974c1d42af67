#include "odometry/odometry_costs.h"

#include <ceres/sized_cost_function.h>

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

namespace {

// v_world / sigma: linear, its Jacobian constant.
class ZeroVelocityCost : public ceres::SizedCostFunction<3, 9> {
 public:
  explicit ZeroVelocityCost(double sigma_m_s) : inv_sigma_(1.0 / sigma_m_s) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    for (int i = 0; i < 3; ++i) residuals[i] = inv_sigma_ * parameters[0][i];
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> J(jacobians[0]);
      J.setZero();
      J.leftCols<3>().diagonal().setConstant(inv_sigma_);
    }
    return true;
  }

 private:
  double inv_sigma_;
};

}  // namespace

ceres::CostFunction* makeZeroVelocityCost(double sigma_m_s) { return new ZeroVelocityCost(sigma_m_s); }

ceres::CostFunction* makeRelativePoseCost(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& S) {
  return RelativePoseCost::Create(T_i_j, S);
}

}  // namespace metroloc::odometry
