// The window marginalization of the VIO (odometry/window_prior.h): eliminating the oldest state
// and the inverse depths of the features anchored in it leaves a prior on the other states under
// which solving them alone gives what solving everything jointly gave; the prior's analytic
// Jacobian matches numeric differentiation.
#include "odometry/window_prior.h"

#include <gtest/gtest.h>

#include <random>

#include "imu/imu_factor.h"
#include "odometry/lidar_factors.h"
#include "odometry/state_prior.h"
#include "odometry/vision_factors.h"

namespace metroloc::odometry {
namespace {

void setPose(double* pose, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  for (int i = 0; i < 3; ++i) pose[i] = T.translation()[i];
  pose[3] = q.x(), pose[4] = q.y(), pose[5] = q.z(), pose[6] = q.w();
}

TEST(WindowPrior, MarginalisingStateAndLandmarksReproducesTheJointSolution) {
  const Eigen::Vector3d g(0, 0, -9.81);
  // Three states 0.5 s apart, moving forward at 1 m/s and turning slowly; a forward camera.
  std::vector<std::unique_ptr<imu::ImuPreintegrator>> pre;
  for (int k = 0; k < 2; ++k) {
    pre.emplace_back(new imu::ImuPreintegrator(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), imu::ImuNoise{}));
    for (int i = 0; i <= 100; ++i) {
      imu::ImuMeasurement m;
      m.t_s = i * 0.005;
      m.gyro_rad_s = Eigen::Vector3d(0, 0, 0.02);
      m.accel_m_s2 = Eigen::Vector3d(0.0, 0.02, 9.81);
      pre.back()->integrate(m);
    }
  }
  double pose[3][7], sb[3][9];
  std::vector<Eigen::Isometry3d> truth(3);
  for (int k = 0; k < 3; ++k) {
    truth[k] = Eigen::Isometry3d::Identity();
    truth[k].linear() = Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    truth[k].translation() = Eigen::Vector3d(0.5 * k, 0.0025 * k * k, 0);
    setPose(pose[k], truth[k]);
    const double v[9] = {1, 0.01 * k, 0, 0, 0, 0, 0, 0, 0};
    std::copy(v, v + 9, sb[k]);
  }
  Eigen::Isometry3d T_imu_camera = Eigen::Isometry3d::Identity();
  T_imu_camera.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z forward, x right, y down
  T_imu_camera.translation() = Eigen::Vector3d(0.7, 0, 0.2);
  // Landmarks ahead, seen from all three states (noisy), anchored in state 0.
  std::mt19937 rng(4);
  std::normal_distribution<double> px(0.0, 1.0 / 500.0);
  std::uniform_real_distribution<double> u(-2, 2), d(6, 20);
  struct Landmark {
    Eigen::Vector2d xy[3];
    double lambda;
  };
  std::vector<Landmark> lms(12);
  for (auto& l : lms) {
    const Eigen::Vector3d p_world(d(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d c = (truth[k] * T_imu_camera).inverse() * p_world;
      l.xy[k] = c.head<2>() / c.z() + Eigen::Vector2d(px(rng), px(rng));
    }
    l.lambda = 1.0 / ((truth[0] * T_imu_camera).inverse() * p_world).z() * 1.05;
  }
  StatePrior start;
  std::copy(pose[0], pose[0] + 7, start.pose0);
  std::copy(sb[0], sb[0] + 9, start.sb0);
  Vector15d sig;
  sig << 0.05, 0.05, 0.05, 0.01, 0.01, 0.02, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4;
  start.J0 = sig.cwiseInverse().asDiagonal();
  const double w = 500.0 / 1.5;
  Eigen::Isometry3d m2 = truth[2];
  m2.translation() += Eigen::Vector3d(0.03, -0.02, 0.01);
  const Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity() * 20.0;

  auto addAll = [&](ceres::Problem& p, bool withState0) {
    for (int k = withState0 ? 0 : 1; k < 3; ++k) {
      p.AddParameterBlock(pose[k], 7, imu::makePoseManifold());
      p.AddParameterBlock(sb[k], 9);
    }
    p.AddResidualBlock(imu::ImuFactor::Create(pre[1].get(), g), nullptr, pose[1], sb[1], pose[2], sb[2]);
    p.AddResidualBlock(PosePriorFactor::Create(m2, S), nullptr, pose[2]);
  };
  ceres::Problem joint;
  addAll(joint, true);
  joint.AddResidualBlock(StatePriorFactor::Create(start), nullptr, pose[0], sb[0]);
  joint.AddResidualBlock(imu::ImuFactor::Create(pre[0].get(), g), nullptr, pose[0], sb[0], pose[1], sb[1]);
  for (auto& l : lms)
    for (int k = 1; k < 3; ++k)
      joint.AddResidualBlock(ReprojectionFactor::Create(l.xy[0], l.xy[k], T_imu_camera, w), new ceres::CauchyLoss(1.0),
                             pose[0], pose[k], &l.lambda);
  ceres::Solver::Options o;
  o.max_num_iterations = 100;
  o.function_tolerance = o.gradient_tolerance = o.parameter_tolerance = 1e-15;
  ceres::Solver::Summary s;
  ceres::Solve(o, &joint, &s);
  ASSERT_TRUE(s.IsSolutionUsable());
  double jointPose[3][7], jointSb[3][9];
  for (int k = 0; k < 3; ++k) {
    std::copy(pose[k], pose[k] + 7, jointPose[k]);
    std::copy(sb[k], sb[k] + 9, jointSb[k]);
  }

  // Marginalise state 0 and the landmarks at the joint solution.
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  std::vector<MarginalizationFactor> factors;
  std::vector<double*> drop = {pose[0], sb[0]};
  costs.emplace_back(StatePriorFactor::Create(start));
  factors.push_back({costs.back().get(), nullptr, {pose[0], sb[0]}});
  costs.emplace_back(imu::ImuFactor::Create(pre[0].get(), g));
  factors.push_back({costs.back().get(), nullptr, {pose[0], sb[0], pose[1], sb[1]}});
  for (auto& l : lms) {
    drop.push_back(&l.lambda);
    for (int k = 1; k < 3; ++k) {
      costs.emplace_back(ReprojectionFactor::Create(l.xy[0], l.xy[k], T_imu_camera, w));
      losses.emplace_back(new ceres::CauchyLoss(1.0));
      factors.push_back({costs.back().get(), losses.back().get(), {pose[0], pose[k], &l.lambda}});
    }
  }
  const MarginalPrior prior = marginalize(factors, drop);
  ASSERT_EQ(prior.blocks.size(), 3u);  // pose1, sb1, pose2
  EXPECT_TRUE(prior.uses(pose[1]) && prior.uses(sb[1]) && prior.uses(pose[2]));
  EXPECT_FALSE(prior.uses(pose[0]) || prior.uses(sb[2]));

  // Solve states 1 and 2 alone from a perturbed start.
  pose[1][0] += 0.2, pose[2][1] -= 0.1, sb[1][0] += 0.3, sb[2][2] += 0.1;
  ceres::Problem alone;
  addAll(alone, false);
  std::vector<double*> blocks;
  for (const auto& b : prior.blocks) blocks.push_back(b.values);
  alone.AddResidualBlock(makeMarginalPriorCost(prior), nullptr, blocks);
  ceres::Solve(o, &alone, &s);
  // The Cauchy loss is linearised at the joint solution (its first-order correction), so the
  // reduced problem is exact only to first order around it.
  for (int k = 1; k < 3; ++k) {
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(pose[k][i], jointPose[k][i], 1e-4) << k << " " << i;
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(sb[k][i], jointSb[k][i], 1e-4) << k << " " << i;
  }
  // The check can fail: without the prior, state 1 is not where the joint solution put it.
  pose[1][0] += 0.2, sb[1][0] += 0.3;
  ceres::Problem bare;
  addAll(bare, false);
  bare.AddResidualBlock(PosePriorFactor::Create(truth[1], S), nullptr, pose[1]);
  ceres::Solve(o, &bare, &s);
  double diff = 0.0;
  for (int i = 0; i < 9; ++i) diff = std::max(diff, std::abs(sb[1][i] - jointSb[1][i]));
  EXPECT_GT(diff, 1e-3);
}

TEST(WindowPrior, NormalEquationsEqualTheCostsInTangentCoordinates) {
  // priorNormalEquations (the dense window solver's and marginalize's form of a prior) gives the
  // cost and the J^T J, J^T r that the cost function's Jacobian gives on the tangent
  // (poseTangentJacobian), away from the linearisation point.
  MarginalPrior p;
  double pose[7], sb[3] = {0.1, -0.2, 0.3};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  setPose(pose, T);
  p.blocks = {{pose, 7}, {sb, 3}};
  p.x0 = {std::vector<double>(pose, pose + 7), std::vector<double>(sb, sb + 3)};
  p.x0[0][1] -= 0.2;
  const Eigen::Quaterniond q0 =
      Eigen::Quaterniond(T.linear()) * Eigen::Quaterniond(Eigen::AngleAxisd(0.08, Eigen::Vector3d(1, 0, 1).normalized()));
  p.x0[0][3] = q0.x(), p.x0[0][4] = q0.y(), p.x0[0][5] = q0.z(), p.x0[0][6] = q0.w();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  p.J = Eigen::MatrixXd::NullaryExpr(9, 9, [&]() { return n(rng); });
  p.r0 = Eigen::VectorXd::NullaryExpr(9, [&]() { return n(rng); });
  p.H = p.J.transpose() * p.J;
  p.g = p.J.transpose() * p.r0;
  p.c = p.r0.squaredNorm();
  std::unique_ptr<ceres::CostFunction> c(makeMarginalPriorCost(p));
  const double* params[2] = {pose, sb};
  Eigen::Matrix<double, 9, 7, Eigen::RowMajor> J0;
  Eigen::Matrix<double, 9, 3, Eigen::RowMajor> J1;
  double* jac[2] = {J0.data(), J1.data()};
  Eigen::Matrix<double, 9, 1> r;
  ASSERT_TRUE(c->Evaluate(params, r.data(), jac));
  Eigen::Matrix<double, 9, 9> Jt;
  Jt.leftCols<6>() = J0 * poseTangentJacobian(pose);
  Jt.rightCols<3>() = J1;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double cost = 0.0;
  priorNormalEquations(p, H, g, cost);
  EXPECT_NEAR(cost, 0.5 * r.squaredNorm(), 1e-9 * r.squaredNorm());
  EXPECT_NEAR(priorCost(p), cost, 1e-12 * cost);
  EXPECT_LT((H - Jt.transpose() * Jt).norm(), 1e-9 * H.norm());
  EXPECT_LT((g - Jt.transpose() * r).norm(), 1e-9 * g.norm());
  EXPECT_GT((Jt.transpose() * Jt - p.H).norm(), 1e-3 * p.H.norm());  // the rotation's M matters here
}

TEST(WindowPrior, AnalyticJacobianMatchesNumeric) {
  MarginalPrior p;
  double pose[7], sb[3] = {0.1, -0.2, 0.3};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  setPose(pose, T);
  p.blocks = {{pose, 7}, {sb, 3}};
  p.x0 = {std::vector<double>(pose, pose + 7), std::vector<double>(sb, sb + 3)};
  p.x0[0][0] += 0.1;
  Eigen::Quaterniond q0 = Eigen::Quaterniond(T.linear()) * Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));
  p.x0[0][3] = q0.x(), p.x0[0][4] = q0.y(), p.x0[0][5] = q0.z(), p.x0[0][6] = q0.w();
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  p.J = Eigen::MatrixXd::NullaryExpr(9, 9, [&]() { return n(rng); });
  p.r0 = Eigen::VectorXd::NullaryExpr(9, [&]() { return n(rng); });
  std::unique_ptr<ceres::CostFunction> c(makeMarginalPriorCost(p));
  const double* params[2] = {pose, sb};
  Eigen::Matrix<double, 9, 7, Eigen::RowMajor> J0;
  Eigen::Matrix<double, 9, 3, Eigen::RowMajor> J1;
  double* jac[2] = {J0.data(), J1.data()};
  Eigen::Matrix<double, 9, 1> r;
  ASSERT_TRUE(c->Evaluate(params, r.data(), jac));
  const double h = 1e-6;
  for (int b = 0; b < 2; ++b) {
    double* x = b == 0 ? pose : sb;
    const int size = b == 0 ? 7 : 3;
    for (int i = 0; i < size; ++i) {
      const double keep = x[i];
      Eigen::Matrix<double, 9, 1> rp, rm;
      x[i] = keep + h;
      c->Evaluate(params, rp.data(), nullptr);
      x[i] = keep - h;
      c->Evaluate(params, rm.data(), nullptr);
      x[i] = keep;
      const Eigen::Matrix<double, 9, 1> num = (rp - rm) / (2 * h);
      const Eigen::Matrix<double, 9, 1> ana = b == 0 ? Eigen::Matrix<double, 9, 1>(J0.col(i)) : Eigen::Matrix<double, 9, 1>(J1.col(i));
      EXPECT_LT((num - ana).norm(), 1e-6 * (1 + num.norm())) << "block " << b << " column " << i;
    }
  }
}

}  // namespace
}  // namespace metroloc::odometry
