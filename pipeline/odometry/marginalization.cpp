#include "odometry/marginalization.h"

#include <ceres/loss_function.h>

#include <Eigen/Eigenvalues>

namespace metroloc::odometry {

void applyRobustLoss(const ceres::LossFunction* loss, Eigen::VectorXd& r, std::vector<RowMatrix>& J) {
  if (!loss) return;
  double rho[3];
  loss->Evaluate(r.squaredNorm(), rho);
  const double s = std::sqrt(std::max(rho[1], 1e-12));
  r *= s;
  for (auto& j : J) j *= s;
}

StatePrior marginalizeOldest(const std::vector<LinearisedFactor>& factors, const double* pose1, const double* sb1) {
  Eigen::Matrix<double, 30, 30> H = Eigen::Matrix<double, 30, 30>::Zero();
  Eigen::Matrix<double, 30, 1> g = Eigen::Matrix<double, 30, 1>::Zero();
  for (const auto& f : factors) {
    const int nr = f.cost->num_residuals();
    Eigen::VectorXd r(nr);
    std::vector<RowMatrix> J(f.blocks.size());
    std::vector<double*> jac(f.blocks.size());
    std::vector<const double*> params(f.blocks.size());
    for (std::size_t b = 0; b < f.blocks.size(); ++b) {
      J[b].resize(nr, f.blocks[b].pose ? 7 : 9);
      jac[b] = J[b].data();
      params[b] = f.blocks[b].values;
    }
    f.cost->Evaluate(params.data(), r.data(), jac.data());
    applyRobustLoss(f.loss, r, J);
    std::vector<Eigen::MatrixXd> Jl(f.blocks.size());
    std::vector<int> offset(f.blocks.size());
    for (std::size_t b = 0; b < f.blocks.size(); ++b) {
      const auto& blk = f.blocks[b];
      if (blk.pose) {
        Jl[b] = J[b] * poseTangentJacobian(blk.values);
        offset[b] = blk.state * 15;
      } else {
        Jl[b] = J[b];
        offset[b] = blk.state * 15 + 6;
      }
    }
    for (std::size_t a = 0; a < f.blocks.size(); ++a) {
      g.segment(offset[a], Jl[a].cols()) += Jl[a].transpose() * r;
      for (std::size_t b = 0; b < f.blocks.size(); ++b)
        H.block(offset[a], offset[b], Jl[a].cols(), Jl[b].cols()) += Jl[a].transpose() * Jl[b];
    }
  }
  const Matrix15d Hmm = H.topLeftCorner<15, 15>(), Hkk = H.bottomRightCorner<15, 15>();
  const Matrix15d Hkm = H.bottomLeftCorner<15, 15>();
  Eigen::SelfAdjointEigenSolver<Matrix15d> esm(0.5 * (Hmm + Hmm.transpose()));
  const Vector15d inv = (esm.eigenvalues().array() > 1e-8).select(esm.eigenvalues().cwiseInverse(), 0.0);
  const Matrix15d Hmm_inv = esm.eigenvectors() * inv.asDiagonal() * esm.eigenvectors().transpose();
  const Matrix15d Hs = Hkk - Hkm * Hmm_inv * Hkm.transpose();
  const Vector15d gs = g.tail<15>() - Hkm * Hmm_inv * g.head<15>();

  Eigen::SelfAdjointEigenSolver<Matrix15d> es(0.5 * (Hs + Hs.transpose()));
  const Vector15d S = (es.eigenvalues().array() > 1e-8).select(es.eigenvalues(), 0.0);
  const Vector15d Ssqrt = S.cwiseSqrt();
  const Vector15d SinvSqrt = (S.array() > 0).select(Ssqrt.cwiseInverse(), 0.0);
  StatePrior prior;
  for (int i = 0; i < 7; ++i) prior.pose0[i] = pose1[i];
  for (int i = 0; i < 9; ++i) prior.sb0[i] = sb1[i];
  prior.J0 = Ssqrt.asDiagonal() * es.eigenvectors().transpose();
  prior.r0 = SinvSqrt.asDiagonal() * es.eigenvectors().transpose() * gs;
  return prior;
}

}  // namespace metroloc::odometry
