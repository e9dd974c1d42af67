#include "refine/marginal_covariance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace metroloc::refine {

namespace {

// Where a kept block sits: states in [0, n), globals in [n, n + g).
struct Slot {
  std::size_t offset;
  int size;
};

// The lower envelope of a symmetric n x n matrix: row i holds columns first(i) .. i, with first()
// non-decreasing (a monotone profile, which a Cholesky factor keeps: no fill outside it). A run's
// information is wide only where a few keyframes carry many states (the RTK fixes at rest) and
// narrow elsewhere, so the envelope costs sum_i (i - first(i))^2, not n b^2.
class LowerEnvelope {
 public:
  // `first[i]` <= i, non-decreasing.
  explicit LowerEnvelope(std::vector<std::size_t> first) : first_(std::move(first)), off_(first_.size() + 1, 0) {
    for (std::size_t i = 0; i < first_.size(); ++i) off_[i + 1] = off_[i] + (i - first_[i] + 1);
    a_.assign(off_.back(), 0.0);
  }
  std::size_t n() const { return first_.size(); }
  std::size_t first(std::size_t i) const { return first_[i]; }
  double& at(std::size_t i, std::size_t j) { return a_[off_[i] + (j - first_[i])]; }  // first(i) <= j <= i
  double at(std::size_t i, std::size_t j) const { return a_[off_[i] + (j - first_[i])]; }
  bool inside(std::size_t i, std::size_t j) const { return j <= i && j >= first_[i]; }
  // The last row whose envelope reaches column j.
  std::size_t lastRowOf(std::size_t j) const {
    auto it = std::upper_bound(first_.begin(), first_.end(), j);  // first row with first() > j
    return static_cast<std::size_t>(it - first_.begin()) - 1;
  }

  // In place: H = L L^T. False when a pivot is not positive (not positive definite).
  bool factor() {
    const std::size_t n = first_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t fi = first_[i];
      double* ri = &a_[off_[i]];
      for (std::size_t j = fi; j <= i; ++j) {
        const std::size_t k0 = std::max(fi, first_[j]);
        const double* rj = &a_[off_[j]];
        double s = ri[j - fi];
        const double* x = ri + (k0 - fi);
        const double* y = rj + (k0 - first_[j]);
        for (std::size_t k = 0; k < j - k0; ++k) s -= x[k] * y[k];
        if (j == i) {
          if (!(s > 0.0)) return false;
          ri[i - fi] = std::sqrt(s);
        } else {
          ri[j - fi] = s / rj[j - first_[j]];
        }
      }
    }
    return true;
  }
  // x := (L L^T)^-1 x.
  void solve(Eigen::Ref<Eigen::VectorXd> x) const {
    const std::size_t n = first_.size();
    for (std::size_t i = 0; i < n; ++i) {
      double s = x[static_cast<Eigen::Index>(i)];
      for (std::size_t j = first_[i]; j < i; ++j) s -= at(i, j) * x[static_cast<Eigen::Index>(j)];
      x[static_cast<Eigen::Index>(i)] = s / at(i, i);
    }
    for (std::size_t i = n; i-- > 0;) {
      x[static_cast<Eigen::Index>(i)] /= at(i, i);
      for (std::size_t j = first_[i]; j < i; ++j) x[static_cast<Eigen::Index>(j)] -= at(i, j) * x[static_cast<Eigen::Index>(i)];
    }
  }

 private:
  std::vector<std::size_t> first_;
  std::vector<std::size_t> off_;
  std::vector<double> a_;
};

}  // namespace

std::optional<MarginalCovarianceResult> marginalCovariances(ceres::Problem& problem, const std::vector<double*>& states,
                                                            const std::vector<double*>& globals,
                                                            const std::vector<double*>& wanted, std::string* why) {
  auto fail = [&](const std::string& w) -> std::optional<MarginalCovarianceResult> {
    if (why) *why = w;
    return std::nullopt;
  };
  std::unordered_map<const double*, Slot> slot;
  std::size_t n = 0, g = 0;
  for (double* p : states) {
    const int s = problem.ParameterBlockTangentSize(p);
    slot[p] = {n, s};
    n += static_cast<std::size_t>(s);
  }
  for (double* p : globals) {
    const int s = problem.ParameterBlockTangentSize(p);
    slot[p] = {n + g, s};
    g += static_cast<std::size_t>(s);
  }
  if (n == 0) throw std::invalid_argument("marginalCovariances: no state blocks");

  // Group the residual blocks: those of kept blocks only, and those of each eliminated block.
  std::vector<ceres::ResidualBlockId> all, direct;
  problem.GetResidualBlocks(&all);
  std::unordered_map<double*, std::size_t> elimIndex;
  std::vector<double*> elimBlocks;
  std::vector<std::vector<ceres::ResidualBlockId>> elimResiduals;
  std::vector<double*> params;
  auto isKept = [&](double* p) { return slot.count(p) > 0; };
  for (auto id : all) {
    problem.GetParameterBlocksForResidualBlock(id, &params);
    double* elim = nullptr;
    for (double* p : params) {
      if (isKept(p) || problem.IsParameterBlockConstant(p)) continue;
      if (elim && elim != p)
        throw std::invalid_argument("marginalCovariances: a residual block ties two eliminated parameter blocks");
      elim = p;
    }
    if (!elim) {
      direct.push_back(id);
      continue;
    }
    auto [it, fresh] = elimIndex.try_emplace(elim, elimBlocks.size());
    if (fresh) elimBlocks.push_back(elim), elimResiduals.emplace_back();
    elimResiduals[it->second].push_back(id);
  }

  // The envelope: for every residual block and every landmark, the states it ties reach back to
  // the first of them; then made non-decreasing from the end.
  std::vector<std::size_t> first(n);
  for (std::size_t i = 0; i < n; ++i) first[i] = i;
  auto reach = [&](const std::vector<double*>& ps, std::size_t& lo, std::size_t& hi) {
    for (double* p : ps) {
      auto it = slot.find(p);
      if (it == slot.end() || it->second.offset >= n) continue;
      lo = std::min(lo, it->second.offset);
      hi = std::max(hi, it->second.offset + static_cast<std::size_t>(it->second.size) - 1);
    }
  };
  auto cover = [&](std::size_t lo, std::size_t hi) {
    if (lo == SIZE_MAX) return;
    for (std::size_t r = lo; r <= hi; ++r) first[r] = std::min(first[r], lo);
  };
  for (auto id : direct) {
    std::size_t lo = SIZE_MAX, hi = 0;
    problem.GetParameterBlocksForResidualBlock(id, &params);
    reach(params, lo, hi);
    cover(lo, hi);
  }
  for (const auto& ids : elimResiduals) {
    std::size_t lo = SIZE_MAX, hi = 0;
    for (auto id : ids) {
      problem.GetParameterBlocksForResidualBlock(id, &params);
      reach(params, lo, hi);
    }
    cover(lo, hi);
  }
  for (std::size_t i = n - 1; i-- > 0;) first[i] = std::min(first[i], first[i + 1]);
  std::size_t b = 0;
  for (std::size_t i = 0; i < n; ++i) b = std::max(b, i - first[i]);

  LowerEnvelope A(first);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(g));
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(g), static_cast<Eigen::Index>(g));
  // H(rows of block p, cols of block q) += M (the lower triangle of H only; called for every ordered pair).
  auto addH = [&](const Slot& p, const Slot& q, const Eigen::MatrixXd& M) {
    for (int r = 0; r < p.size; ++r)
      for (int c = 0; c < q.size; ++c) {
        const std::size_t i = p.offset + r, j = q.offset + c;
        if (i < j) continue;
        if (i < n) {
          if (!A.inside(i, j)) throw std::logic_error("marginalCovariances: an entry outside the envelope");
          A.at(i, j) += M(r, c);
        }
        else if (j < n) B(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i - n)) += M(r, c);
        else C(static_cast<Eigen::Index>(i - n), static_cast<Eigen::Index>(j - n)) += M(r, c),
             C(static_cast<Eigen::Index>(j - n), static_cast<Eigen::Index>(i - n)) = C(static_cast<Eigen::Index>(i - n), static_cast<Eigen::Index>(j - n));
      }
  };

  // One residual block's tangent Jacobians (robust loss applied), per parameter block.
  struct Jac {
    double* block;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J;
  };
  std::vector<Jac> jac;
  std::vector<double*> jptr;
  std::vector<double> res;
  auto evaluate = [&](ceres::ResidualBlockId id) {
    problem.GetParameterBlocksForResidualBlock(id, &params);
    const int m = problem.GetCostFunctionForResidualBlock(id)->num_residuals();
    jac.resize(params.size());
    jptr.resize(params.size());
    res.resize(static_cast<std::size_t>(m));
    for (std::size_t i = 0; i < params.size(); ++i) {
      jac[i].block = params[i];
      if (problem.IsParameterBlockConstant(params[i])) {
        jac[i].J.resize(0, 0);
        jptr[i] = nullptr;
        continue;
      }
      jac[i].J.resize(m, problem.ParameterBlockTangentSize(params[i]));
      jptr[i] = jac[i].J.data();
    }
    double cost = 0.0;
    if (!problem.EvaluateResidualBlock(id, true, &cost, res.data(), jptr.data()))
      throw std::runtime_error("marginalCovariances: a residual block could not be evaluated");
  };

  for (auto id : direct) {
    evaluate(id);
    for (const auto& a : jac) {
      if (a.J.size() == 0) continue;
      for (const auto& c : jac) {
        if (c.J.size() == 0) continue;
        addH(slot.at(a.block), slot.at(c.block), a.J.transpose() * c.J);
      }
    }
  }
  // Landmarks: H_kk -= H_kl H_ll^-1 H_lk for the kept blocks k they tie.
  for (std::size_t e = 0; e < elimBlocks.size(); ++e) {
    double* lm = elimBlocks[e];
    const int m = problem.ParameterBlockTangentSize(lm);
    Eigen::MatrixXd Hll = Eigen::MatrixXd::Zero(m, m);
    std::vector<std::pair<double*, Eigen::MatrixXd>> coupling;  // kept block, J_k^T J_l
    auto couplingOf = [&](double* p, int rows) -> Eigen::MatrixXd& {
      for (auto& c : coupling)
        if (c.first == p) return c.second;
      coupling.emplace_back(p, Eigen::MatrixXd::Zero(rows, m));
      return coupling.back().second;
    };
    for (auto id : elimResiduals[e]) {
      evaluate(id);
      const Jac* l = nullptr;
      for (const auto& a : jac)
        if (a.block == lm) l = &a;
      Hll += l->J.transpose() * l->J;
      for (const auto& a : jac) {
        if (a.block == lm || a.J.size() == 0) continue;
        couplingOf(a.block, static_cast<int>(a.J.cols())) += a.J.transpose() * l->J;
        for (const auto& c : jac)
          if (c.block != lm && c.J.size() != 0) addH(slot.at(a.block), slot.at(c.block), a.J.transpose() * c.J);
      }
    }
    // Pseudo-inverse: a direction of the landmark nothing observes carries no information to remove.
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hll);
    const double top = std::max(es.eigenvalues().maxCoeff(), 0.0);
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(m);
    for (int i = 0; i < m; ++i)
      if (es.eigenvalues()[i] > 1e-12 * top) inv[i] = 1.0 / es.eigenvalues()[i];
    const Eigen::MatrixXd HllInv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    for (const auto& [p, Gp] : coupling) {
      const Eigen::MatrixXd GpInv = Gp * HllInv;
      for (const auto& [q, Gq] : coupling) addH(slot.at(p), slot.at(q), -GpInv * Gq.transpose());
    }
  }

  if (!A.factor())
    return fail("the states' information is not positive definite (a direction nothing observes)");

  // The globals, by Woodbury: Sigma_AA = A^-1 + U G^-1 U^T, U = A^-1 B, G = C - B^T U.
  Eigen::MatrixXd U = B;
  for (Eigen::Index c = 0; c < U.cols(); ++c) A.solve(U.col(c));
  Eigen::MatrixXd Ginv;
  if (g > 0) {
    const Eigen::MatrixXd G = C - B.transpose() * U;
    Eigen::LLT<Eigen::MatrixXd> llt(G);
    if (llt.info() != Eigen::Success) return fail("the global parameters' information is not positive definite");
    Ginv = llt.solve(Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(g), static_cast<Eigen::Index>(g)));
  }

  // Takahashi's recursion, from the last row: for i <= j,
  //   Sigma_ij = (delta_ij / L_ii - sum_{k = i+1}^{i+b} L_ki Sigma_kj) / L_ii,
  // which needs only Sigma within the band of the rows below i; the last b + 1 rows are kept.
  MarginalCovarianceResult out;
  out.bandwidth = static_cast<int>(b);
  out.unknowns = n;
  out.eliminated_blocks = elimBlocks.size();
  out.covariance.resize(wanted.size());
  std::unordered_map<std::size_t, std::vector<std::size_t>> wantedAt;  // offset -> indices into `wanted`
  for (std::size_t w = 0; w < wanted.size(); ++w) {
    auto it = slot.find(wanted[w]);
    if (it == slot.end() || it->second.offset >= n)
      throw std::invalid_argument("marginalCovariances: a wanted block is not a state block");
    wantedAt[it->second.offset].push_back(w);
  }
  // The window: Sigma over rows and columns i .. i + b, both indexed modulo W (symmetric, kept whole
  // so that each row is one contiguous matrix-vector product).
  const std::size_t W = b + 1;
  std::vector<double> win(W * W, 0.0), l(W), x(W);
  auto S = [&](std::size_t i, std::size_t j) -> double& { return win[(i % W) * W + (j % W)]; };
  for (std::size_t i = n; i-- > 0;) {
    const std::size_t kEnd = A.lastRowOf(i), m = kEnd - i;  // rows below i whose envelope holds column i
    const double lii = A.at(i, i);
    for (std::size_t t = 0; t < m; ++t) l[t] = A.at(i + 1 + t, i);
    // x_j = sum_k L_ki Sigma_kj over k, j in (i, kEnd].
    std::fill(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(m), 0.0);
    for (std::size_t t = 0; t < m; ++t) {
      const double lk = l[t];
      if (lk == 0.0) continue;
      const double* rowk = &win[((i + 1 + t) % W) * W];
      const std::size_t c0 = (i + 1) % W;  // column of j = i + 1; the row wraps at W
      const std::size_t first = std::min(m, W - c0);
      for (std::size_t u = 0; u < first; ++u) x[u] += lk * rowk[c0 + u];
      for (std::size_t u = first; u < m; ++u) x[u] += lk * rowk[u - first];
    }
    double diag = 1.0 / lii;
    for (std::size_t t = 0; t < m; ++t) {
      const double v = -x[t] / lii;
      S(i, i + 1 + t) = v, S(i + 1 + t, i) = v;
      diag -= l[t] * v;
    }
    S(i, i) = diag / lii;
    auto it = wantedAt.find(i);
    if (it == wantedAt.end()) continue;
    const int s = slot.at(wanted[it->second.front()]).size;
    Eigen::MatrixXd M(s, s);
    for (int r = 0; r < s; ++r)
      for (int c = 0; c < s; ++c) M(r, c) = S(i + r, i + c);
    if (g > 0) {
      const Eigen::MatrixXd Ui = U.middleRows(static_cast<Eigen::Index>(i), s);
      M += Ui * Ginv * Ui.transpose();
    }
    for (auto w : it->second) out.covariance[w] = M;
  }
  return out;
}

}  // namespace metroloc::refine
