// The VIO's line landmarks (odometry/line_landmark.h, line_factors.h): the orthonormal
// representation and its manifold, the two-view triangulation, the line reprojection residual
// (zero on the true line, the endpoint's distance in pixels off it) and a small bundle adjustment
// that recovers a perturbed line from views at a world position far from the origin.
#include <gtest/gtest.h>

#include <random>

#include <ceres/ceres.h>

#include "imu/imu_factor.h"  // makePoseManifold
#include "odometry/line_factors.h"
#include "odometry/line_landmark.h"
#include "odometry/vio_costs.h"

namespace metroloc::odometry {
namespace {

constexpr double kFocal = 600.0, kSigmaPx = 1.5;
const double kW = kFocal / kSigmaPx;

Eigen::Isometry3d imuCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Optical frame (x right, y down, z forward) in an IMU frame x forward, y left, z up.
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0.2, 0.05, 0.1);
  return T;
}

struct View {
  double pose[7];
  Eigen::Isometry3d T_world_imu;
};

View viewAt(int k) {
  View v;
  v.T_world_imu = Eigen::Isometry3d::Identity();
  v.T_world_imu.linear() = Eigen::AngleAxisd(0.035 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                           Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitY()).toRotationMatrix();
  v.T_world_imu.translation() = Eigen::Vector3d(1200.0 + 1.5 * k, -800.0 + 0.1 * k, 35.0 + 0.02 * k);
  const Eigen::Quaterniond q(v.T_world_imu.linear());
  for (int i = 0; i < 3; ++i) v.pose[i] = v.T_world_imu.translation()[i];
  v.pose[3] = q.x(), v.pose[4] = q.y(), v.pose[5] = q.z(), v.pose[6] = q.w();
  return v;
}

// The true line, ahead of the views: through A with direction D (world).
const Eigen::Vector3d kA(1212.0, -798.0, 36.0), kD = Eigen::Vector3d(0.3, 1.0, 0.2).normalized();

Eigen::Vector2d project(const View& v, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d c = (v.T_world_imu * imuCamera()).inverse() * p_world;
  return c.head<2>() / c.z();
}

// The segment seen in view k: two points of the line, different in each view.
std::pair<Eigen::Vector2d, Eigen::Vector2d> segment(const View& v, int k) {
  return {project(v, kA + (-1.5 + 0.1 * k) * kD), project(v, kA + (1.2 - 0.1 * k) * kD)};
}

// The true line in the camera frame of view v, as a parameter block.
void trueLine(const View& v, double* line) {
  Eigen::Vector3d n, d, nc, dc;
  plueckerOfPoints(kA, kA + kD, n, d);
  const Eigen::Isometry3d T = (v.T_world_imu * imuCamera()).inverse();
  transformPluecker<double>(T.linear(), T.translation(), n, d, nc, dc);
  lineOfPluecker(nc, dc, line);
}

// Angle between the lines' directions and difference of their moments (unit direction).
std::pair<double, double> lineError(const double* a, const double* b) {
  Eigen::Vector3d na, da, nb, db;
  plueckerOfLine(a, na, da);
  plueckerOfLine(b, nb, db);
  const double s = da.norm(), t = db.norm();
  const double sign = da.dot(db) < 0 ? -1.0 : 1.0;
  return {std::acos(std::min(1.0, std::abs(da.dot(db)) / (s * t))), (na / s - sign * nb / t).norm()};
}

TEST(LineLandmark, OrthonormalRoundTripKeepsTheLine) {
  Eigen::Vector3d n, d;
  plueckerOfPoints(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-2, 0.5, 7), n, d);
  double line[5];
  lineOfPluecker(n, d, line);
  Eigen::Vector3d n2, d2;
  plueckerOfLine(line, n2, d2);
  EXPECT_NEAR(n2.normalized().cross(n.normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(d2.normalized().dot(d.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(n2.norm() / d2.norm(), n.norm() / d.norm(), 1e-12);  // distance from the origin
  EXPECT_NEAR(n2.dot(d2), 0.0, 1e-15);
}

TEST(LineLandmark, TwoViewTriangulationRecoversTheLine) {
  const View a = viewAt(0), b = viewAt(4);
  const auto [sa, ea] = segment(a, 0);
  const auto [sb, eb] = segment(b, 4);
  const Eigen::Isometry3d T_a_b = (a.T_world_imu * imuCamera()).inverse() * (b.T_world_imu * imuCamera());
  Eigen::Vector3d n, d;
  const double angle = triangulateLine(sa, ea, sb, eb, T_a_b.linear(), T_a_b.translation(), n, d);
  EXPECT_GT(angle, 0.05);
  double est[5], truth[5];
  lineOfPluecker(n, d, est);
  trueLine(a, truth);
  const auto [dirErr, momentErr] = lineError(est, truth);
  EXPECT_LT(dirErr, 1e-9);
  EXPECT_LT(momentErr, 1e-8);
  // The anchor's endpoints at their true depths.
  const Eigen::Vector3d c = (a.T_world_imu * imuCamera()).inverse() * (kA - 1.5 * kD);
  EXPECT_NEAR(depthOnLine(n, d, sa), c.z(), 1e-8);
  // A line along the motion (through both camera centres' direction) is not determined.
  const Eigen::Vector3d ca = (a.T_world_imu * imuCamera()).translation(), cb = (b.T_world_imu * imuCamera()).translation();
  const Eigen::Vector3d along = (cb - ca).normalized(), p0 = ca + 8.0 * along + Eigen::Vector3d(0, 0, -1.5);
  const Eigen::Vector3d p1 = p0 + 5.0 * along;
  EXPECT_LT(triangulateLine(project(a, p0), project(a, p1), project(b, p0 + along), project(b, p1 + along),
                            T_a_b.linear(), T_a_b.translation(), n, d),
            1e-6);
}

TEST(LineManifold, PlusMinusRoundTripAndJacobian) {
  std::unique_ptr<ceres::Manifold> m(makeLineManifold());
  ASSERT_EQ(m->AmbientSize(), 5);
  ASSERT_EQ(m->TangentSize(), 4);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Vector3d n, d;
    plueckerOfPoints(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10, Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10, n, d);
    double x[5];
    lineOfPluecker(n, d, x);
    const double scale = trial < 10 ? 1e-3 : 0.8;  // small steps and large ones (below pi)
    const Eigen::Vector4d delta(scale * u(rng), scale * u(rng), scale * u(rng), scale * 0.5 * u(rng));
    double y[5], back[4], z[5];
    ASSERT_TRUE(m->Plus(x, delta.data(), y));
    ASSERT_TRUE(m->Minus(y, x, back));
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(back[i], delta[i], 1e-12) << trial;
    ASSERT_TRUE(m->Plus(x, back, z));
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(z[i], y[i], 1e-12) << trial;
    // y stays a unit quaternion; Minus(x, x) is zero.
    EXPECT_NEAR(Eigen::Vector4d(y[0], y[1], y[2], y[3]).norm(), 1.0, 1e-12);
    double zero[4];
    m->Minus(x, x, zero);
    EXPECT_NEAR(Eigen::Vector4d(zero[0], zero[1], zero[2], zero[3]).norm(), 0.0, 1e-15);
    // The Plus Jacobian at 0 against central differences.
    double J[20];
    ASSERT_TRUE(m->PlusJacobian(x, J));
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector4d h = Eigen::Vector4d::Zero();
      h[c] = 1e-6;
      double yp[5], ym[5];
      m->Plus(x, h.data(), yp);
      h = -h;
      m->Plus(x, h.data(), ym);
      for (int r = 0; r < 5; ++r) EXPECT_NEAR(J[r * 4 + c], (yp[r] - ym[r]) / 2e-6, 1e-8);
    }
  }
}

TEST(LineFactors, ResidualIsZeroOnTheTrueLineAndThePixelDistanceOffIt) {
  const View a = viewAt(0);
  double line[5];
  trueLine(a, line);
  for (int k = 0; k <= 5; ++k) {
    const View v = viewAt(k);
    const auto [s, e] = segment(v, k);
    std::unique_ptr<ceres::CostFunction> cost(k == 0 ? makeAnchorLineCost(s, e, kW)
                                                     : makeLineReprojectionCost(s, e, imuCamera(), kW));
    const double* params[3] = {a.pose, v.pose, line};
    const double* anchorParams[1] = {line};
    double r[2];
    ASSERT_TRUE(cost->Evaluate(k == 0 ? anchorParams : params, r, nullptr));
    EXPECT_NEAR(r[0], 0.0, 1e-7) << k;
    EXPECT_NEAR(r[1], 0.0, 1e-7) << k;
    // The start 2 px off the line (perpendicular to the image segment), the end on it.
    const Eigen::Vector2d dir = (e - s).normalized(), normal(-dir.y(), dir.x());
    std::unique_ptr<ceres::CostFunction> off(
        k == 0 ? makeAnchorLineCost(s + 2.0 / kFocal * normal, e, kW)
               : makeLineReprojectionCost(s + 2.0 / kFocal * normal, e, imuCamera(), kW));
    ASSERT_TRUE(off->Evaluate(k == 0 ? anchorParams : params, r, nullptr));
    EXPECT_NEAR(std::abs(r[0]), 2.0 / kSigmaPx, 1e-6) << k;
    EXPECT_NEAR(r[1], 0.0, 1e-7) << k;
  }
}

TEST(LineFactors, BundleAdjustmentRecoversAPerturbedLine) {
  std::vector<View> views;
  for (int k = 0; k < 6; ++k) views.push_back(viewAt(k));
  double truth[5], line[5];
  trueLine(views[0], truth);
  std::unique_ptr<ceres::Manifold> m(makeLineManifold());
  const Eigen::Vector4d delta(0.04, -0.03, 0.05, -0.2 * truth[4]);  // the distance 25 % off
  m->Plus(truth, delta.data(), line);
  ASSERT_GT(lineError(line, truth).first, 0.01);
  ceres::Problem problem;
  problem.AddParameterBlock(line, 5, makeLineManifold());
  for (auto& v : views) {
    problem.AddParameterBlock(v.pose, 7, imu::makePoseManifold());
    problem.SetParameterBlockConstant(v.pose);
  }
  for (int k = 0; k < 6; ++k) {
    const auto [s, e] = segment(views[k], k);
    if (k == 0)
      problem.AddResidualBlock(makeAnchorLineCost(s, e, kW), new ceres::CauchyLoss(1.0), line);
    else
      problem.AddResidualBlock(makeLineReprojectionCost(s, e, imuCamera(), kW), new ceres::CauchyLoss(1.0),
                               views[0].pose, views[k].pose, line);
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const auto [dirErr, momentErr] = lineError(line, truth);
  EXPECT_LT(dirErr, 1e-7) << summary.BriefReport();
  EXPECT_LT(momentErr, 1e-6) << summary.BriefReport();
  double back[4];
  m->Minus(line, truth, back);
  EXPECT_LT(Eigen::Vector4d(back[0], back[1], back[2], back[3]).norm(), 1e-6);
}

TEST(LineFactors, DepthPriorIsZeroAtTheTrueDepthsAndFixesALineAlongTheMotion) {
  std::vector<View> views;
  for (int k = 0; k < 6; ++k) views.push_back(viewAt(k));
  // A line parallel to the motion, 1.5 m below and beside it: the views alone do not fix its depth.
  const Eigen::Vector3d along = (views[5].T_world_imu.translation() - views[0].T_world_imu.translation()).normalized();
  const Eigen::Vector3d p0 = views[0].T_world_imu.translation() + 6.0 * along + Eigen::Vector3d(0, 1.5, -1.5);
  auto seg = [&](int k) {
    return std::make_pair(project(views[k], p0 + (1.0 + k) * along), project(views[k], p0 + (9.0 + k) * along));
  };
  const Eigen::Isometry3d T_c0_w = (views[0].T_world_imu * imuCamera()).inverse();
  Eigen::Vector3d n, d, nc, dc;
  plueckerOfPoints(p0, p0 + along, n, d);
  transformPluecker<double>(T_c0_w.linear(), T_c0_w.translation(), n, d, nc, dc);
  double truth[5], line[5];
  lineOfPluecker(nc, dc, truth);
  const auto [s0, e0] = seg(0);
  const Eigen::Vector2d lambda(1.0 / (T_c0_w * (p0 + 1.0 * along)).z(), 1.0 / (T_c0_w * (p0 + 9.0 * along)).z());
  const Eigen::Vector2d w = lambda.cwiseProduct(lambda).cwiseInverse() / 0.05;  // 5 cm in depth
  std::unique_ptr<ceres::CostFunction> prior(makeLineDepthPriorCost(s0, e0, lambda, w));
  const double* params[1] = {truth};
  double r[2];
  ASSERT_TRUE(prior->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 0.0, 1e-9);
  EXPECT_NEAR(r[1], 0.0, 1e-9);
  // The triangulation sees the degenerate geometry.
  const Eigen::Isometry3d T_0_5 = T_c0_w * (views[5].T_world_imu * imuCamera());
  const auto [s5, e5] = seg(5);
  EXPECT_LT(triangulateLine(s0, e0, s5, e5, T_0_5.linear(), T_0_5.translation(), n, d), 0.02);
  // Perturbed 20 % in distance and a little in direction; with the prior, the bundle adjustment
  // recovers it.
  std::unique_ptr<ceres::Manifold> m(makeLineManifold());
  const Eigen::Vector4d delta(0.01, -0.02, 0.01, 0.2 * truth[4]);
  m->Plus(truth, delta.data(), line);
  ceres::Problem problem;
  problem.AddParameterBlock(line, 5, makeLineManifold());
  for (auto& v : views) {
    problem.AddParameterBlock(v.pose, 7, imu::makePoseManifold());
    problem.SetParameterBlockConstant(v.pose);
  }
  problem.AddResidualBlock(makeAnchorLineCost(s0, e0, kW), nullptr, line);
  for (int k = 1; k < 6; ++k) {
    const auto [s, e] = seg(k);
    problem.AddResidualBlock(makeLineReprojectionCost(s, e, imuCamera(), kW), nullptr, views[0].pose, views[k].pose,
                             line);
  }
  problem.AddResidualBlock(makeLineDepthPriorCost(s0, e0, lambda, w), nullptr, line);
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const auto [dirErr, momentErr] = lineError(line, truth);
  EXPECT_LT(dirErr, 1e-7) << summary.BriefReport();
  EXPECT_LT(momentErr, 1e-6) << summary.BriefReport();
}

}  // namespace
}  // namespace metroloc::odometry
