// Re-de-skewing clusters: points of a sweep de-skewed with a wrong gyro bias and velocity, then
// corrected to the true ones, land where the exact de-skew puts them.
#include "refine/deskew_correction.h"

#include <gtest/gtest.h>

#include <random>

#include "geometry/so3.h"

namespace metroloc::refine {
namespace {

using geometry::expSO3;

// A sensor turning at body rate w and moving at body velocity v (both constant over the sweep);
// a static world point measured `age` before the end is seen at R(age)^T (x - p(age)), with
// R(age) = Exp(-w age), p(age) = -v age in the end frame. The de-skew with (w', v') places it at
// Exp(-w' age) p_raw - v' age.
struct Sweep {
  Eigen::Vector3d w, v;
  Eigen::Vector3d raw(const Eigen::Vector3d& x_end, double age) const {
    return expSO3(-w * age).transpose() * (x_end + v * age);
  }
};

Eigen::Vector3d deskewed(const Eigen::Vector3d& raw, const Eigen::Vector3d& w, const Eigen::Vector3d& v, double age) {
  return expSO3(-w * age) * raw - v * age;
}

// One voxel of a wall, 8 m ahead and 3 m to the side, measured over 3 ms of a 100 ms sweep.
struct VoxelClusters {
  lidar::PointCluster exact, odometry;
};

VoxelClusters wallVoxel(const Sweep& truth, const Eigen::Vector3d& w_odo, const Eigen::Vector3d& v_odo, double age0,
                        std::mt19937& rng, double age_spread_s = 0.003) {
  std::uniform_real_distribution<double> u(-0.25, 0.25), da(0.0, age_spread_s);
  VoxelClusters c;
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d x(8.0 + u(rng), -3.0, 0.5 + u(rng));  // on the wall y = -3, end frame
    const double age = age0 + da(rng);
    const Eigen::Vector3d raw = truth.raw(x, age);
    const Eigen::Vector3d ray = raw.normalized();
    c.exact.add(deskewed(raw, truth.w, truth.v, age), ray, 0.02, age);
    c.odometry.add(deskewed(raw, w_odo, v_odo, age), ray, 0.02, age);
  }
  return c;
}

TEST(DeskewCorrection, MovesClustersDeskewedWithTheWrongMotionOntoTheExactOnes) {
  std::mt19937 rng(7);
  const Eigen::Vector3d gyroBias(1e-4, -2e-4, 5e-4);  // the true bias
  const Eigen::Vector3d reading(0.01, -0.02, 0.15);   // gyro reading (rate + bias)
  const Sweep truth{reading - gyroBias, Eigen::Vector3d(12.0, 0.1, -0.05)};
  // The odometry's motion: its bias off by ~1e-3 rad/s, its velocity by 5 cm/s.
  const odometry::DeskewMotion odo{truth.v + Eigen::Vector3d(0.05, -0.03, 0.02), gyroBias + Eigen::Vector3d(-8e-4, 6e-4, 1e-3)};
  const odometry::DeskewMotion better{truth.v, gyroBias};
  for (double age0 : {0.0, 0.03, 0.06, 0.097}) {
    const VoxelClusters c = wallVoxel(truth, reading - odo.gyro_bias_rad_s, odo.v_imu_m_s, age0, rng);
    FrameFeatures f;
    f.deskew = odo;
    f.planes = {c.odometry};
    redeskew(f, better);
    const double before = (c.odometry.mean() - c.exact.mean()).norm();
    const double after = (f.planes[0].mean() - c.exact.mean()).norm();
    if (age0 > 0.02) {
      EXPECT_GT(before, 1e-3) << "age " << age0;  // the error is there to correct
    }
    EXPECT_LT(after, 0.02 * before + 1e-9) << "age " << age0 << ": " << before << " -> " << after;
    EXPECT_DOUBLE_EQ(f.planes[0].sum_age_s, c.odometry.sum_age_s);
    EXPECT_TRUE(f.deskew.v_imu_m_s.isApprox(better.v_imu_m_s));
  }
}

TEST(DeskewCorrection, RestoresTheClusterShapeWhenItsPointsShareOneTime) {
  // The spread about the mean (the plane's normal and thickness): one rigid motion restores it
  // exactly when the voxel's points were measured at one time (a spread of ages inside the voxel
  // shears it, which no rigid motion undoes: that part stays, and is second order).
  std::mt19937 rng(11);
  const Eigen::Vector3d gyroBias(0, 0, 2e-4), reading(0, 0, 0.3);
  const Sweep truth{reading - gyroBias, Eigen::Vector3d(15.0, 0, 0)};
  const odometry::DeskewMotion odo{truth.v + Eigen::Vector3d(0.1, 0.05, 0), gyroBias + Eigen::Vector3d(0, 0, 5e-3)};
  for (double age0 : {0.02, 0.05, 0.09}) {
    const VoxelClusters c = wallVoxel(truth, reading - odo.gyro_bias_rad_s, odo.v_imu_m_s, age0, rng, 0.0);
    FrameFeatures f;
    f.deskew = odo;
    f.planes = {c.odometry};
    redeskew(f, {truth.v, gyroBias});
    const double before = (c.odometry.covariance() - c.exact.covariance()).norm();
    const double after = (f.planes[0].covariance() - c.exact.covariance()).norm();
    EXPECT_GT(before, 1e-7) << "age " << age0;
    EXPECT_LT(after, 1e-3 * before) << "age " << age0 << ": " << before << " -> " << after;
  }
}

TEST(DeskewCorrection, TheSameMotionChangesNothingAndCorrectionsCompose) {
  const odometry::DeskewMotion a{Eigen::Vector3d(10, 0, 0), Eigen::Vector3d(1e-5, 0, -2e-5)};
  EXPECT_TRUE(deskewCorrection(a, a, 0.08).isApprox(Eigen::Isometry3d::Identity()));
  const odometry::DeskewMotion b{Eigen::Vector3d(10.02, 0.01, 0), Eigen::Vector3d(3e-5, 1e-5, 2e-5)};
  const odometry::DeskewMotion c{Eigen::Vector3d(9.99, -0.01, 0.01), Eigen::Vector3d(-1e-5, 2e-5, 0)};
  // a -> b -> c is a -> c (to first order in the differences).
  const Eigen::Isometry3d two = deskewCorrection(b, c, 0.05) * deskewCorrection(a, b, 0.05);
  const Eigen::Isometry3d one = deskewCorrection(a, c, 0.05);
  EXPECT_LT((two.translation() - one.translation()).norm(), 1e-9);
  EXPECT_LT((two.linear() - one.linear()).norm(), 1e-10);
  // Age 0 (a point at the frame's end) is never moved.
  EXPECT_TRUE(deskewCorrection(a, c, 0.0).isApprox(Eigen::Isometry3d::Identity()));
}

}  // namespace
}  // namespace metroloc::refine
