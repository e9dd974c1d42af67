#include "odometry/dense_window_solver.h"

#include <ceres/cost_function.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "odometry/marginalization.h"  // RowMatrix
#include "odometry/state_prior.h"      // poseTangentJacobian
#include "odometry/window_prior.h"

namespace metroloc::odometry {

namespace {

struct Block {
  double* values = nullptr;
  int ambient = 0, tangent = 0, offset = 0;  // offset: in the tangent vector
  bool pose = false;
};

struct Factor {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<int> blocks;  // indices into the solver's blocks
};

// x <- x [+] delta for a pose: p + dp, q = exp(dtheta) q (rotation vector, left).
void plusPose(const double* x, const double* delta, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = x[i] + delta[i];
  const Eigen::Vector3d w(delta[3], delta[4], delta[5]);
  const double angle = w.norm();
  const Eigen::Quaterniond dq =
      angle > 1e-12 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) : Eigen::Quaterniond(1, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
  Eigen::Quaterniond q = (dq * Eigen::Quaterniond(x[6], x[3], x[4], x[5])).normalized();
  out[3] = q.x(), out[4] = q.y(), out[5] = q.z(), out[6] = q.w();
}

}  // namespace

struct DenseWindowSolver::Impl {
  std::vector<Block> blocks;
  std::unordered_map<const double*, int> index;
  std::vector<Factor> factors;
  const MarginalPrior* prior = nullptr;
  std::vector<int> priorBlocks;  // the prior's blocks, as indices
  int n = 0;                     // tangent size
  // Workspaces, kept from one solve to the next (a 150 x 150 matrix allocated anew each time costs
  // page faults and copies comparable to the solve).
  Eigen::MatrixXd H, A, Hp;  // H, A: upper triangles only
  Eigen::VectorXd g, gp;
  Eigen::LLT<Eigen::MatrixXd, Eigen::Upper> llt;
  std::vector<int> priorOffset;  // per prior block: its offset in the prior's tangent
  std::vector<RowMatrix> J;
  std::vector<Eigen::MatrixXd> Jt;
  std::vector<double*> jac;
  std::vector<const double*> params;
  Eigen::VectorXd r;

  void add(double* values, int ambient, int tangent, bool pose) {
    if (index.count(values)) return;
    index[values] = static_cast<int>(blocks.size());
    blocks.push_back({values, ambient, tangent, n, pose});
    n += tangent;
  }

  // The cost (1/2 the squared norm) at the current values; with `normal`, also the normal
  // equations in H (upper triangle) and g (J^T J and J^T r in the solver's tangent).
  double evaluate(bool normal) {
    double cost = 0.0;
    if (normal) H.setZero(n, n), g.setZero(n);
    for (const Factor& f : factors) {
      const int nr = f.cost->num_residuals();
      const std::size_t nb = f.blocks.size();
      r.resize(nr);
      params.resize(nb);
      for (std::size_t b = 0; b < nb; ++b) params[b] = blocks[f.blocks[b]].values;
      if (!normal) {
        if (!f.cost->Evaluate(params.data(), r.data(), nullptr)) return std::numeric_limits<double>::infinity();
        cost += 0.5 * r.squaredNorm();
        continue;
      }
      J.resize(nb), Jt.resize(nb), jac.resize(nb);
      for (std::size_t b = 0; b < nb; ++b) {
        J[b].resize(nr, blocks[f.blocks[b]].ambient);
        jac[b] = J[b].data();
      }
      if (!f.cost->Evaluate(params.data(), r.data(), jac.data())) return std::numeric_limits<double>::infinity();
      cost += 0.5 * r.squaredNorm();
      for (std::size_t b = 0; b < nb; ++b) {
        const Block& B = blocks[f.blocks[b]];
        if (B.pose)
          Jt[b].noalias() = J[b].lazyProduct(poseTangentJacobian(B.values));  // small: no GEMM packing
        else
          Jt[b] = J[b];
      }
      for (std::size_t a = 0; a < nb; ++a) {
        const Block& A = blocks[f.blocks[a]];
        g.segment(A.offset, A.tangent).noalias() += Jt[a].transpose().lazyProduct(r);
        for (std::size_t b = a; b < nb; ++b) {
          const Block& B = blocks[f.blocks[b]];
          if (A.offset <= B.offset)
            H.block(A.offset, B.offset, A.tangent, B.tangent).noalias() += Jt[a].transpose().lazyProduct(Jt[b]);
          else
            H.block(B.offset, A.offset, B.tangent, A.tangent).noalias() += Jt[b].transpose().lazyProduct(Jt[a]);
        }
      }
    }
    if (prior && prior->H.size() > 0) {
      if (!normal) {
        cost += priorCost(*prior);
      } else {
        double c = 0.0;
        priorNormalEquations(*prior, Hp, gp, c);
        cost += c;
        // Scattered into the solver's order (upper triangle).
        for (std::size_t a = 0; a < prior->blocks.size(); ++a) {
          const Block& A = blocks[priorBlocks[a]];
          g.segment(A.offset, A.tangent) += gp.segment(priorOffset[a], A.tangent);
          for (std::size_t b = 0; b < prior->blocks.size(); ++b) {
            const Block& B = blocks[priorBlocks[b]];
            if (A.offset <= B.offset)
              H.block(A.offset, B.offset, A.tangent, B.tangent) += Hp.block(priorOffset[a], priorOffset[b], A.tangent, B.tangent);
          }
        }
      }
    }
    return cost;
  }

  void save(std::vector<double>& x) const {
    x.clear();
    for (const Block& b : blocks) x.insert(x.end(), b.values, b.values + b.ambient);
  }
  void restore(const std::vector<double>& x) const {
    std::size_t o = 0;
    for (const Block& b : blocks) {
      std::copy(x.begin() + o, x.begin() + o + b.ambient, b.values);
      o += b.ambient;
    }
  }
  // values <- saved [+] delta
  void plus(const std::vector<double>& x, const Eigen::VectorXd& delta) const {
    std::size_t o = 0;
    for (const Block& b : blocks) {
      if (b.pose)
        plusPose(x.data() + o, delta.data() + b.offset, b.values);
      else
        for (int i = 0; i < b.ambient; ++i) b.values[i] = x[o + i] + delta[b.offset + i];
      o += b.ambient;
    }
  }
};

DenseWindowSolver::DenseWindowSolver() : impl_(new Impl) {}
DenseWindowSolver::~DenseWindowSolver() = default;

void DenseWindowSolver::addPoseBlock(double* pose) { impl_->add(pose, 7, 6, true); }
void DenseWindowSolver::addEuclideanBlock(double* values, int size) { impl_->add(values, size, size, false); }

void DenseWindowSolver::addFactor(ceres::CostFunction* cost, std::vector<double*> blocks) {
  Factor f;
  f.cost.reset(cost);
  for (double* b : blocks) f.blocks.push_back(impl_->index.at(b));
  impl_->factors.push_back(std::move(f));
}

void DenseWindowSolver::setPrior(const MarginalPrior* prior) {
  impl_->prior = prior;
  impl_->priorBlocks.clear();
  if (prior)
    for (const auto& b : prior->blocks) impl_->priorBlocks.push_back(impl_->index.at(b.values));
}

void DenseWindowSolver::clear() {
  Impl& I = *impl_;
  I.blocks.clear();
  I.index.clear();
  I.factors.clear();
  I.prior = nullptr;
  I.priorBlocks.clear();
  I.n = 0;
}

DenseSolveSummary DenseWindowSolver::solve(int max_iterations, double initial_trust_region) {
  Impl& I = *impl_;
  DenseSolveSummary s;
  if (I.prior) {
    I.priorOffset.clear();
    int o = 0;
    for (const auto& b : I.prior->blocks) {
      I.priorOffset.push_back(o);
      o += b.size == 7 ? 6 : b.size;
    }
  }
  double cost = I.evaluate(true);
  s.initial_cost = s.final_cost = cost;
  s.iterations = 1;
  if (!std::isfinite(cost) || I.n == 0) return s;
  double radius = initial_trust_region, decrease = 2.0;
  std::vector<double> x;
  Eigen::VectorXd delta;
  bool factored = false, chord = false;
  for (int it = 0; it < max_iterations; ++it) {
    if (I.g.lpNorm<Eigen::Infinity>() <= 1e-10) break;  // Ceres's gradient_tolerance
    // Ceres's LM: (J^T J + diag(J^T J) / radius) delta = -J^T r, the diagonal clamped to [1e-6, 1e32].
    // After a successful step the factorization is kept (a chord step: the window starts close to
    // its solution, and one more step mostly only shows that it has converged; a second
    // factorization of the 150 x 150 system would be a third of the update). A chord step that
    // fails is retried with a new factorization.
    if (!factored) {
      I.A = I.H;
      I.A.diagonal() += I.H.diagonal().cwiseMax(1e-6).cwiseMin(1e32) / radius;
      I.llt.compute(I.A);
      factored = true;
    }
    if (I.llt.info() != Eigen::Success) {
      factored = false;
      ++s.iterations;
      radius /= decrease, decrease *= 2.0;
      continue;
    }
    delta = -I.llt.solve(I.g);
    I.save(x);
    double xnorm = 0.0;
    for (double v : x) xnorm += v * v;
    if (delta.norm() <= 1e-8 * (std::sqrt(xnorm) + 1e-8)) break;  // parameter_tolerance
    I.plus(x, delta);
    const double newCost = I.evaluate(false);
    const double modelDecrease = -(I.g.dot(delta) + 0.5 * delta.dot(I.H.selfadjointView<Eigen::Upper>() * delta));
    const double rho = modelDecrease > 0 ? (cost - newCost) / modelDecrease : -1.0;
    if (!(std::isfinite(newCost) && newCost < cost && rho > 1e-3)) {
      ++s.iterations;
      I.restore(x);
      if (chord) {
        chord = false;  // the same step again with the current Hessian
      } else {
        radius /= decrease, decrease *= 2.0;
      }
      factored = false;
      continue;
    }
    const double relative = (cost - newCost) / cost;
    // As Ceres counts: a step that meets the function tolerance ends the solve uncounted.
    if (relative <= 1e-6) {
      s.final_cost = newCost;
      break;
    }
    ++s.iterations;
    if (!chord) radius = std::min(1e16, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3)));
    decrease = 2.0;
    chord = true;
    cost = I.evaluate(true);
    s.final_cost = cost;
  }
  return s;
}

}  // namespace metroloc::odometry
