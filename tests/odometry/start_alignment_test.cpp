// Start alignment on a synthetic start: at rest with a known tilt and gyro bias, then driving
// off along a known heading; the RTK fixes carry 2 cm noise.
#include "odometry/start_alignment.h"

#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>

#include <random>

#include <Eigen/Geometry>

#include "imu/earth_model.h"

namespace metroloc::odometry {
namespace {

TEST(StartAlignment, FindsOriginHeadingTiltAndGyroBias) {
  for (double headingDeg : {30.0, 170.0, -95.0}) {
    const double lat0 = 30.5, lon0 = 114.3, h0 = 25.0;
    const double roll = 0.004, pitch = -0.012, yaw = headingDeg * M_PI / 180.0;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const imu::EarthModel earth(lat0, lon0, h0, true, true);
    const Eigen::Vector3d lever(0, 0, 1.5), bg(3e-6, -2e-6, 5e-6);
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0, 1);
    std::vector<imu::ImuMeasurement> imu;
    const Eigen::Vector3d p_imu = Eigen::Vector3d(0, 0, 0) - R * lever;  // antenna at the local origin
    for (int i = 0; i < 2000; ++i) {
      imu::ImuMeasurement m;
      m.t_s = 100.0 + i * 0.005;
      m.gyro_rad_s = R.transpose() * earth.omega_ie_world() + bg + 4.4e-5 * std::sqrt(200.0) * Eigen::Vector3d(n(rng), n(rng), n(rng));
      m.accel_m_s2 = -R.transpose() * earth.gravity_world(p_imu) + 1.2e-3 * std::sqrt(200.0) * Eigen::Vector3d(n(rng), n(rng), n(rng));
      imu.push_back(m);
    }
    GeographicLib::LocalCartesian enu(lat0, lon0, h0);
    std::vector<GnssObservation> fixes;
    for (int i = 0; i < 600; ++i) {
      const double t = 100.0 + i * 0.1;
      const double s = t < 108.0 ? 0.0 : 0.5 * 0.5 * std::pow(std::min(t - 108.0, 4.0), 2) + 2.0 * std::max(0.0, t - 112.0);
      const Eigen::Vector3d e = s * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0) + 0.02 * Eigen::Vector3d(n(rng), n(rng), 2 * n(rng));
      GnssObservation f;
      f.t_s = t;
      enu.Reverse(e.x(), e.y(), e.z(), f.lat_deg, f.lon_deg, f.h_m);
      f.status = 2;
      f.horizontal_sigma_m = 0.02;
      fixes.push_back(f);
    }
    const StartAlignment a = alignStart(imu, fixes, lever, 101.0, {});
    ASSERT_TRUE(a.georeferenced);
    EXPECT_EQ(a.heading_source, "rtk_track");
    double x, y, z;
    enu.Forward(a.lat_deg, a.lon_deg, a.h_m, x, y, z);
    EXPECT_LT(std::hypot(x, y), 0.01);
    EXPECT_LT(std::abs(z), 0.02);
    const Eigen::Matrix3d dR = a.state.T_world_imu.linear() * R.transpose();
    const Eigen::Vector3d err = Eigen::AngleAxisd(dR).angle() * Eigen::AngleAxisd(dR).axis();
    EXPECT_LT(std::abs(err.z()), 0.1 * M_PI / 180.0) << headingDeg;       // heading from 20 m of track
    EXPECT_LT(err.head<2>().norm(), 0.01 * M_PI / 180.0) << headingDeg;   // tilt from gravity
    // ARW over the rest: 4.4e-5 / sqrt(~7 s) = 1.7e-5 rad/s per axis, and the sigma says so.
    EXPECT_NEAR(a.sigmas.gyro_bias_rad_s, 1.7e-5, 0.3e-5);
    EXPECT_LT((a.state.gyro_bias - bg).norm(), 3.0 * std::sqrt(3.0) * a.sigmas.gyro_bias_rad_s) << headingDeg;
    EXPECT_LT((a.state.T_world_imu.translation() - p_imu).norm(), 0.02);
    EXPECT_NEAR(a.rest_end_s, 106.8, 0.15);  // 0.15 m of motion at 108.8 s, less 2 s
    // A first state after the vehicle moved is refused.
    EXPECT_THROW(alignStart(imu, fixes, lever, 108.5, {}), std::runtime_error);
  }
}

TEST(StartAlignment, WithoutFixesTheFrameIsGravityAlignedAndSaysSo) {
  std::vector<imu::ImuMeasurement> imu;
  for (int i = 0; i < 400; ++i) imu.push_back({i * 0.005, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.79)});
  const StartAlignment a = alignStart(imu, {}, Eigen::Vector3d::Zero(), 0.5, {});
  EXPECT_FALSE(a.georeferenced);
  EXPECT_EQ(a.heading_source, "none");
  EXPECT_NEAR(Eigen::AngleAxisd(a.state.T_world_imu.linear()).angle(), 0.0, 1e-9);
}

// A segment's start state carried to its first frame end: a level vehicle on a circle (constant
// speed and yaw rate), readings with the state's biases added; the state between two readings.
TEST(CarryStateForward, FollowsACircleAndRemovesTheStatesBiases) {
  const double v = 10.0, w = 0.05, psi0 = 0.7, t0 = 100.0025;
  const Eigen::Vector3d g(0, 0, -9.79), ba(0.02, -0.01, 0.005), bg(1e-4, -2e-4, 3e-4), p0(5, -3, 2);
  auto yaw = [&](double t) { return Eigen::AngleAxisd(psi0 + w * (t - t0), Eigen::Vector3d::UnitZ()).toRotationMatrix(); };
  std::vector<imu::ImuMeasurement> imu;
  for (int i = 0; i <= 60; ++i) {
    imu::ImuMeasurement m;
    m.t_s = 100.0 + 0.005 * i;
    m.gyro_rad_s = Eigen::Vector3d(0, 0, w) + bg;
    m.accel_m_s2 = Eigen::Vector3d(0, v * w, 0) - yaw(m.t_s).transpose() * g + ba;  // centripetal, less gravity
    imu.push_back(m);
  }
  ImuState s;
  s.t_s = t0;
  s.T_world_imu.linear() = yaw(t0);
  s.T_world_imu.translation() = p0;
  s.v_world = yaw(t0) * Eigen::Vector3d(v, 0, 0);
  s.accel_bias = ba;
  s.gyro_bias = bg;
  const double t1 = 100.2;
  const ImuState e = carryStateForward(s, imu, t1, g);
  const double psi1 = psi0 + w * (t1 - t0);
  const Eigen::Vector3d p1 = p0 + v / w * Eigen::Vector3d(std::sin(psi1) - std::sin(psi0), std::cos(psi0) - std::cos(psi1), 0);
  EXPECT_DOUBLE_EQ(e.t_s, t1);
  EXPECT_LT((e.T_world_imu.translation() - p1).norm(), 1e-4);
  EXPECT_LT((e.v_world - v * Eigen::Vector3d(std::cos(psi1), std::sin(psi1), 0)).norm(), 1e-4);
  EXPECT_LT(Eigen::AngleAxisd(e.T_world_imu.linear().transpose() * yaw(t1)).angle(), 1e-8);
  EXPECT_EQ(e.accel_bias, ba);
  EXPECT_EQ(e.gyro_bias, bg);
  // Wanted before the state, or after the readings end: refused.
  EXPECT_THROW(carryStateForward(s, imu, t0 - 0.01, g), std::runtime_error);
  EXPECT_THROW(carryStateForward(s, imu, 100.5, g), std::runtime_error);
}

}  // namespace
}  // namespace metroloc::odometry
