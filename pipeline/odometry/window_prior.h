#pragma once
// The marginalization prior of a sliding window whose oldest state is tied to several others (the
// VIO: landmarks anchored in the oldest frame are seen from the later ones), as VINS-Mono's
// MarginalizationInfo: every factor touching the blocks to drop is linearised at the current
// estimate, the Gauss-Newton system over all their blocks is formed in tangent coordinates, and
// the dropped blocks are eliminated by the Schur complement. What is left is a Gaussian on the
// kept blocks, r = r0 + J dx with dx = [p - p0, Log(q q0^-1)] for a pose block [p, q(xyzw)] and
// x - x0 for the others (the paper's e_m of equation 9). odometry/marginalization.h is the
// special case of one state and the LIO's factors.
#include <vector>

#include <Eigen/Core>

namespace ceres {
class CostFunction;
class LossFunction;
}  // namespace ceres

namespace metroloc::odometry {

struct StatePrior;

// A parameter block of the window: its address and ambient size (7: pose [p, q xyzw], tangent 6).
struct PriorBlock {
  double* values = nullptr;
  int size = 0;
};

struct MarginalPrior {
  std::vector<PriorBlock> blocks;        // the kept blocks, in the order of J's columns
  std::vector<std::vector<double>> x0;   // the linearisation point of each
  Eigen::MatrixXd J;                     // residuals x sum of tangent sizes
  Eigen::VectorXd r0;
  // The same Gaussian as Hessian and gradient at x0: H = J^T J, g = J^T r0, c = r0^T r0 (the
  // dense window solver's form, odometry/dense_window_solver.h). Empty if not computed.
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double c = 0.0;
  bool empty() const { return blocks.empty(); }
  bool uses(const double* block) const;
};

// A factor to linearise: `blocks` are its parameter blocks in the cost's order (sizes from the cost).
struct MarginalizationFactor {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;  // may be null
  std::vector<double*> blocks;
};

// Eliminates the blocks in `drop` from the system of `factors` and of `prior` (if given: a previous
// prior, through its H and g, which is much cheaper than as a factor); every other block they use
// is kept. Without `square_root` the result has only H, g and c (J and r0 empty: enough for
// odometry/dense_window_solver.h, not for makeMarginalPriorCost).
MarginalPrior marginalize(const std::vector<MarginalizationFactor>& factors, const std::vector<double*>& drop,
                          const MarginalPrior* prior = nullptr, bool square_root = true);

// The prior's normal equations at the current values of its blocks, in the tangent [dp, dtheta]
// (rotation vector, left) of each pose and x - x0 of the others, blocks in prior.blocks's order:
// H = M^T prior.H M, g = M^T (prior.g + prior.H dx), cost = 1/2 |r0 + J dx|^2, where M is
// d dx / d tangent (the identity but for the rotations). Needs prior.H.
void priorNormalEquations(const MarginalPrior& prior, Eigen::MatrixXd& H, Eigen::VectorXd& g, double& cost);
// The cost alone (cheaper).
double priorCost(const MarginalPrior& prior);

// The start's StatePrior on one state as a MarginalPrior on its two blocks.
MarginalPrior marginalPriorOf(const StatePrior& prior, double* pose, double* speed_bias);

// The prior as a cost over prior.blocks (analytic Jacobians). The caller owns it.
ceres::CostFunction* makeMarginalPriorCost(const MarginalPrior& prior);

}  // namespace metroloc::odometry
