#pragma once
// A small dense Levenberg-Marquardt for the IMU odometry's window (odometry/imu_centric_fuser.h):
// ten states of 15 tangent dimensions, about 65 factors, and a marginal prior dense over nine of the
// states. Ceres spends most of such an update building the problem and its block-sparse structure
// (docs/BENCHMARKS.md); here the normal equations are one dense 150 x 150 matrix, factored by a
// Cholesky, and the marginal prior enters as its Hessian and gradient (MarginalPrior::H, g), never
// as a 135 x 144 Jacobian.
//
// Blocks are poses [p, q xyzw] (tangent [dp, dtheta], dtheta a rotation vector with
// q = exp(dtheta) q0: the marginalization's coordinates, state_prior.h poseTangentJacobian) and
// Euclidean blocks. The steps and the trust region follow Ceres's Levenberg-Marquardt: the
// damping diag(J^T J) / radius, the radius grown by a good step's quality and halved (then
// quartered, ...) after a failed one, and Ceres's default function (1e-6), gradient (1e-10) and
// parameter (1e-8) tolerances.
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace ceres {
class CostFunction;
}

namespace metroloc::odometry {

struct MarginalPrior;

struct DenseSolveSummary {
  int iterations = 0;        // as Ceres counts them: the first evaluation and every step tried
  double initial_cost = 0.0, final_cost = 0.0;  // 1/2 the squared residual norm
};

class DenseWindowSolver {
 public:
  DenseWindowSolver();
  ~DenseWindowSolver();

  // A parameter block: 7 values (a pose) or any Euclidean size. The solver changes it in place.
  void addPoseBlock(double* pose);
  void addEuclideanBlock(double* values, int size);
  // A factor over blocks already added, in the cost's order; the solver owns the cost.
  void addFactor(ceres::CostFunction* cost, std::vector<double*> blocks);
  // The marginal prior (its blocks must have been added); not copied: it must outlive solve().
  void setPrior(const MarginalPrior* prior);

  DenseSolveSummary solve(int max_iterations, double initial_trust_region);
  // Forgets the blocks, factors and prior (the workspaces are kept for the next window).
  void clear();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc::odometry
