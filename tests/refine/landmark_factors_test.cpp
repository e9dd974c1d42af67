// The refinement's factors against the sums they stand for: a plane or line landmark's residual
// over a point cluster is exactly its points' squared distances; the RTK and wheel factors give
// the offsets they are built to measure.
#include <random>

#include <gtest/gtest.h>

#include "refine/landmark_factors.h"

namespace metroloc::refine {
namespace {

Eigen::Isometry3d randomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 5.0;
  return T;
}

std::array<double, 7> poseBlock(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  return {T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w()};
}

template <class Cost, int R>
double squaredNorm(const Cost& cost, const double* a, const double* b) {
  double r[R];
  cost(a, b, r);
  double s = 0;
  for (double v : r) s += v * v;
  return s;
}

TEST(PlaneLandmarkFactor, IsTheSumOfThePointsSquaredDistances) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = randomPose(rng);
    std::vector<Eigen::Vector3d> pts;
    lidar::PointCluster c;
    for (int i = 0; i < 40; ++i) {
      pts.emplace_back(n(rng) * 0.3, n(rng) * 0.2, n(rng) * 0.01 + 2.0);
      c.add(pts.back());
    }
    const Eigen::Vector3d normal = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double d = n(rng);
    double expected = 0;
    for (const auto& p : pts) expected += std::pow(normal.dot(T * p) + d, 2);
    // sigma 1, no cap, full thickness weight: the squared residual is the plain sum.
    const PlaneLandmarkFactor f(c, 1.0, 1e9, 1.0);
    const auto pose = poseBlock(T);
    const double plane[4] = {normal.x(), normal.y(), normal.z(), d};
    EXPECT_NEAR((squaredNorm<PlaneLandmarkFactor, 4>)(f, pose.data(), plane), expected, 1e-9 * (1 + expected));
  }
}

TEST(PlaneLandmarkFactor, WeightIsCappedAtTheEffectivePoints) {
  lidar::PointCluster c;
  for (int i = 0; i < 100; ++i) c.add(Eigen::Vector3d(0.01 * i, 0.0, 1.0));
  const auto pose = poseBlock(Eigen::Isometry3d::Identity());
  const double plane[4] = {0, 0, 1, -0.9};  // every point 0.1 m off
  const PlaneLandmarkFactor f(c, 0.05, 20.0, 1.0);
  // 20 effective points of 0.1 m at sigma 0.05: 20 * (0.1 / 0.05)^2.
  EXPECT_NEAR((squaredNorm<PlaneLandmarkFactor, 4>)(f, pose.data(), plane), 80.0, 1e-9);
}

TEST(LineLandmarkFactor, IsTheSumOfThePointsSquaredDistances) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = randomPose(rng);
    std::vector<Eigen::Vector3d> pts;
    lidar::PointCluster c;
    for (int i = 0; i < 30; ++i) {
      pts.emplace_back(n(rng) * 1.0, n(rng) * 0.01, n(rng) * 0.02);
      c.add(pts.back());
    }
    const Eigen::Vector3d centre(n(rng), n(rng), n(rng));
    const Eigen::Vector3d u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    double expected = 0;
    for (const auto& p : pts) {
      const Eigen::Vector3d e = T * p - centre;
      expected += (e - u * u.dot(e)).squaredNorm();
    }
    const LineLandmarkFactor f(c, 1.0, 1e9, 1.0);
    const auto pose = poseBlock(T);
    const double line[6] = {centre.x(), centre.y(), centre.z(), u.x(), u.y(), u.z()};
    EXPECT_NEAR((squaredNorm<LineLandmarkFactor, 12>)(f, pose.data(), line), expected, 1e-9 * (1 + expected));
    // Sliding the centre along the line changes nothing (the gauge LinePointPrior holds).
    const double slid[6] = {centre.x() + 0.7 * u.x(), centre.y() + 0.7 * u.y(), centre.z() + 0.7 * u.z(), u.x(), u.y(), u.z()};
    EXPECT_NEAR((squaredNorm<LineLandmarkFactor, 12>)(f, pose.data(), slid), expected, 1e-9 * (1 + expected));
  }
}

TEST(GnssPositionFactor, MeasuresTheAntennaThroughTheLeverArmAndTheTimeOffset) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // x east -> north
  T.translation() = Eigen::Vector3d(10, 20, 1);
  const auto pose = poseBlock(T);
  const double sb[9] = {2.0, 0.0, 0.0, 0, 0, 0, 0, 0, 0};
  const Eigen::Vector3d lever(1.0, 0.0, 1.5);  // forward and up in the IMU frame
  // At t_k + 0.05 s the antenna is at p + v dt + R l = (10.1, 21, 2.5).
  const Eigen::Vector3d z(10.1, 21.0, 2.5);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 0.04 * 0.04).asDiagonal();
  double r[3];
  GnssPositionFactor(z, cov, lever, 0.05)(pose.data(), sb, r);
  EXPECT_NEAR(Eigen::Vector3d(r[0], r[1], r[2]).norm(), 0.0, 1e-9);
  GnssPositionFactor(z + Eigen::Vector3d(0.0, 0.0, 0.04), cov, lever, 0.05)(pose.data(), sb, r);
  EXPECT_NEAR(r[2], -1.0, 1e-9);  // one sigma low
  EXPECT_NEAR(r[0], 0.0, 1e-12);
}

TEST(GnssPositionWithErrorFactor, TheErrorStateExplainsTheOffset) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(10, 20, 1);
  const auto pose = poseBlock(T);
  const double sb[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  const Eigen::Vector3d lever(0.0, 0.0, 1.5);
  const Eigen::Vector3d z(10.03, 20.0, 2.5);  // the antenna plus a 3 cm error east
  const Eigen::Matrix3d white = Eigen::Vector3d(1e-4, 1e-4, 4e-4).asDiagonal();  // 1 cm, 2 cm
  double r[3];
  const double none[3] = {0, 0, 0}, east[3] = {0.03, 0, 0};
  GnssPositionWithErrorFactor(z, white, lever, 0.0)(pose.data(), sb, none, r);
  EXPECT_NEAR(r[0], -3.0, 1e-9);  // three white sigmas
  GnssPositionWithErrorFactor(z, white, lever, 0.0)(pose.data(), sb, east, r);
  EXPECT_NEAR(Eigen::Vector3d(r[0], r[1], r[2]).norm(), 0.0, 1e-9);
}

TEST(GnssErrorProcessFactor, IsTheGaussMarkovTransitionWhitened) {
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d C = Eigen::Vector3d(2e-4, 2e-4, 8e-4).asDiagonal();
  const double tau = 20.0;
  for (double dt : {0.1, 1.0, 30.0}) {
    const double phi = std::exp(-dt / tau);
    const double a[3] = {n(rng) * 0.01, n(rng) * 0.01, n(rng) * 0.02};
    const double b[3] = {n(rng) * 0.01, n(rng) * 0.01, n(rng) * 0.02};
    double r[3];
    GnssErrorProcessFactor(C, phi)(a, b, r);
    const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(b) - phi * Eigen::Map<const Eigen::Vector3d>(a);
    const double expected = d.dot(((1 - phi * phi) * C).inverse() * d);
    EXPECT_NEAR(Eigen::Vector3d(r[0], r[1], r[2]).squaredNorm(), expected, 1e-9 * (1 + expected));
  }
  // A short step barely lets the error change: the same 1 cm change costs more over 0.1 s than 30 s.
  const double a[3] = {0, 0, 0}, b[3] = {0.01, 0, 0};
  double r1[3], r30[3];
  GnssErrorProcessFactor(C, std::exp(-0.1 / tau))(a, b, r1);
  GnssErrorProcessFactor(C, std::exp(-30.0 / tau))(a, b, r30);
  EXPECT_GT(std::abs(r1[0]), 5 * std::abs(r30[0]));
}

TEST(WheelSpeedFactor, ComparesTheScaledWheelSpeedWithTheForwardSpeed) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto pose = poseBlock(T);
  const Eigen::Vector3d v = T.linear() * Eigen::Vector3d(10.0, 0.0, 0.0);
  const double sb[9] = {v.x(), v.y(), v.z(), 0, 0, 0, 0, 0, 0};
  const double scale = 0.996;
  double r[1];
  WheelSpeedFactor(10.0 / scale, 0.05)(pose.data(), sb, &scale, r);
  EXPECT_NEAR(r[0], 0.0, 1e-9);
  WheelSpeedFactor(10.0, 0.05)(pose.data(), sb, &scale, r);
  EXPECT_NEAR(r[0], (10.0 - 9.96) / 0.05, 1e-9);
}

}  // namespace
}  // namespace metroloc::refine
