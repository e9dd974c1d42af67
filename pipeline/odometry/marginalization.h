#pragma once
// Marginalization of the oldest state of the sliding window (as VINS-Mono and the paper's e_m):
// every factor that touches it is linearised at the current estimate, the Gauss-Newton system
// over [oldest, next] is formed in tangent coordinates, and the oldest is eliminated by the Schur
// complement. What is left is a StatePrior on the next state. In this LIO the only factors on the
// oldest state are unary ones (its prior, its LiDAR pose constraint) and the IMU factor to the
// next, so the prior always lives on a single state.
#include <vector>

#include "odometry/state_prior.h"

namespace ceres {
class LossFunction;
}

namespace metroloc::odometry {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A robust loss applied to a linearised factor: residual and Jacobians scaled by sqrt(rho'), as
// Ceres's first-order correction does. No-op without a loss.
void applyRobustLoss(const ceres::LossFunction* loss, Eigen::VectorXd& r, std::vector<RowMatrix>& J);

// One factor touching the states: a cost over (pose_i, sb_i) [unary on pose or on pose+sb] or
// the IMU factor (pose_i, sb_i, pose_j, sb_j). `blocks` point at the parameter arrays, each
// tagged with the state (0 oldest, 1 next) and kind (pose 7 / speed-bias 9).
struct LinearisedFactor {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;  // may be null
  struct Block {
    const double* values;
    int state;   // 0 or 1
    bool pose;   // pose (7) or speed-bias (9)
  };
  std::vector<Block> blocks;
};

// The prior on state 1 after eliminating state 0. `pose1`, `sb1`: the linearisation point.
StatePrior marginalizeOldest(const std::vector<LinearisedFactor>& factors, const double* pose1, const double* sb1);

}  // namespace metroloc::odometry
