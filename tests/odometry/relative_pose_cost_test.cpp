// The relative-pose factor's analytic Jacobians (RelativePoseCost) against the autodiff functor
// (RelativePoseFactor): the same residuals, and the same Jacobians on the pose manifold, both in
// Ceres's tangent (EigenQuaternionManifold) and in the rotation vector of the marginalization
// (poseTangentJacobian), for random poses, random whitening and both signs of the quaternions.
#include "odometry/relative_pose_factor.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "odometry/state_prior.h"

namespace metroloc::odometry {
namespace {

using RowJ = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;

Eigen::Isometry3d randomPose(std::mt19937_64& rng, double angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle * n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(30.0 * n(rng), 30.0 * n(rng), 3.0 * n(rng));
  return T;
}

void setPose(double* pose, const Eigen::Isometry3d& T, bool flip) {
  Eigen::Quaterniond q(T.linear());
  if (flip) q.coeffs() = -q.coeffs();
  for (int i = 0; i < 3; ++i) pose[i] = T.translation()[i];
  pose[3] = q.x(), pose[4] = q.y(), pose[5] = q.z(), pose[6] = q.w();
}

void evaluate(const ceres::CostFunction& c, double* pi, double* pj, Eigen::Matrix<double, 6, 1>& r, RowJ& Ji, RowJ& Jj) {
  const double* params[2] = {pi, pj};
  double* jac[2] = {Ji.data(), Jj.data()};
  ASSERT_TRUE(c.Evaluate(params, r.data(), jac));
}

TEST(RelativePoseCost, MatchesTheAutodiffFactorOnTheManifold) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const ceres::EigenQuaternionManifold quaternion;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Isometry3d Ti = randomPose(rng, 1.5), Tj = Ti * randomPose(rng, 0.2);
    // The measurement: the true motion with an error, large on some trials (up to a radian off).
    const Eigen::Isometry3d Tij = (Ti.inverse() * Tj) * randomPose(rng, trial % 4 == 0 ? 1.0 : 0.01);
    Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity() * 100.0;
    for (int a = 0; a < 6; ++a)
      for (int b = a; b < 6; ++b) S(a, b) += 10.0 * n(rng);
    double pi[7], pj[7];
    setPose(pi, Ti, trial % 3 == 1);
    setPose(pj, Tj, trial % 5 == 2);
    std::unique_ptr<ceres::CostFunction> analytic(RelativePoseCost::Create(Tij, S)), autodiff(RelativePoseFactor::CreateAutoDiff(Tij, S));
    Eigen::Matrix<double, 6, 1> ra, rd;
    RowJ Jia, Jja, Jid, Jjd;
    evaluate(*analytic, pi, pj, ra, Jia, Jja);
    evaluate(*autodiff, pi, pj, rd, Jid, Jjd);
    EXPECT_LT((ra - rd).norm(), 1e-9 * (1.0 + rd.norm())) << trial;
    for (int b = 0; b < 2; ++b) {
      const double* pose = b == 0 ? pi : pj;
      const RowJ& Ja = b == 0 ? Jia : Jja;
      const RowJ& Jd = b == 0 ? Jid : Jjd;
      // The marginalization's tangent (rotation vector).
      const Eigen::Matrix<double, 7, 6> P = poseTangentJacobian(pose);
      const Eigen::Matrix<double, 6, 6> Ta = Ja * P, Td = Jd * P;
      EXPECT_LT((Ta - Td).norm(), 1e-8 * (1.0 + Td.norm())) << "trial " << trial << " block " << b;
      // Ceres's tangent: the translation as it is, the quaternion through its manifold.
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor> Pq;
      ASSERT_TRUE(quaternion.PlusJacobian(pose + 3, Pq.data()));
      const Eigen::Matrix<double, 6, 3> Ca = Ja.rightCols<4>() * Pq, Cd = Jd.rightCols<4>() * Pq;
      EXPECT_LT((Ca - Cd).norm(), 1e-8 * (1.0 + Cd.norm())) << "trial " << trial << " block " << b;
      EXPECT_LT((Ja.leftCols<3>() - Jd.leftCols<3>()).norm(), 1e-9 * (1.0 + Jd.leftCols<3>().norm()));
    }
  }
}

// The residual's rotation part changes sign with the quaternion (q and -q are one rotation) only
// through its w >= 0 convention: the analytic cost follows it, including where r.w() is negative
// before the flip (a measurement more than 180 degrees from the motion's quaternion sign).
TEST(RelativePoseCost, TheQuaternionSignDoesNotChangeTheResidual) {
  std::mt19937_64 rng(9);
  const Eigen::Isometry3d Ti = randomPose(rng, 1.0), Tj = Ti * randomPose(rng, 0.3);
  const Eigen::Isometry3d Tij = (Ti.inverse() * Tj) * randomPose(rng, 0.05);
  std::unique_ptr<ceres::CostFunction> c(RelativePoseCost::Create(Tij, Eigen::Matrix<double, 6, 6>::Identity()));
  Eigen::Matrix<double, 6, 1> r[4];
  RowJ Ji, Jj;
  for (int k = 0; k < 4; ++k) {
    double pi[7], pj[7];
    setPose(pi, Ti, k & 1);
    setPose(pj, Tj, k & 2);
    evaluate(*c, pi, pj, r[k], Ji, Jj);
  }
  for (int k = 1; k < 4; ++k) EXPECT_LT((r[k] - r[0]).norm(), 1e-12);
  EXPECT_LT(r[0].tail<3>().norm(), 0.3);  // a small rotation error, not 2 pi off
}

}  // namespace
}  // namespace metroloc::odometry
