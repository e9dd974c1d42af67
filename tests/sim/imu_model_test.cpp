#include "sim/imu_model.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/so3.h"
#include "sim/test_lines.h"

namespace metroloc::sim {
namespace {

MotionSpec motionWithDwell(double startDwell) {
  MotionSpec m;
  m.start_dwell_s = startDwell;
  m.stops = {{250.0, 5.0}};
  return m;
}

struct Fixture {
  explicit Fixture(double startDwell = 60.0) : mspec(motionWithDwell(startDwell)) {}
  MotionSpec mspec;
  LineGeometry line{testing::curvedLine()};
  MotionProfile motion{mspec, line.length_m()};
  VehicleTrajectory traj{line, motion, VehicleSpec{}};
  EarthModel earth{30.5, 114.3, 20.0, true, true};
};

TEST(ImuModel, IdealReadingsAtRest) {
  Fixture f;
  Eigen::Vector3d gyro, accel;
  const BodyState b = f.traj.at(1.0);
  f.earth.ideal(b, gyro, accel);
  EXPECT_NEAR(accel.norm(), 9.7934, 2e-3);  // normal gravity at 30.5 degrees, 21 m
  EXPECT_NEAR(gyro.norm(), 7.2921150e-5, 1e-12);
  EXPECT_GT((b.R_world_imu * accel).z(), 9.7);  // the specific force at rest points up
}

// Dead reckoning with the error-free readings must retrace the truth: this ties the IMU to the
// trajectory (gravity, Coriolis and Earth rate signs, lever terms of vibration, all of it).
TEST(ImuModel, StrapdownIntegrationOfIdealReadingsRetracesTheTruth) {
  Fixture f(5.0);
  const double dt = 1e-3, T = 60.0;
  BodyState b0 = f.traj.at(0.0);
  Eigen::Matrix3d R = b0.R_world_imu;
  Eigen::Vector3d v = b0.v_world, p = b0.p_world_imu;
  auto readings = [&](double t, Eigen::Vector3d& g, Eigen::Vector3d& a) { f.earth.ideal(f.traj.at(t), g, a); };
  for (double t = 0; t < T - 1e-9; t += dt) {
    // Second-order: rates and forces at the midpoint.
    Eigen::Vector3d g, a;
    readings(t + 0.5 * dt, g, a);
    const Eigen::Vector3d wie = f.earth.omega_ie_world();
    const Eigen::Matrix3d Rmid = R * geometry::expSO3(0.5 * dt * (g - R.transpose() * wie));
    const Eigen::Vector3d pm = p + 0.5 * dt * v;
    const Eigen::Vector3d vdot = Rmid * a + f.earth.gravity_world(pm) - 2.0 * wie.cross(v);
    const Eigen::Vector3d vm = v + 0.5 * dt * vdot;
    const Eigen::Vector3d vdot2 = Rmid * a + f.earth.gravity_world(pm) - 2.0 * wie.cross(vm);
    R = R * geometry::expSO3(dt * (g - Rmid.transpose() * wie));
    p += dt * vm;
    v += dt * vdot2;
  }
  const BodyState bT = f.traj.at(T);
  EXPECT_GT((bT.p_world_imu - b0.p_world_imu).norm(), 250.0);  // it went somewhere
  EXPECT_LT((p - bT.p_world_imu).norm(), 0.005);
  EXPECT_LT((v - bT.v_world).norm(), 5e-4);
  EXPECT_LT(geometry::logSO3(R.transpose() * bT.R_world_imu).norm(), 1e-7);
}

// White-noise densities from a static segment, for several seeds: sample std = N sqrt(rate),
// overlapping Allan deviation at 0.1 s = N / sqrt(0.1 s), within 10 %.
TEST(ImuModel, StaticNoiseMatchesConfiguredDensities) {
  Fixture f(60.0);
  const ImuSpec spec;
  for (std::uint64_t seed : {3u, 17u, 101u}) {
    ImuSimulator imu(spec, f.earth, seed);
    std::vector<Eigen::Vector3d> dg, da;
    Eigen::Vector3d g0, a0;
    f.earth.ideal(f.traj.at(0.0), g0, a0);
    const int n = static_cast<int>(55.0 * spec.rate_hz);
    for (int k = 0; k < n; ++k) {
      const ImuSample s = imu.sample(f.traj.at(k / spec.rate_hz), k);
      dg.push_back(s.gyro_rad_s - g0);
      da.push_back(s.accel_m_s2 - a0);
    }
    for (int axis = 0; axis < 3; ++axis) {
      for (int which = 0; which < 2; ++which) {
        const auto& d = which == 0 ? dg : da;
        const double N = which == 0 ? spec.gyro.noise_density : spec.accel.noise_density;
        double mean = 0, var = 0;
        for (const auto& x : d) mean += x[axis];
        mean /= d.size();
        for (const auto& x : d) var += (x[axis] - mean) * (x[axis] - mean);
        const double sd = std::sqrt(var / (d.size() - 1));
        EXPECT_NEAR(sd / (N * std::sqrt(spec.rate_hz)), 1.0, 0.10) << "seed " << seed << " axis " << axis;
        // Overlapping Allan deviation at tau = 0.1 s: N / sqrt(tau) for white noise.
        const int m = static_cast<int>(0.1 * spec.rate_hz);
        std::vector<double> cum(d.size() + 1, 0.0);
        for (std::size_t i = 0; i < d.size(); ++i) cum[i + 1] = cum[i] + d[i][axis];
        double av = 0;
        std::size_t terms = 0;
        for (std::size_t i = 0; i + 2 * m <= d.size(); ++i, ++terms) {
          const double y1 = (cum[i + m] - cum[i]) / m, y2 = (cum[i + 2 * m] - cum[i + m]) / m;
          av += 0.5 * (y2 - y1) * (y2 - y1);
        }
        const double adev = std::sqrt(av / terms);
        EXPECT_NEAR(adev * std::sqrt(0.1) / N, 1.0, 0.10) << "seed " << seed << " axis " << axis;
      }
    }
  }
}

TEST(ImuModel, SaturationIsClampedAndFlagged) {
  Fixture f(5.0);
  ImuSpec spec;
  spec.accel.range = 5.0;  // below gravity: the vertical axis saturates at rest
  ImuSimulator imu(spec, f.earth, 1);
  const ImuSample s = imu.sample(f.traj.at(1.0), 0);
  EXPECT_TRUE(s.saturated & (1u << 5));
  EXPECT_DOUBLE_EQ(s.accel_m_s2.z(), 5.0);
  EXPECT_FALSE(s.saturated & 7u);
}

}  // namespace
}  // namespace metroloc::sim
