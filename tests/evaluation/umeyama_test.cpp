#include "evaluation/umeyama.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace metroloc::evaluation {
namespace {

Eigen::Matrix3Xd randomPoints(int n, std::mt19937& rng, double spread_m = 50.0) {
  std::uniform_real_distribution<double> u(-spread_m, spread_m);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) << u(rng), u(rng), 0.2 * u(rng);
  return p;
}

double angleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

const Eigen::Matrix3d kR = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.5, 1.0).normalized()).toRotationMatrix();
const Eigen::Vector3d kT(12.0, -3.5, 0.8);

TEST(Umeyama, RecoversAKnownRigidMotionExactly) {
  std::mt19937 rng(1);
  const Eigen::Matrix3Xd source = randomPoints(100, rng);
  const Eigen::Matrix3Xd target = (kR * source).colwise() + kT;
  const Similarity3 S = umeyamaAlignment(source, target, false);
  EXPECT_LT(angleBetween(S.R, kR), 1e-12);
  EXPECT_LT((S.t - kT).norm(), 1e-11);
  EXPECT_EQ(S.scale, 1.0);
  EXPECT_NEAR(S.R.determinant(), 1.0, 1e-12);
}

TEST(Umeyama, RecoversAKnownScaleOnlyWhenAsked) {
  std::mt19937 rng(2);
  const Eigen::Matrix3Xd source = randomPoints(100, rng);
  const Eigen::Matrix3Xd target = ((2.5 * kR) * source).colwise() + kT;
  const Similarity3 sim3 = umeyamaAlignment(source, target, true);
  EXPECT_NEAR(sim3.scale, 2.5, 1e-12);
  EXPECT_LT(angleBetween(sim3.R, kR), 1e-12);
  EXPECT_LT((sim3.t - kT).norm(), 1e-10);
  const Similarity3 se3 = umeyamaAlignment(source, target, false);
  EXPECT_EQ(se3.scale, 1.0);
  EXPECT_LT(angleBetween(se3.R, kR), 1e-12);  // the rotation does not depend on the scale
  double residual = 0.0;
  for (int i = 0; i < source.cols(); ++i) residual += (target.col(i) - se3.apply(source.col(i))).squaredNorm();
  EXPECT_GT(residual, 1.0);
}

TEST(Umeyama, WithNoiseIsTheLeastSquaresSolutionAndAgreesWithEigens) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Eigen::Matrix3Xd source = randomPoints(2000, rng);
  Eigen::Matrix3Xd target = ((1.3 * kR) * source).colwise() + kT;
  for (int i = 0; i < target.cols(); ++i) target.col(i) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));

  for (bool with_scale : {false, true}) {
    const Similarity3 S = umeyamaAlignment(source, target, with_scale);
    // Eigen's own implementation of the same closed form, as an independent check.
    const Eigen::Matrix4d E = Eigen::umeyama(source, target, with_scale);
    const double eigen_scale = std::cbrt(E.topLeftCorner<3, 3>().determinant());
    EXPECT_NEAR(S.scale, eigen_scale, 1e-9);
    EXPECT_LT((S.scale * S.R - E.topLeftCorner<3, 3>()).norm(), 1e-9);
    EXPECT_LT((S.t - E.topRightCorner<3, 1>()).norm(), 1e-8);

    // Least squares: no worse than the true transform, and no worse than small perturbations of it.
    auto cost = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double s) {
      const Eigen::Matrix3Xd predicted = ((s * R) * source).colwise() + t;
      return (target - predicted).squaredNorm();
    };
    const double best = cost(S.R, S.t, S.scale);
    EXPECT_LE(best, cost(kR, kT, with_scale ? 1.3 : S.scale) + 1e-9);
    const Eigen::Matrix3d nudge = Eigen::AngleAxisd(1e-3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT(best, cost(nudge * S.R, S.t, S.scale));
    EXPECT_LT(best, cost(S.R, S.t + Eigen::Vector3d(0.01, 0, 0), S.scale));
    if (with_scale) {
      EXPECT_NEAR(S.scale, 1.3, 1e-3);
      EXPECT_LT(best, cost(S.R, S.t, S.scale * 1.001));
      EXPECT_LT(best, cost(S.R, S.t, S.scale / 1.001));
    }
    // The residual is the noise: 3 sigma^2 per point.
    if (with_scale) {
      EXPECT_NEAR(best / static_cast<double>(source.cols()), 3 * 0.05 * 0.05, 0.1 * 3 * 0.05 * 0.05);
    }
  }
}

TEST(Umeyama, NeverReturnsAReflection) {
  // A mirrored point set is best matched by a reflection; Umeyama's sign correction keeps R proper.
  std::mt19937 rng(4);
  const Eigen::Matrix3Xd source = randomPoints(50, rng);
  Eigen::Matrix3Xd target = source;
  target.row(2) *= -1.0;
  const Similarity3 S = umeyamaAlignment(source, target, true);
  EXPECT_NEAR(S.R.determinant(), 1.0, 1e-12);
  EXPECT_LT((S.R.transpose() * S.R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(Umeyama, RejectsDegenerateAndMismatchedInput) {
  Eigen::Matrix3Xd line(3, 10);
  for (int i = 0; i < 10; ++i) line.col(i) = Eigen::Vector3d(1.0, 2.0, 3.0) * i;
  EXPECT_THROW(umeyamaAlignment(line, line, false), std::invalid_argument);
  const Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 10);
  EXPECT_THROW(umeyamaAlignment(same, same, true), std::invalid_argument);
  std::mt19937 rng(5);
  EXPECT_THROW(umeyamaAlignment(randomPoints(10, rng), randomPoints(11, rng), false), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::evaluation
