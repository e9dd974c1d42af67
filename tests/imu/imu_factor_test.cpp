#include "imu/imu_factor.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "geometry/so3.h"
#include "imu/imu_fixture.h"

namespace metroloc::imu {
namespace {

using testing::ImuRun;

struct States {
  double pose_i[7], sb_i[9], pose_j[7], sb_j[9];
};

void setPose(double* pose, const sim::BodyState& b) {
  const Eigen::Quaterniond q(b.R_world_imu);
  pose[0] = b.p_world_imu.x();
  pose[1] = b.p_world_imu.y();
  pose[2] = b.p_world_imu.z();
  pose[3] = q.x();
  pose[4] = q.y();
  pose[5] = q.z();
  pose[6] = q.w();
}

States truthStates(const ImuRun& run, double t0, double t1) {
  States s{};
  setPose(s.pose_i, run.traj.at(t0));
  setPose(s.pose_j, run.traj.at(t1));
  for (int k = 0; k < 3; ++k) {
    s.sb_i[k] = run.traj.at(t0).v_world[k];
    s.sb_j[k] = run.traj.at(t1).v_world[k];
  }
  return s;
}

TEST(ImuFactor, ResidualIsSmallAtTheTruth) {
  const ImuRun run;
  ImuPreintegrator pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise{});
  for (const auto& m : run.readings(25.0, 26.0)) pre.integrate(m);
  const ImuFactor f(&pre, run.g);
  States s = truthStates(run, 25.0, 26.0);
  double r[15];
  ASSERT_TRUE(f(s.pose_i, s.sb_i, s.pose_j, s.sb_j, r));
  // Whitened: under one sigma of the IMU's own noise.
  for (int k = 0; k < 15; ++k) EXPECT_LT(std::abs(r[k]), 1.0) << k;
  // A 5 cm error of the end position is many sigmas.
  s.pose_j[0] += 0.05;
  ASSERT_TRUE(f(s.pose_i, s.sb_i, s.pose_j, s.sb_j, r));
  double norm2 = 0;
  for (double x : r) norm2 += x * x;
  EXPECT_GT(std::sqrt(norm2), 20.0);
}

TEST(ImuFactor, AutodiffJacobiansMatchNumericDifferentiation) {
  const ImuRun run;
  ImuPreintegrator pre(Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0.001, 0), ImuNoise{});
  for (const auto& m : run.readings(30.0, 30.5)) pre.integrate(m);
  States s = truthStates(run, 30.0, 30.5);
  s.sb_i[3] = 0.012;  // biases off the linearisation point exercise the corrections
  s.sb_i[7] = 0.0013;
  s.sb_j[3] = 0.011;
  std::unique_ptr<ceres::CostFunction> ad(ImuFactor::Create(&pre, run.g));
  ceres::NumericDiffOptions nopt;
  std::unique_ptr<ceres::CostFunction> nd(
      new ceres::NumericDiffCostFunction<ImuFactor, ceres::RIDDERS, 15, 7, 9, 7, 9>(
          new ImuFactor(&pre, run.g), ceres::TAKE_OWNERSHIP, 15, nopt));
  double* params[4] = {s.pose_i, s.sb_i, s.pose_j, s.sb_j};
  const int sizes[4] = {7, 9, 7, 9};
  double ra[15], rn[15];
  std::vector<std::vector<double>> ja(4), jn(4);
  double* pa[4];
  double* pn[4];
  for (int b = 0; b < 4; ++b) {
    ja[b].resize(15 * sizes[b]);
    jn[b].resize(15 * sizes[b]);
    pa[b] = ja[b].data();
    pn[b] = jn[b].data();
  }
  ASSERT_TRUE(ad->Evaluate(params, ra, pa));
  ASSERT_TRUE(nd->Evaluate(params, rn, pn));
  for (int b = 0; b < 4; ++b)
    for (int k = 0; k < 15 * sizes[b]; ++k)
      EXPECT_NEAR(ja[b][k], jn[b][k], 1e-5 * std::max(1.0, std::abs(jn[b][k]))) << "block " << b << " entry " << k;
}

// The analytic Jacobians (ImuCost) against the autodiff factor on the pose manifold (Ceres's
// quaternion tangent) and in the speed-bias blocks, at the truth and off it: disturbed poses and
// velocities, biases far from the linearisation point (a gyro bias change of 0.02 rad/s makes the
// correction's rotation large enough for its right Jacobian to matter), quaternions of either sign.
TEST(ImuCost, AnalyticJacobiansMatchTheAutodiffFactor) {
  const ImuRun run;
  const ceres::EigenQuaternionManifold quaternion;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const double t0 = 20.0 + 0.7 * trial;
    ImuPreintegrator pre(Eigen::Vector3d(0.01, -0.02, 0.005), Eigen::Vector3d(0.001, 0.0, -0.002), ImuNoise{});
    for (const auto& m : run.readings(t0, t0 + 1.0)) pre.integrate(m);
    States s = truthStates(run, t0, t0 + 1.0);
    if (trial > 0) {
      for (double* pose : {s.pose_i, s.pose_j}) {
        for (int k = 0; k < 3; ++k) pose[k] += 0.2 * n(rng);
        Eigen::Map<Eigen::Quaterniond> q(pose + 3);
        q = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized())) * q;
        if (trial % 3 == 0) q.coeffs() = -q.coeffs();
      }
      for (double* sb : {s.sb_i, s.sb_j}) {
        for (int k = 0; k < 3; ++k) sb[k] += 0.3 * n(rng);
        for (int k = 3; k < 6; ++k) sb[k] += 0.05 * n(rng);
        for (int k = 6; k < 9; ++k) sb[k] += 0.02 * n(rng);
      }
    }
    std::unique_ptr<ceres::CostFunction> ad(ImuFactor::Create(&pre, run.g)), an(ImuCost::Create(&pre, run.g));
    double* params[4] = {s.pose_i, s.sb_i, s.pose_j, s.sb_j};
    const int sizes[4] = {7, 9, 7, 9};
    using Jac = Eigen::Matrix<double, 15, Eigen::Dynamic, Eigen::RowMajor>;
    std::vector<Jac> Ja(4), Jd(4);
    double *pa[4], *pd[4];
    for (int b = 0; b < 4; ++b) {
      Ja[b].resize(15, sizes[b]), Jd[b].resize(15, sizes[b]);
      pa[b] = Ja[b].data(), pd[b] = Jd[b].data();
    }
    Eigen::Matrix<double, 15, 1> ra, rd;
    ASSERT_TRUE(an->Evaluate(params, ra.data(), pa));
    ASSERT_TRUE(ad->Evaluate(params, rd.data(), pd));
    EXPECT_LT((ra - rd).norm(), 1e-9 * (1.0 + rd.norm())) << trial;
    for (int b = 0; b < 4; ++b) {
      if (sizes[b] == 9) {
        EXPECT_LT((Ja[b] - Jd[b]).norm(), 1e-7 * (1.0 + Jd[b].norm())) << "trial " << trial << " block " << b;
        continue;
      }
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor> P;
      ASSERT_TRUE(quaternion.PlusJacobian(params[b] + 3, P.data()));
      EXPECT_LT((Ja[b].leftCols(3) - Jd[b].leftCols(3)).norm(), 1e-7 * (1.0 + Jd[b].norm())) << "trial " << trial << " block " << b;
      const Eigen::MatrixXd Ta = Ja[b].rightCols(4) * P, Td = Jd[b].rightCols(4) * P;
      EXPECT_LT((Ta - Td).norm(), 1e-7 * (1.0 + Td.norm())) << "trial " << trial << " block " << b;
    }
  }
}

// With the start fixed, a solve recovers the end state from a disturbed guess.
TEST(ImuFactor, SolvesForTheEndState) {
  const ImuRun run;
  ImuPreintegrator pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise{});
  for (const auto& m : run.readings(22.0, 23.0)) pre.integrate(m);
  const States truth = truthStates(run, 22.0, 23.0);
  States s = truth;
  s.pose_j[0] += 0.3;
  s.pose_j[2] -= 0.2;
  s.sb_j[1] += 0.1;
  ceres::Problem problem;
  problem.AddResidualBlock(ImuFactor::Create(&pre, run.g), nullptr, s.pose_i, s.sb_i, s.pose_j, s.sb_j);
  problem.SetManifold(s.pose_i, makePoseManifold());
  problem.SetManifold(s.pose_j, makePoseManifold());
  problem.SetParameterBlockConstant(s.pose_i);
  problem.SetParameterBlockConstant(s.sb_i);
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary sum;
  ceres::Solve(o, &problem, &sum);
  ASSERT_TRUE(sum.IsSolutionUsable());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.pose_j[k], truth.pose_j[k], 2e-3);
    EXPECT_NEAR(s.sb_j[k], truth.sb_j[k], 2e-3);
  }
}

}  // namespace
}  // namespace metroloc::imu
