#include "odometry/window_prior.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "odometry/marginalization.h"
#include "odometry/state_prior.h"

namespace metroloc::odometry {

namespace {

int tangentSize(int ambient) { return ambient == 7 ? 6 : ambient; }

// A pose block's prior coordinates against x0: dx = [p - p0, 2 vec(q q0^-1)] (the sign of the
// shorter rotation) into dx[0..5], and Mq = d dx_rotation / d q [x y z w].
void poseDelta(const double* x, const std::vector<double>& x0, double* dx, Eigen::Matrix<double, 3, 4>& Mq) {
  for (int i = 0; i < 3; ++i) dx[i] = x[i] - x0[i];
  const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
  const Eigen::Quaterniond q0c = Eigen::Quaterniond(x0[6], x0[3], x0[4], x0[5]).conjugate();
  const Eigen::Quaterniond dq = q * q0c;
  const double s = dq.w() < 0 ? -2.0 : 2.0;
  Eigen::Map<Eigen::Vector3d>(dx + 3) = s * dq.vec();
  // d vec(q p)/d q [x y z w] for p = q0^-1: [pw I - [pv]x, pv].
  const Eigen::Vector3d pv = q0c.vec();
  Eigen::Matrix3d px;
  px << 0, -pv.z(), pv.y(), pv.z(), 0, -pv.x(), -pv.y(), pv.x(), 0;
  Mq.leftCols<3>() = s * (q0c.w() * Eigen::Matrix3d::Identity() - px);
  Mq.col(3) = s * pv;
}


class MarginalPriorCost : public ceres::CostFunction {
 public:
  explicit MarginalPriorCost(const MarginalPrior& p) : prior_(p) {
    int o = 0;
    for (const auto& b : p.blocks) {
      mutable_parameter_block_sizes()->push_back(b.size);
      offsets_.push_back(o);
      o += tangentSize(b.size);
    }
    set_num_residuals(static_cast<int>(p.r0.size()));
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(prior_.J.cols());
    Eigen::VectorXd dx(n);
    std::vector<Eigen::Matrix<double, 3, 4>> M(prior_.blocks.size());
    for (std::size_t k = 0; k < prior_.blocks.size(); ++k) {
      const double* x = params[k];
      const std::vector<double>& x0 = prior_.x0[k];
      const int o = offsets_[k];
      if (prior_.blocks[k].size == 7) {
        poseDelta(x, x0, dx.data() + o, M[k]);
      } else {
        for (int i = 0; i < prior_.blocks[k].size; ++i) dx[o + i] = x[i] - x0[i];
      }
    }
    Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
    r = prior_.r0 + prior_.J * dx;
    if (!jacobians) return true;
    for (std::size_t k = 0; k < prior_.blocks.size(); ++k) {
      if (!jacobians[k]) continue;
      const int size = prior_.blocks[k].size, o = offsets_[k];
      Eigen::Map<RowMatrix> Jk(jacobians[k], num_residuals(), size);
      if (size == 7) {
        Jk.leftCols<3>() = prior_.J.middleCols(o, 3);
        Jk.rightCols<4>() = prior_.J.middleCols(o + 3, 3) * M[k];
      } else {
        Jk = prior_.J.middleCols(o, size);
      }
    }
    return true;
  }

 private:
  MarginalPrior prior_;
  std::vector<int> offsets_;
};

}  // namespace

bool MarginalPrior::uses(const double* block) const {
  return std::any_of(blocks.begin(), blocks.end(), [&](const PriorBlock& b) { return b.values == block; });
}

void priorNormalEquations(const MarginalPrior& prior, Eigen::MatrixXd* Hout, Eigen::VectorXd* gout, double& cost);

double priorCost(const MarginalPrior& prior) {
  Eigen::MatrixXd* none = nullptr;
  double cost = 0.0;
  priorNormalEquations(prior, none, nullptr, cost);
  return cost;
}

void priorNormalEquations(const MarginalPrior& prior, Eigen::MatrixXd& H, Eigen::VectorXd& g, double& cost) {
  priorNormalEquations(prior, &H, &g, cost);
}

void priorNormalEquations(const MarginalPrior& prior, Eigen::MatrixXd* Hout, Eigen::VectorXd* gout, double& cost) {
  const int n = static_cast<int>(prior.H.cols());
  Eigen::VectorXd dx(n);
  std::vector<std::pair<int, Eigen::Matrix3d>> rot;  // rotation offsets and their M
  int o = 0;
  for (std::size_t k = 0; k < prior.blocks.size(); ++k) {
    const double* x = prior.blocks[k].values;
    const std::vector<double>& x0 = prior.x0[k];
    if (prior.blocks[k].size == 7) {
      // As MarginalPriorCost, and M = d dx / d dtheta at q.
      Eigen::Matrix<double, 3, 4> Mq;
      poseDelta(x, x0, dx.data() + o, Mq);
      rot.emplace_back(o + 3, Mq * poseTangentJacobian(x).block<4, 3>(3, 3));
      o += 6;
    } else {
      for (int i = 0; i < prior.blocks[k].size; ++i) dx[o + i] = x[i] - x0[i];
      o += prior.blocks[k].size;
    }
  }
  const Eigen::VectorXd Hdx = prior.H * dx;
  cost = 0.5 * (prior.c + 2.0 * prior.g.dot(dx) + dx.dot(Hdx));
  if (!Hout) return;
  Eigen::MatrixXd& H = *Hout;
  Eigen::VectorXd& g = *gout;
  g = prior.g + Hdx;
  H = prior.H;
  Eigen::MatrixXd Mt(3, n);
  for (const auto& [ro, M] : rot) {
    g.segment<3>(ro) = (M.transpose() * g.segment<3>(ro)).eval();
    Mt.noalias() = M.transpose() * H.middleRows(ro, 3);
    H.middleRows(ro, 3) = Mt;
    Mt.noalias() = H.middleCols(ro, 3).transpose();
    H.middleCols(ro, 3).noalias() = Mt.transpose() * M;
  }
}

MarginalPrior marginalize(const std::vector<MarginalizationFactor>& factors, const std::vector<double*>& drop,
                          const MarginalPrior* previous, bool square_root) {
  // Blocks: the dropped ones first, then the kept ones in order of first use.
  std::map<const double*, int> sizeOf;
  std::vector<double*> kept;
  auto use = [&](double* block, int size) {
    if (sizeOf.emplace(block, size).second && std::find(drop.begin(), drop.end(), block) == drop.end())
      kept.push_back(block);
  };
  if (previous)
    for (const auto& b : previous->blocks) use(b.values, b.size);
  for (const auto& f : factors) {
    const auto& sizes = f.cost->parameter_block_sizes();
    for (std::size_t b = 0; b < f.blocks.size(); ++b) use(f.blocks[b], sizes[b]);
  }
  std::map<const double*, int> offset;
  int m = 0;
  for (double* d : drop) {
    auto it = sizeOf.find(d);
    if (it == sizeOf.end()) continue;  // no factor on it
    offset[d] = m;
    m += tangentSize(it->second);
  }
  int n = m;
  for (double* k : kept) {
    offset[k] = n;
    n += tangentSize(sizeOf[k]);
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  if (previous) {
    Eigen::MatrixXd Hp;
    Eigen::VectorXd gp;
    double cost = 0.0;
    priorNormalEquations(*previous, Hp, gp, cost);
    std::vector<std::pair<int, int>> at;  // (offset in the previous prior, size)
    int o = 0;
    for (const auto& b : previous->blocks) {
      at.emplace_back(o, tangentSize(b.size));
      o += tangentSize(b.size);
    }
    for (std::size_t a = 0; a < previous->blocks.size(); ++a) {
      const int oa = offset[previous->blocks[a].values];
      g.segment(oa, at[a].second) += gp.segment(at[a].first, at[a].second);
      for (std::size_t b = 0; b < previous->blocks.size(); ++b)
        H.block(oa, offset[previous->blocks[b].values], at[a].second, at[b].second) +=
            Hp.block(at[a].first, at[b].first, at[a].second, at[b].second);
    }
  }
  for (const auto& f : factors) {
    const int nr = f.cost->num_residuals();
    const auto& sizes = f.cost->parameter_block_sizes();
    Eigen::VectorXd r(nr);
    std::vector<RowMatrix> J(f.blocks.size());
    std::vector<double*> jac(f.blocks.size());
    std::vector<const double*> params(f.blocks.size());
    for (std::size_t b = 0; b < f.blocks.size(); ++b) {
      J[b].resize(nr, sizes[b]);
      jac[b] = J[b].data();
      params[b] = f.blocks[b];
    }
    if (!f.cost->Evaluate(params.data(), r.data(), jac.data())) continue;
    applyRobustLoss(f.loss, r, J);
    std::vector<Eigen::MatrixXd> Jt(f.blocks.size());
    for (std::size_t b = 0; b < f.blocks.size(); ++b)
      Jt[b] = sizes[b] == 7 ? Eigen::MatrixXd(J[b] * poseTangentJacobian(f.blocks[b])) : Eigen::MatrixXd(J[b]);
    for (std::size_t a = 0; a < f.blocks.size(); ++a) {
      const int oa = offset[f.blocks[a]];
      g.segment(oa, Jt[a].cols()) += Jt[a].transpose() * r;
      for (std::size_t b = 0; b < f.blocks.size(); ++b)
        H.block(oa, offset[f.blocks[b]], Jt[a].cols(), Jt[b].cols()) += Jt[a].transpose() * Jt[b];
    }
  }
  const int k = n - m;
  const Eigen::MatrixXd Hmm = 0.5 * (H.topLeftCorner(m, m) + H.topLeftCorner(m, m).transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> esm(Hmm);
  const Eigen::VectorXd inv = (esm.eigenvalues().array() > 1e-8).select(esm.eigenvalues().cwiseInverse(), 0.0);
  const Eigen::MatrixXd Hmm_inv = esm.eigenvectors() * inv.asDiagonal() * esm.eigenvectors().transpose();
  const Eigen::MatrixXd Hkm = H.bottomLeftCorner(k, m);
  const Eigen::MatrixXd Hs = H.bottomRightCorner(k, k) - Hkm * Hmm_inv * Hkm.transpose();
  const Eigen::VectorXd gs = g.tail(k) - Hkm * Hmm_inv * g.head(m);
  // The prior's square root from a pivoted LDL^T of Hs = P^T L D L^T P: J = sqrt(D) L^T P, so
  // J^T J = Hs, and r0 = sqrt(D)^-1 L^-1 P gs, so J^T r0 = gs. Pivots without information (at most
  // 1e-8, as the eigenvalues before: directions nothing observed) are dropped. An LDL^T is several times
  // cheaper than the eigendecomposition it replaces (bench/fuser_bench.cpp), with the same H and g.
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(0.5 * (Hs + Hs.transpose()));
  const Eigen::VectorXd D = ldlt.vectorD();
  const Eigen::VectorXd Dsqrt = (D.array() > 1e-8).select(D.cwiseMax(0.0).cwiseSqrt(), 0.0);
  const Eigen::VectorXd DinvSqrt = (Dsqrt.array() > 0).select(Dsqrt.cwiseInverse(), 0.0);
  Eigen::VectorXd Pg = ldlt.transpositionsP() * gs;
  ldlt.matrixL().solveInPlace(Pg);
  MarginalPrior prior;
  for (double* b : kept) {
    prior.blocks.push_back({b, sizeOf[b]});
    prior.x0.emplace_back(b, b + sizeOf[b]);
  }
  prior.r0 = DinvSqrt.asDiagonal() * Pg;
  prior.H = 0.5 * (Hs + Hs.transpose());  // = J^T J up to the pivots dropped above
  prior.g = gs;
  prior.c = prior.r0.squaredNorm();
  if (square_root) {
    // L^T P, with P as a matrix (Eigen's `matrix * transpositions` is not the product with P).
    const Eigen::MatrixXd P = ldlt.transpositionsP() * Eigen::MatrixXd::Identity(k, k);
    const Eigen::MatrixXd LtP = Eigen::MatrixXd(ldlt.matrixU()) * P;
    prior.J = Dsqrt.asDiagonal() * LtP;
  } else {
    prior.r0.resize(0);
  }
  return prior;
}

MarginalPrior marginalPriorOf(const StatePrior& s, double* pose, double* sb) {
  MarginalPrior p;
  p.blocks = {{pose, 7}, {sb, 9}};
  p.x0 = {std::vector<double>(s.pose0, s.pose0 + 7), std::vector<double>(s.sb0, s.sb0 + 9)};
  p.J = s.J0;
  p.r0 = s.r0;
  p.H = p.J.transpose() * p.J;
  p.g = p.J.transpose() * p.r0;
  p.c = p.r0.squaredNorm();
  return p;
}

ceres::CostFunction* makeMarginalPriorCost(const MarginalPrior& prior) { return new MarginalPriorCost(prior); }

}  // namespace metroloc::odometry
