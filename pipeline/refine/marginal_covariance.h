#pragma once
// Marginal covariances of a solved problem's state blocks, for a problem shaped like a run: a
// chain of states (keyframes) in time, landmarks that each tie a few nearby states, and perhaps a
// few global parameters (the wheel odometer's scale). Ceres' own Covariance needs the whole
// Jacobian's QR (or its dense SVD) and on the refinement's problems it declares the Jacobian
// rank-deficient; this computes the same quantity through the structure:
//   1. the information H = J^T J (robust loss applied, tangent spaces) is gathered per residual
//      block, and every parameter block that is neither a state nor a global (the landmarks) is
//      eliminated at once by its Schur complement, landmark by landmark: what is left is the
//      states' information, banded because a landmark ties only states close in time, plus the
//      rows and columns of the globals (an arrow);
//   2. the band is factored by a banded Cholesky, H = L L^T (n b^2 for n unknowns, bandwidth b);
//   3. the band of H^-1 is computed from L by Takahashi's recursion (Takahashi, Fagan, Chen 1973;
//      the "selected inversion" of Erisman and Tinney), row by row from the last, keeping only the
//      last b + 1 rows: the diagonal blocks come out exactly, in O(n b^2), without ever forming
//      H^-1;
//   4. the globals are added by the Sherman-Morrison-Woodbury identity.
// Include only where Ceres is needed.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ceres {
class Problem;
}

namespace metroloc::refine {

struct MarginalCovarianceResult {
  // Tangent-space covariance of each wanted block, in the order asked.
  std::vector<Eigen::MatrixXd> covariance;
  int bandwidth = 0;               // of the states' information after eliminating the landmarks
  std::size_t unknowns = 0;        // states' tangent dimension
  std::size_t eliminated_blocks = 0;
};

// `states`: the state parameter blocks in time order (their order makes the band); `globals`:
// blocks tied to many states (kept dense); every other block of the problem is eliminated and must
// be tied, through each of its residual blocks, to itself and state or global blocks only.
// `wanted`: blocks among `states` whose covariance is returned. Returns nullopt, with the reason
// in `why`, when the information is not positive definite (an unobserved direction).
std::optional<MarginalCovarianceResult> marginalCovariances(ceres::Problem& problem, const std::vector<double*>& states,
                                                            const std::vector<double*>& globals,
                                                            const std::vector<double*>& wanted, std::string* why = nullptr);

}  // namespace metroloc::refine
