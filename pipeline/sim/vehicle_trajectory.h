#pragma once
// The true motion of the vehicle body (the IMU frame) over time: the track frame at s(t), the
// IMU's mounting offset over the track, and car-body vibration. Position, velocity, acceleration,
// orientation and body angular velocity come in closed form from the line's derivatives and the
// motion profile, so the IMU samples exactly the same trajectory as the ground truth.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/line_geometry.h"
#include "sim/motion_profile.h"

namespace metroloc::sim {

// Car-body vibration: sums of sinusoids, scaled by speed (none at rest). Given as RMS
// accelerations and angular rates at the reference speed, spread evenly over the components, so
// the displacements fall with frequency as in a real car body (millimetres at 1 Hz, microns at 10 Hz).
// Defaults: metro car-body ride measurements are typically 0.1-0.3 m/s^2 RMS (assumed, cf. EN 12299).
struct VibrationSpec {
  double lateral_accel_mps2 = 0.15;
  double vertical_accel_mps2 = 0.25;
  double roll_rate_rad_s = 0.008;
  double pitch_rate_rad_s = 0.004;
  double yaw_rate_rad_s = 0.002;
  double min_frequency_hz = 0.8;  // car-body modes (about 1 Hz) ...
  double max_frequency_hz = 12.0; // ... to bogie and track excitation
  int components = 6;
  double reference_speed_mps = 11.1;  // amplitude scales with v / reference_speed
};

struct VehicleSpec {
  // The IMU (body origin) in the track frame at rest: ahead of the reference point, above the rails.
  Eigen::Vector3d imu_in_track_m = Eigen::Vector3d(0.0, 0.0, 1.2);
  VibrationSpec vibration;
  unsigned long long seed = 1;
};

struct BodyState {
  double t_s = 0, chainage_m = 0, speed_mps = 0;
  Eigen::Vector3d p_world_imu = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world_imu = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();      // second derivative of p_world_imu
  Eigen::Vector3d omega_imu = Eigen::Vector3d::Zero();    // angular velocity w.r.t. the world, in the IMU frame

  Eigen::Isometry3d T_world_imu() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_world_imu;
    T.translation() = p_world_imu;
    return T;
  }
};

class VehicleTrajectory {
 public:
  VehicleTrajectory(const LineGeometry& line, const MotionProfile& motion, const VehicleSpec& spec);
  BodyState at(double t_s) const;
  double duration_s() const { return motion_.duration_s(); }
  const LineGeometry& line() const { return line_; }
  const MotionProfile& motion() const { return motion_; }

 private:
  struct Wave { double amplitude, omega, phase; };
  // value, first and second time derivative of a wave sum
  static void waveSum(const std::vector<Wave>& w, double t, double& v, double& dv, double& d2v);

  const LineGeometry& line_;
  const MotionProfile& motion_;
  VehicleSpec spec_;
  std::vector<Wave> waves_[5];  // lateral, vertical, roll, pitch, yaw
};

}  // namespace metroloc::sim
