// marginalCovariances against Ceres' own dense covariance (DENSE_SVD) on small problems shaped like
// a run: a chain of states (one on a quaternion manifold), landmarks each tied to a few states,
// one of them seen much longer (a non-uniform envelope), a global scale, a robust loss.
#include "refine/marginal_covariance.h"

#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

namespace metroloc::refine {
namespace {

// x_{k+1} - x_k = s z (the global s optional), whitened by w.
struct Step {
  Eigen::Vector3d z;
  double w;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* s, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(w) * (b[i] - a[i] - s[0] * T(z[i]));
    return true;
  }
};
// A landmark seen from a state with an attitude: q^-1 (l - x) = z.
struct Sight {
  Eigen::Vector3d z;
  double w;
  template <typename T>
  bool operator()(const T* x, const T* q, const T* l, T* r) const {
    const Eigen::Quaternion<T> Q(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> d(l[0] - x[0], l[1] - x[1], l[2] - x[2]);
    const Eigen::Matrix<T, 3, 1> e = Q.conjugate() * d - z.cast<T>();
    for (int i = 0; i < 3; ++i) r[i] = T(w) * e[i];
    return true;
  }
};
struct Prior3 {
  Eigen::Vector3d z;
  double w;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(w) * (x[i] - T(z[i]));
    return true;
  }
};
struct QuatPrior {
  Eigen::Quaterniond q0;
  double w;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    const Eigen::Quaternion<T> Q(q[3], q[0], q[1], q[2]);
    const Eigen::Quaternion<T> d = q0.cast<T>().conjugate() * Q;
    for (int i = 0; i < 3; ++i) r[i] = T(2.0 * w) * d.vec()[i];
    return true;
  }
};

void compare(bool withGlobal, bool robust, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.5, 2.0);
  const int K = 14, Lm = 20;
  std::vector<std::array<double, 3>> x(K), l(Lm);
  std::vector<std::array<double, 4>> q(K);
  double s = 1.0;
  ceres::Problem P;
  for (int k = 0; k < K; ++k) {
    x[k] = {double(k) + 0.1 * N(rng), 0.1 * N(rng), 0.1 * N(rng)};
    const Eigen::Quaterniond Q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * N(rng), Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized()));
    q[k] = {Q.x(), Q.y(), Q.z(), Q.w()};
    P.AddParameterBlock(x[k].data(), 3);
    P.AddParameterBlock(q[k].data(), 4, new ceres::EigenQuaternionManifold);
  }
  P.AddParameterBlock(&s, 1);
  if (!withGlobal) P.SetParameterBlockConstant(&s);
  P.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior3, 3, 3>(new Prior3{{0, 0, 0}, 2.0}), nullptr, x[0].data());
  for (int k = 0; k < K; ++k)
    P.AddResidualBlock(new ceres::AutoDiffCostFunction<QuatPrior, 3, 4>(new QuatPrior{Eigen::Quaterniond::Identity(), U(rng)}),
                       nullptr, q[k].data());
  for (int k = 0; k + 1 < K; ++k)
    P.AddResidualBlock(new ceres::AutoDiffCostFunction<Step, 3, 3, 3, 1>(new Step{{1.0 + 0.05 * N(rng), 0.05 * N(rng), 0.0}, U(rng)}),
                       robust ? new ceres::HuberLoss(0.5) : nullptr, x[k].data(), x[k + 1].data(), &s);
  for (int j = 0; j < Lm; ++j) {
    const int k0 = j * (K - 3) / Lm;
    l[j] = {double(k0) + 1.0 + N(rng), 2.0 + N(rng), N(rng)};
    const int span = j == 0 ? 7 : 3;  // one wide landmark: the envelope is not a plain band
    for (int k = k0; k < k0 + span; ++k)
      P.AddResidualBlock(new ceres::AutoDiffCostFunction<Sight, 3, 3, 4, 3>(
                             new Sight{{l[j][0] - double(k) + 0.1 * N(rng), l[j][1] + 0.1 * N(rng), l[j][2] + 0.1 * N(rng)}, U(rng)}),
                         robust ? new ceres::HuberLoss(0.5) : nullptr, x[k].data(), q[k].data(), l[j].data());
  }
  // Away from the optimum on purpose: the covariance is of the linearisation where it is asked.
  std::vector<double*> states, globals, wanted;
  for (int k = 0; k < K; ++k) states.push_back(x[k].data()), states.push_back(q[k].data());
  if (withGlobal) globals.push_back(&s);
  for (int k = 0; k < K; k += 3) wanted.push_back(x[k].data()), wanted.push_back(q[k].data());
  std::string why;
  const auto got = marginalCovariances(P, states, globals, wanted, &why);
  ASSERT_TRUE(got.has_value()) << why;
  EXPECT_EQ(got->eliminated_blocks, std::size_t(Lm));
  EXPECT_EQ(got->unknowns, std::size_t(K * 6));

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.apply_loss_function = true;
  ceres::Covariance ref(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (auto* p : wanted) pairs.emplace_back(p, p);
  ASSERT_TRUE(ref.Compute(pairs, &P));
  for (std::size_t w = 0; w < wanted.size(); ++w) {
    Eigen::Matrix3d R;
    ref.GetCovarianceBlockInTangentSpace(wanted[w], wanted[w], R.data());
    ASSERT_EQ(got->covariance[w].rows(), 3);
    EXPECT_LT((got->covariance[w] - R).norm(), 1e-8 * (1.0 + R.norm())) << "block " << w << "\n" << got->covariance[w] << "\n" << R;
  }
}

TEST(MarginalCovariance, MatchesCeresDenseCovariance) {
  for (unsigned seed : {1u, 2u, 3u}) compare(false, false, seed);
}
TEST(MarginalCovariance, WithAGlobalParameterAndRobustLoss) {
  for (unsigned seed : {4u, 5u}) compare(true, true, seed);
}
TEST(MarginalCovariance, ReportsAnUnobservedDirection) {
  double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, s = 1.0;
  ceres::Problem P;
  P.AddParameterBlock(&s, 1);
  P.SetParameterBlockConstant(&s);
  // Only the difference of a and b is observed: where they are is not.
  P.AddResidualBlock(new ceres::AutoDiffCostFunction<Step, 3, 3, 3, 1>(new Step{{1, 0, 0}, 1.0}), nullptr, a, b, &s);
  std::string why;
  EXPECT_FALSE(marginalCovariances(P, {a, b}, {}, {a}, &why).has_value());
  EXPECT_NE(why.find("not positive definite"), std::string::npos);
}

}  // namespace
}  // namespace metroloc::refine
