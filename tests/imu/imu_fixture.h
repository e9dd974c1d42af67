#pragma once
// A simulated run for the IMU tests: the curved test line with vibration, error-free readings
// without Earth rotation and with constant gravity (the preintegration's own model).
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "imu/imu_types.h"
#include "sim/imu_model.h"
#include "sim/test_lines.h"

namespace metroloc::imu::testing {

inline sim::MotionSpec testMotion() {
  sim::MotionSpec m;
  m.start_dwell_s = 5.0;
  m.stops = {{250.0, 5.0}};
  return m;
}

struct ImuRun {
  sim::LineGeometry line{sim::testing::curvedLine()};
  sim::MotionProfile motion{testMotion(), line.length_m()};
  sim::VehicleTrajectory traj{line, motion, sim::VehicleSpec{}};
  sim::EarthModel earth{30.5, 114.3, 20.0, false, false};
  const Eigen::Vector3d g{0.0, 0.0, -9.80665};
  double rate_hz = 200.0;

  // The true T_world_imu at t.
  Eigen::Isometry3d pose(double t) const {
    const sim::BodyState s = traj.at(t);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = s.R_world_imu;
    T.translation() = s.p_world_imu;
    return T;
  }

  // Error-free readings at rate_hz over [t0, t1] (inclusive), plus white noise if given.
  std::vector<ImuMeasurement> readings(double t0, double t1, double gyroSigma = 0, double accelSigma = 0,
                                       unsigned seed = 1) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<ImuMeasurement> out;
    const int k0 = static_cast<int>(std::lround(t0 * rate_hz)), k1 = static_cast<int>(std::lround(t1 * rate_hz));
    for (int k = k0; k <= k1; ++k) {
      ImuMeasurement m;
      m.t_s = k / rate_hz;
      earth.ideal(traj.at(m.t_s), m.gyro_rad_s, m.accel_m_s2);
      for (int i = 0; i < 3; ++i) {
        m.gyro_rad_s[i] += gyroSigma * n(rng);
        m.accel_m_s2[i] += accelSigma * n(rng);
      }
      out.push_back(m);
    }
    return out;
  }
};

}  // namespace metroloc::imu::testing
