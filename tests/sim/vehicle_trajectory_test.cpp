#include "sim/vehicle_trajectory.h"

#include <gtest/gtest.h>

#include "sim/test_lines.h"

namespace metroloc::sim {
namespace {

struct Fixture {
  LineGeometry line{testing::curvedLine()};
  MotionSpec mspec = [] {
    MotionSpec m;
    m.stops = {{250.0, 5.0}};
    return m;
  }();
  MotionProfile motion{mspec, line.length_m()};
  VehicleTrajectory traj{line, motion, VehicleSpec{}};
};

TEST(VehicleTrajectory, VelocityAccelerationAndRateAreTheDerivativesOfThePose) {
  Fixture f;
  const double h = 1e-4;
  int checked = 0;
  for (double t = 1.0; t < f.traj.duration_s() - 1; t += 1.37) {
    const BodyState a = f.traj.at(t - h), b = f.traj.at(t), c = f.traj.at(t + h);
    const Eigen::Vector3d v = (c.p_world_imu - a.p_world_imu) / (2 * h);
    const Eigen::Vector3d acc = (c.v_world - a.v_world) / (2 * h);
    EXPECT_LT((v - b.v_world).norm(), 1e-6) << t;
    EXPECT_LT((acc - b.a_world).norm(), 1e-4) << t;
    const Eigen::Matrix3d W = b.R_world_imu.transpose() * (c.R_world_imu - a.R_world_imu) / (2 * h);
    EXPECT_LT((Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)) - b.omega_imu).norm(), 1e-6) << t;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(VehicleTrajectory, AtRestNothingMovesAndThereIsNoVibration) {
  Fixture f;
  const BodyState a = f.traj.at(1.0), b = f.traj.at(5.0);
  EXPECT_LT((a.p_world_imu - b.p_world_imu).norm(), 1e-12);
  EXPECT_LT(b.v_world.norm(), 1e-12);
  EXPECT_LT(b.omega_imu.norm(), 1e-12);
}

TEST(VehicleTrajectory, TheImuRidesAboveTheTrackAndVibratesAsSpecified) {
  Fixture f;
  auto spec = VehicleSpec{};
  const auto vib = spec.vibration;
  spec.vibration.lateral_accel_mps2 = spec.vibration.vertical_accel_mps2 = 0;
  spec.vibration.roll_rate_rad_s = spec.vibration.pitch_rate_rad_s = spec.vibration.yaw_rate_rad_s = 0;
  const VehicleTrajectory still(f.line, f.motion, spec);
  double d2 = 0, a2 = 0;
  int n = 0;
  // At cruise (speed = reference speed) the vibration's RMS acceleration is the specified one.
  for (double t = 20; t < 30; t += 0.001) {
    const BodyState s = still.at(t), v = f.traj.at(t);
    if (std::abs(s.speed_mps - vib.reference_speed_mps) > 0.05) continue;
    const auto fr = f.line.frameAt(s.chainage_m);
    EXPECT_NEAR((s.p_world_imu - fr.p_world_track - fr.R_world_track * Eigen::Vector3d(0, 0, 1.2)).norm(), 0, 1e-9);
    d2 += (s.p_world_imu - v.p_world_imu).squaredNorm();
    a2 += (s.a_world - v.a_world).squaredNorm();
    ++n;
  }
  ASSERT_GT(n, 5000);
  const double want = std::hypot(vib.lateral_accel_mps2, vib.vertical_accel_mps2);
  EXPECT_NEAR(std::sqrt(a2 / n) / want, 1.0, 0.3);
  EXPECT_GT(std::sqrt(d2 / n), 1e-5);
  EXPECT_LT(std::sqrt(d2 / n), 0.01);
}

}  // namespace
}  // namespace metroloc::sim
