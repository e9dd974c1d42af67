#pragma once
// Strapdown propagation of a navigation state with IMU measurements (midpoint integration, biases
// held fixed): the prediction of the next LiDAR frame's pose and the pose at any time inside a
// frame, for removing the motion distortion of its points (de-skew).
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imu/imu_types.h"

namespace metroloc::imu {

struct NavState {
  double t_s = 0.0;
  Eigen::Matrix3d R_world_imu = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_world_imu = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();

  Eigen::Isometry3d T_world_imu() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_world_imu;
    T.translation() = p_world_imu;
    return T;
  }
};

class ImuPropagator {
 public:
  // `start` is the state at the first measurement's time (or before it); g_world e.g. (0, 0, -9.80665).
  ImuPropagator(const NavState& start, const Eigen::Vector3d& accel_bias, const Eigen::Vector3d& gyro_bias,
                const Eigen::Vector3d& g_world);

  // Adds a measurement; times must not decrease. The first one only sets the starting rates.
  void integrate(const ImuMeasurement& m);

  // The state at t (between the start and the last measurement; held constant-rate beyond it).
  NavState stateAt(double t_s) const;
  const NavState& latest() const { return states_.back(); }

 private:
  NavState step(const NavState& s, const ImuMeasurement& m0, const ImuMeasurement& m1, double dt) const;

  Eigen::Vector3d ba_, bg_, g_;
  std::vector<NavState> states_;         // at each measurement time
  std::vector<ImuMeasurement> measurements_;
};

}  // namespace metroloc::imu
